#include "midsize/experiments/import.hpp"

#include <cmath>
#include <map>
#include <optional>

#include "midsize/sim/match_model.hpp"
#include "midsize/v1/team.pb.h"
#include "midsize/wire/log.hpp"

namespace midsize::experiments {
namespace {

// the log does not carry the ball's rolling resistance: the default ball's
const double kBallDeceleration_mps2 = sim::BallDef{}.rolling_resistance * 9.81;

struct Open {
  Episode episode;
  std::uint64_t last_cycle = 0;  // of its latest sample
};

}  // namespace

Result<ImportedEpisodes> approach_episodes_from_log(const std::string& path, const std::string& robot_type) {
  auto reader = wire::LogReader::open(path);
  if (!reader) return reader.error();
  const v1::MatchInfo& info = reader->header().match();
  const double half_length = info.field().length_m() / 2;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::string> type_of;
  for (const v1::RobotInfo& r : info.robots()) type_of[{r.team(), r.number()}] = r.type();
  std::map<std::pair<std::uint32_t, std::uint32_t>, v1::Intention> intention;
  std::map<std::pair<std::uint32_t, std::uint32_t>, Open> open;
  ImportedEpisodes out;
  const double cycle_s = info.cycle_s() > 0 ? info.cycle_s() : 0.05;
  const int cycles_per_sample = std::max(1, static_cast<int>(std::lround(0.1 / cycle_s)));
  v1::LogRecord record;
  std::uint32_t index = 0;
  while (reader->next(record)) {
    if (record.has_input() && record.input().has_command() && !record.input().command().telemetry().empty()) {
      v1::Telemetry telemetry;
      if (telemetry.ParseFromString(record.input().command().telemetry()))
        intention[{record.input().team(), record.input().number()}] = telemetry.intention();
      continue;
    }
    if (!record.has_world()) continue;
    const v1::WorldFrame& w = record.world().frame();
    const bool running = w.state() == v1::GAME_STATE_RUNNING && w.referee().play() == v1::PLAY_STATE_RUNNING;
    for (const v1::RobotStateMsg& r : w.robots()) {
      const std::pair key{r.team(), r.number()};
      if (!robot_type.empty() && type_of[key] != robot_type) continue;
      const bool approaching = running && intention[key] == v1::INTENTION_APPROACH_BALL;
      auto it = open.find(key);
      if (!approaching) {
        if (it != open.end()) ++out.interrupted;  // the plan changed, or play stopped, before the ball was reached
        open.erase(key);
        continue;
      }
      const double bx = w.ball().position().x() - r.pose().x(), by = w.ball().position().y() - r.pose().y();
      const double bearing = std::remainder(std::atan2(by, bx) - r.pose().theta(), 2 * M_PI);
      const bool at_handler = r.touching_ball() && std::abs(bearing) < 0.6;
      if (it == open.end()) {
        if (at_handler) continue;  // it has the ball already: no approach to cut
        Open o;
        o.episode.chain = 0;
        o.episode.index = index++;
        o.episode.action = Action::kApproachBall;
        o.episode.goal = {w.ball().position().x(), w.ball().position().y(),
                          std::atan2(w.ball().velocity().y(), w.ball().velocity().x()),
                          std::hypot(w.ball().velocity().x(), w.ball().velocity().y()),
                          (r.team() == 0 ? 1.0 : -1.0) * half_length, 0.0};
        for (const v1::RobotTypeParams& t : info.robot_types())
          if (t.name() == type_of[key]) o.episode.goal.limits = agents::MotionLimits::of(t, info.ball_radius_m());
        o.episode.goal.ball_deceleration_mps2 = kBallDeceleration_mps2;
        o.last_cycle = w.cycle();
        it = open.emplace(key, o).first;
      }
      Episode& e = it->second.episode;
      if (at_handler) {
        e.reached = true;
        e.duration_s = w.sim_time_s() - it->second.episode.samples.front().t_s;
        // samples carry times since the start
        const double t0 = e.samples.front().t_s;
        for (Sample& s : e.samples) s.t_s -= t0;
        out.episodes.push_back(std::move(e));
        open.erase(it);
        continue;
      }
      if (e.samples.empty() || w.cycle() - it->second.last_cycle >= static_cast<std::uint64_t>(cycles_per_sample)) {
        Sample s;
        s.t_s = w.sim_time_s();  // absolute until the episode ends
        s.x_m = r.pose().x();
        s.y_m = r.pose().y();
        s.theta_rad = r.pose().theta();
        s.vx_mps = r.velocity().x();
        s.vy_mps = r.velocity().y();
        s.omega_radps = r.omega_radps();
        s.belief_x_m = s.x_m;
        s.belief_y_m = s.y_m;
        s.belief_theta_rad = s.theta_rad;
        s.ball_x_m = w.ball().position().x();
        s.ball_y_m = w.ball().position().y();
        s.ball_vx_mps = w.ball().velocity().x();
        s.ball_vy_mps = w.ball().velocity().y();
        e.samples.push_back(s);
        it->second.last_cycle = w.cycle();
      }
    }
  }
  if (reader->report().damaged_stretches > 0)
    return Error{"the log is damaged: " + reader->report().summary(), path};
  out.unfinished = static_cast<int>(open.size());
  return out;
}

}  // namespace midsize::experiments
