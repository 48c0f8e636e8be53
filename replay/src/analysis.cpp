#include "midsize/replay/analysis.hpp"

#include <cstdio>
#include <string_view>

#include "midsize/referee/referee.hpp"
#include "midsize/server/wire.hpp"
#include "midsize/sim/model_codec.hpp"
#include "midsize/sim/simulation.hpp"

namespace midsize::replay {
namespace {

std::string record_kind(const v1::LogRecord& r) {
  switch (r.body_case()) {
    case v1::LogRecord::kWorld:
      return "world";
    case v1::LogRecord::kPercept:
      return "percept";
    case v1::LogRecord::kInput:
      return "input";
    case v1::LogRecord::kEvent:
      return "event";
    case v1::LogRecord::kRadio:
      return "radio";
    case v1::LogRecord::kRefbox:
      return "refbox";
    case v1::LogRecord::kIndex:
      return "index";
    default:
      return "unknown";
  }
}

/// The first difference between the world the recording holds and the one
/// re-simulated, in words; nullopt when they agree.
std::optional<std::string> compare(const v1::WorldRecord& rec, const sim::Simulation& sim) {
  char buf[160];
  if (rec.hash() != sim.hash()) {
    std::snprintf(buf, sizeof buf, "world hash %016llx recorded, %016llx re-simulated",
                  static_cast<unsigned long long>(rec.hash()),
                  static_cast<unsigned long long>(sim.hash()));
    return std::string(buf);
  }
  const sim::WorldState& w = sim.state();
  const v1::WorldFrame& f = rec.frame();
  if (f.ball().position().x() != w.ball.position.x ||
      f.ball().position().y() != w.ball.position.y) {
    std::snprintf(buf, sizeof buf, "ball at (%.6f, %.6f) recorded, (%.6f, %.6f) re-simulated",
                  f.ball().position().x(), f.ball().position().y(), w.ball.position.x,
                  w.ball.position.y);
    return std::string(buf);
  }
  if (static_cast<std::size_t>(f.robots_size()) != w.robots.size()) return "robot count differs";
  for (int k = 0; k < f.robots_size(); ++k) {
    const v1::Pose2& p = f.robots(k).pose();
    const sim::Pose2& q = w.robots[static_cast<std::size_t>(k)].pose;
    if (p.x() != q.x || p.y() != q.y || p.theta() != q.theta) {
      std::snprintf(buf, sizeof buf, "robot %d at (%.6f, %.6f) recorded, (%.6f, %.6f) re-simulated",
                    k, p.x(), p.y(), q.x, q.y);
      return std::string(buf);
    }
  }
  return std::nullopt;
}

}  // namespace

LogSummary summarize(LogReader& log) {
  LogSummary s;
  const v1::LogHeader& h = log.header();
  const v1::MatchInfo& m = h.match();
  s.match_name = m.name();
  for (int t = 0; t < m.teams_size() && t < 2; ++t) s.teams[t] = m.teams(t).name();
  for (const v1::RobotInfo& r : m.robots()) ++s.robot_types[r.type()];
  s.seed = h.seed();
  s.mode = h.mode() == v1::MATCH_MODE_REALTIME ? "realtime" : "sync";
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) {
    ++s.records[record_kind(r)];
    if (r.has_world()) {
      ++s.cycles;
      s.duration_s = r.world().frame().sim_time_s();
      const v1::RefereeState& ref = r.world().frame().referee();
      s.score[0] = static_cast<int>(ref.score_team0());
      s.score[1] = static_cast<int>(ref.score_team1());
      s.phase = v1::MatchPhase_Name(ref.phase()).substr(std::string_view("MATCH_PHASE_").size());
    } else if (r.has_event()) {
      const v1::MatchEvent& e = r.event();
      ++s.events[v1::EventKind_Name(e.kind()).substr(std::string_view("EVENT_KIND_").size())];
      if (e.kind() == v1::EVENT_KIND_CYCLE_TIMEOUT) s.reproducible = false;
      if (e.kind() == v1::EVENT_KIND_REFEREE) {
        ++s.referee_commands[std::string(
            referee::command_name(static_cast<referee::Command>(e.referee_command())))];
      }
    }
  }
  s.read = log.report();
  return s;
}

ValidationResult validate(LogReader& log) {
  ValidationResult out;
  std::string error;
  const std::optional<sim::MatchModel> model =
      sim::decode_model(log.header().match_model(), &error);
  if (!model) {
    out.message = "cannot re-simulate: " + error;
    return out;
  }
  sim::Simulation sim(*model);
  referee::Referee ref(*model);
  sim.set_step_observer(&ref);
  auto robot_of = [&](std::uint32_t team, std::uint32_t number) {
    return server::wire::find_robot(*model, static_cast<int>(team), number);
  };
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) {
    if (r.has_event() && r.event().kind() == v1::EVENT_KIND_MATCH_STARTED) {
      ref.start(sim);
    } else if (r.has_input()) {
      const v1::InputRecord& in = r.input();
      if (in.effective_cycle() != sim.state().cycle) {
        out.first_divergent_cycle = sim.state().cycle;
        out.message = "an input recorded for cycle " + std::to_string(in.effective_cycle()) +
                      " comes while re-simulating cycle " + std::to_string(sim.state().cycle);
        return out;
      }
      const int robot = robot_of(in.team(), in.number());
      const sim::RobotId id{static_cast<std::uint8_t>(robot < 0 ? 0 : robot)};
      switch (in.input_case()) {
        case v1::InputRecord::kCommand:
          if (robot >= 0) sim.submit(id, server::wire::from_wire(in.command()));
          break;
        case v1::InputRecord::kStopped:
          if (robot >= 0) sim.submit(id, sim::Command{});
          break;
        case v1::InputRecord::kPlaceBall:
          sim.place_ball({in.place_ball().position().x(), in.place_ball().position().y()},
                         {in.place_ball().velocity().x(), in.place_ball().velocity().y()});
          break;
        case v1::InputRecord::kPlaceRobot:
          if (robot >= 0) {
            sim.place_robot(id,
                            {in.place_robot().x(), in.place_robot().y(), in.place_robot().theta()});
          }
          break;
        case v1::InputRecord::kReferee: {
          const auto c = server::wire::from_wire(in.referee().command());
          if (c) {
            ref.manual(sim, *c,
                       in.referee().for_both_teams() ? referee::kBothTeams
                                                     : static_cast<int>(in.referee().team()));
          }
          break;
        }
        default:
          break;  // speed changes do not touch the world
      }
    } else if (r.has_world()) {
      const std::uint64_t cycle = r.world().frame().cycle();
      if (cycle > sim.state().cycle + 1 || cycle < sim.state().cycle) {
        // every cycle is recorded: a gap means lost records, and their inputs with them
        out.first_divergent_cycle = sim.state().cycle + 1;
        out.message = "the recording jumps from cycle " + std::to_string(sim.state().cycle) +
                      " to " + std::to_string(cycle) +
                      " (records lost to damage): cannot re-simulate past it";
        return out;
      }
      while (sim.state().cycle < cycle) {
        sim.advance_cycle();
        ref.take_events();
      }
      if (auto diff = compare(r.world(), sim)) {
        out.first_divergent_cycle = cycle;
        out.message = "first divergence at cycle " + std::to_string(cycle) + ": " + *diff;
        return out;
      }
      ++out.cycles_checked;
    }
  }
  out.identical = true;
  out.message = "no divergence in " + std::to_string(out.cycles_checked) + " recorded cycles";
  return out;
}

}  // namespace midsize::replay
