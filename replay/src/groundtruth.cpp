#include "midsize/replay/groundtruth.hpp"

#include <algorithm>

#include "midsize/replay/analysis.hpp"
#include "midsize/wire/convert.hpp"
#include "midsize/sim/model_codec.hpp"

namespace midsize::replay {

GroundTruthReplay compute_groundtruth(wire::LogReader& log, const std::string& out_path,
                                      const ProgressFn& progress) {
  GroundTruthReplay out;
  const Result<sim::MatchModel> model = sim::decode_model(log.header().match_model());
  if (!model) {
    out.error = "cannot re-simulate: " + model.error().message();
    return out;
  }
  Resimulation resim(*model);
  const groundtruth::System* system = nullptr;
  match::CameraOptions cameras;  // inline, no SSL-Vision datagrams
  cameras.on_frame = [&](const groundtruth::Frame& f, const sim::WorldState& w) {
    out.accuracy.add(f, *model, w, system->cameras());
  };
  if (auto err = resim.core().enable_cameras(cameras)) {
    out.error = "no ground truth for this match: " + *err;
    return out;
  }
  system = &resim.core().cameras()->system();
  std::unique_ptr<wire::LogWriter> writer;
  if (!out_path.empty()) {
    Result<std::unique_ptr<wire::LogWriter>> created = wire::LogWriter::create(out_path, log.header());
    if (!created) {
      out.error = created.error().message();
      return out;
    }
    writer = std::move(*created);
  }
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) {
    if (r.has_groundtruth()) continue;  // frames recorded live are computed again
    if (auto d = resim.feed(r)) {
      out.error = "the recording does not re-simulate: " + d->message;
      return out;
    }
    // the frames taken while stepping to this record, rendered and detected now
    std::vector<v1::GroundTruthRecord> taken = resim.core().cameras()->process();
    if (progress && r.has_world()) progress(log.position() * 100 / std::max<std::uint64_t>(log.size(), 1), 100);
    if (!writer) continue;
    writer->write(r);
    if (!r.has_world()) continue;
    for (v1::GroundTruthRecord& t : taken) {
      v1::LogRecord g;
      g.set_sim_time_s(t.frame().capture_time_s());
      g.set_cycle(r.cycle());
      *g.mutable_groundtruth() = std::move(t);
      writer->write(g);
    }
  }
  out.frames = out.accuracy.frames;
  if (writer) {
    writer->close();
    if (writer->failed()) {
      out.error = *writer->error();
      return out;
    }
    out.written = out_path;
  }
  return out;
}

void from_record(const v1::GroundTruthRecord& rec, const sim::MatchModel& model,
                 groundtruth::Frame& frame, sim::WorldState& truth) {
  const v1::GroundTruthFrame& g = rec.frame();
  frame = {};
  frame.number = g.frame_number();
  frame.capture_time_s = g.capture_time_s();
  for (const v1::DetectedRobot& d : g.robots()) {
    groundtruth::RobotDetection r;
    r.team = static_cast<int>(d.team());
    r.number = d.number();
    r.x_m = d.pose().x();
    r.y_m = d.pose().y();
    r.theta_rad = d.pose().theta();
    r.confidence = d.confidence();
    r.camera = static_cast<int>(d.camera());
    frame.robots.push_back(r);
  }
  for (const v1::DetectedBall& d : g.balls()) {
    groundtruth::BallDetection b;
    b.x_m = d.position().x();
    b.y_m = d.position().y();
    b.confidence = d.confidence();
    b.camera = static_cast<int>(d.camera());
    frame.balls.push_back(b);
  }
  truth = {};
  truth.time_s = g.capture_time_s();
  truth.robots.resize(model.robots.size());
  for (const v1::RobotStateMsg& r : rec.true_robots()) {
    const std::optional<sim::RobotId> k = wire::find_robot(model, r.team(), r.number());
    if (!k) continue;
    truth.robots[k->value].pose = {r.pose().x(), r.pose().y(), r.pose().theta()};
  }
  truth.ball.position = {rec.true_ball().position().x(), rec.true_ball().position().y()};
}

}  // namespace midsize::replay
