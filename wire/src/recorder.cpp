#include "midsize/wire/recorder.hpp"

#include <bit>
#include <cmath>
#include <ctime>
#include <filesystem>

#include "midsize/proto/encode.hpp"
#include "midsize/sim/model_codec.hpp"

namespace midsize::wire {
namespace {

/// A name as it may appear in a file name.
std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_';
    out.push_back(ok ? c : '_');
  }
  return out.empty() ? "team" : out.substr(0, 40);
}

std::string utc_now(const char* format) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

}  // namespace

Result<std::unique_ptr<Recorder>> Recorder::open(const std::string& dir,
                                                 const sim::MatchModel& model,
                                                 const v1::MatchInfo& info, sim::MatchMode mode,
                                                 double speed, const std::string& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{"cannot create the recording folder " + dir + ": " + ec.message()};
  std::unique_ptr<Recorder> r(new Recorder());
  r->model_ = &model;
  r->dir_ = dir;
  r->stem_ = utc_now("%Y-%m-%dT%H-%M-%SZ") + "_" + file_safe(model.teams[0].name) + "_vs_" +
             file_safe(model.teams[1].name);
  r->path_ = (std::filesystem::path(dir) / (r->stem_ + ".mslog")).string();
  for (int k = 2; std::filesystem::exists(r->path_); ++k) {  // two matches in one second
    r->path_ =
        (std::filesystem::path(dir) / (r->stem_ + "_" + std::to_string(k) + ".mslog")).string();
  }
  v1::LogHeader h;
  h.set_format_version(kLogFormatVersion);
  h.set_software_version(MIDSIZE_VERSION);
  h.set_seed(model.seed);
  h.set_match_model(sim::encode_model(model));
  *h.mutable_match() = info;
  h.set_mode(mode == sim::MatchMode::kRealtime ? v1::MATCH_MODE_REALTIME : v1::MATCH_MODE_SYNC);
  h.set_speed(speed);
  h.set_started_utc(utc_now("%Y-%m-%dT%H:%M:%SZ"));
  h.set_server_options(options);
  Result<std::unique_ptr<LogWriter>> writer = LogWriter::create(r->path_, h);
  if (!writer) return writer.error();
  r->writer_ = std::move(*writer);
  return r;
}

void Recorder::write(const sim::WorldState& w, v1::LogRecord& r) {
  r.set_sim_time_s(w.time_s);
  r.set_cycle(w.cycle);
  writer_->write(r);
}

// The two records written for every cycle and robot are built as protobuf
// wire bytes around payloads the server has serialized anyway, which keeps
// recording cheap (bench: --suite replay).
namespace {

/// LogRecord{sim_time_s, cycle, <body field> = payload}.
void record_bytes(std::string& out, const sim::WorldState& w, int body_field,
                  std::string_view payload) {
  out.clear();
  proto::append_double_field(v1::LogRecord::kSimTimeSFieldNumber, w.time_s, out);
  proto::append_varint_field(v1::LogRecord::kCycleFieldNumber, w.cycle, out);
  proto::append_bytes_field(body_field, payload, out);
}

}  // namespace

void Recorder::world(const sim::Simulation& sim, std::string_view frame_bytes) {
  const sim::WorldState& w = sim.state();
  const std::uint64_t offset = writer_->offset();
  inner_.clear();
  proto::append_bytes_field(v1::WorldRecord::kFrameFieldNumber, frame_bytes, inner_);
  proto::append_fixed64_field(v1::WorldRecord::kHashFieldNumber, sim.hash(), inner_);
  record_bytes(bytes_, w, v1::LogRecord::kWorldFieldNumber, inner_);
  writer_->write_serialized(bytes_);
  // once per simulated second: an index entry, the radio counters, and
  // everything to the kernel
  const auto second = static_cast<std::int64_t>(std::floor(w.time_s + 1e-9));
  if (second > flushed_second_) {
    flushed_second_ = second;
    v1::LogRecord index;
    index.mutable_index()->set_first_cycle(w.cycle);
    index.mutable_index()->set_offset(offset);
    write(w, index);
    for (std::uint8_t t = 0; t < 2; ++t) {
      const sim::RadioStats& rs = sim.radio_stats(sim::TeamId{t});
      scratch_.Clear();
      v1::RadioRecord* rr = scratch_.mutable_radio();
      rr->set_team(t);
      rr->set_messages_sent(rs.messages_sent);
      rr->set_bytes_sent(rs.bytes_sent);
      rr->set_deliveries(rs.deliveries);
      rr->set_lost(rs.lost_in_outage + rs.lost_independent);
      rr->set_rejected(rs.rejected_too_large + rs.rejected_too_soon);
      write(w, scratch_);
    }
    writer_->flush();
  }
}

void Recorder::percept(const sim::WorldState& w, std::size_t robot,
                       std::string_view percept_bytes) {
  inner_.clear();
  proto::append_varint_field(v1::PerceptRecord::kTeamFieldNumber, model_->robots[robot].team.value,
                             inner_);
  proto::append_varint_field(v1::PerceptRecord::kNumberFieldNumber,
                             static_cast<std::uint64_t>(model_->robots[robot].number), inner_);
  proto::append_bytes_field(v1::PerceptRecord::kPerceptFieldNumber, percept_bytes, inner_);
  record_bytes(bytes_, w, v1::LogRecord::kPerceptFieldNumber, inner_);
  writer_->write_serialized(bytes_);
}

void Recorder::input(const sim::WorldState& w, const v1::InputRecord& in) {
  in.SerializeToString(&inner_);
  record_bytes(bytes_, w, v1::LogRecord::kInputFieldNumber, inner_);
  writer_->write_serialized(bytes_);
}

void Recorder::event(const sim::WorldState& w, const v1::MatchEvent& e) {
  scratch_.Clear();
  *scratch_.mutable_event() = e;
  write(w, scratch_);
}

void Recorder::groundtruth(const sim::WorldState& w, const v1::GroundTruthRecord& g) {
  scratch_.Clear();
  *scratch_.mutable_groundtruth() = g;
  write(w, scratch_);
}

void Recorder::refbox(const sim::WorldState& w, int team, const std::string& peer,
                      const std::string& json, const std::optional<std::string>& refusal) {
  scratch_.Clear();
  v1::RefBoxWorldStateRecord* r = scratch_.mutable_refbox();
  r->set_team(static_cast<std::uint32_t>(team));
  r->set_peer(peer);
  r->set_json(json);
  r->set_accepted(!refusal);
  if (refusal) r->set_refusal(*refusal);
  write(w, scratch_);
}

std::string Recorder::finish(int score0, int score1) {
  writer_->close();
  std::string ending = "_";
  if (writer_->failed()) {
    ending += "incomplete";
  } else {
    ending.append(std::to_string(score0)).append("-").append(std::to_string(score1));
  }
  const std::string final_path =
      (std::filesystem::path(dir_) /
       (std::filesystem::path(path_).stem().string() + ending + ".mslog"))
          .string();
  std::error_code ec;
  std::filesystem::rename(path_, final_path, ec);
  if (!ec) path_ = final_path;
  return path_;
}

}  // namespace midsize::wire
