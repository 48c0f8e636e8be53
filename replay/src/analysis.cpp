#include "midsize/replay/analysis.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "midsize/referee/referee.hpp"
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
    case v1::LogRecord::kGroundtruth:
      return "groundtruth";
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

LogSummary summary_of_header(const v1::LogHeader& h) {
  LogSummary s;
  const v1::MatchInfo& m = h.match();
  s.match_name = m.name();
  for (int t = 0; t < m.teams_size() && t < 2; ++t) s.teams[t] = m.teams(t).name();
  for (const v1::RobotInfo& r : m.robots()) ++s.robot_types[r.type()];
  s.seed = h.seed();
  s.mode = h.mode() == v1::MATCH_MODE_REALTIME ? "realtime" : "sync";
  return s;
}

void add_to_summary(const v1::LogRecord& r, LogSummary& s) {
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
    ++s.events[event_kind_name(e.kind())];
    if (e.kind() == v1::EVENT_KIND_NOT_REPRODUCIBLE) {
      std::string line = "cycle " + std::to_string(e.cycle()) + ": ";
      if (e.number() > 0 && e.team() < 2) {
        line += s.teams[e.team()] + " " + std::to_string(e.number()) + ": ";
      }
      s.not_reproducible.push_back(line + e.text());
    }
    if (e.kind() == v1::EVENT_KIND_MATCH_ENDED) s.ended = true;
    if (e.kind() == v1::EVENT_KIND_REFEREE) {
      ++s.referee_commands[std::string(
          referee::command_name(static_cast<referee::Command>(e.referee_command())))];
    }
  }
}

std::string event_kind_name(v1::EventKind kind) {
  const std::string& name = v1::EventKind_Name(kind);
  return name.empty() ? "UNKNOWN" : name.substr(std::string_view("EVENT_KIND_").size());
}

LogSummary summarize(wire::LogReader& log) {
  LogSummary s = summary_of_header(log.header());
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) add_to_summary(r, s);
  s.read = log.report();
  return s;
}

Resimulation::Resimulation(const sim::MatchModel& model) : core_(model) {}

std::optional<Resimulation::Divergence> Resimulation::feed(const v1::LogRecord& r) {
  if (r.has_event() && r.event().kind() == v1::EVENT_KIND_MATCH_STARTED) {
    core_.start();
  } else if (r.has_input()) {
    const v1::InputRecord& in = r.input();
    if (in.effective_cycle() != core_.state().cycle) {
      return Divergence{core_.state().cycle, "an input recorded for cycle " +
                                                 std::to_string(in.effective_cycle()) +
                                                 " comes while re-simulating cycle " +
                                                 std::to_string(core_.state().cycle)};
    }
    core_.apply(in);  // recorded inputs were taken: a refusal here shows as a divergence
  } else if (r.has_world()) {
    const std::uint64_t cycle = r.world().frame().cycle();
    if (cycle > core_.state().cycle + 1 || cycle < core_.state().cycle) {
      // every cycle is recorded: a gap means lost records, and their inputs with them
      return Divergence{core_.state().cycle + 1,
                        "the recording jumps from cycle " + std::to_string(core_.state().cycle) +
                            " to " + std::to_string(cycle) +
                            " (records lost to damage): cannot re-simulate past it"};
    }
    while (core_.state().cycle < cycle) {
      core_.advance_cycle();
      core_.take_referee_events();
    }
    if (auto diff = compare(r.world(), core_.simulation())) {
      return Divergence{cycle, "first divergence at cycle " + std::to_string(cycle) + ": " + *diff};
    }
    ++cycles_checked_;
  }
  return std::nullopt;
}

nlohmann::json recording_identity(wire::LogReader& log) {
  const v1::LogHeader& h = log.header();
  std::uint64_t worlds = 0, last_cycle = 0, last_hash = 0;
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) {
    if (!r.has_world()) continue;
    ++worlds;
    last_cycle = r.world().frame().cycle();
    last_hash = r.world().hash();
  }
  log.rewind();
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(last_hash));
  return {{"match", h.match().name()}, {"seed", h.seed()},         {"started_utc", h.started_utc()},
          {"world_records", worlds},   {"last_cycle", last_cycle}, {"last_state_hash", hash}};
}

ValidationResult validate(wire::LogReader& log) {
  ValidationResult out;
  const Result<sim::MatchModel> model = sim::decode_model(log.header().match_model());
  if (!model) {
    out.message = "cannot re-simulate: " + model.error().message();
    return out;
  }
  Resimulation resim(*model);
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) {
    if (auto d = resim.feed(r)) {
      out.first_divergent_cycle = d->cycle;
      out.message = d->message;
      out.cycles_checked = resim.cycles_checked();
      return out;
    }
  }
  out.cycles_checked = resim.cycles_checked();
  out.identical = true;
  out.message = "no divergence in " + std::to_string(out.cycles_checked) + " recorded cycles";
  return out;
}

}  // namespace midsize::replay

namespace midsize::replay {
namespace {

/// A CSV field: quoted when it holds a separator, a quote or a line break.
std::string csv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string input_kind(const v1::InputRecord& in) {
  switch (in.input_case()) {
    case v1::InputRecord::kCommand:
      return "command";
    case v1::InputRecord::kStopped:
      return "stopped";
    case v1::InputRecord::kPlaceBall:
      return "place_ball";
    case v1::InputRecord::kPlaceRobot:
      return "place_robot";
    case v1::InputRecord::kReferee:
      return "referee";
    case v1::InputRecord::kSpeed:
      return "speed";
    default:
      return "none";
  }
}

}  // namespace

ExportResult export_csv(wire::LogReader& log, const std::string& dir) {
  ExportResult out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    out.error = "cannot create " + dir + ": " + ec.message();
    return out;
  }
  struct Table {
    const char* name;
    const char* header;
    std::ofstream file;
  };
  Table tables[] = {
      {"world_ball", "cycle,sim_time_s,x_m,y_m,vx_mps,vy_mps,hash", {}},
      {"world_robots",
       "cycle,sim_time_s,team,number,x_m,y_m,theta_rad,vx_mps,vy_mps,omega_radps,active",
       {}},
      {"percepts",
       "cycle,sim_time_s,team,number,observed_time_s,own_x_m,own_y_m,own_theta_rad,ball_seen,ball_"
       "x_m,"
       "ball_y_m,teammates_seen,opponents_seen,radio_messages,referee_command,play",
       {}},
      {"inputs",
       "cycle,sim_time_s,effective_cycle,team,number,kind,v_mps,omega_radps,kick_speed_mps,pan_rad,"
       "radio_bytes,telemetry_bytes,x_m,y_m,detail",
       {}},
      {"events",
       "cycle,sim_time_s,kind,team,number,referee_command,for_both_teams,x_m,y_m,text",
       {}},
      {"radio", "cycle,sim_time_s,team,messages_sent,bytes_sent,deliveries,lost", {}},
      {"refbox", "cycle,sim_time_s,team,peer,accepted,refusal,json_bytes", {}},
      {"groundtruth",
       "cycle,sim_time_s,frame,capture_time_s,kind,team,number,x_m,y_m,theta_rad,confidence,camera",
       {}},
  };
  for (Table& t : tables) {
    const std::string path = (std::filesystem::path(dir) / (std::string(t.name) + ".csv")).string();
    t.file.open(path);
    if (!t.file) {
      out.error = "cannot write " + path;
      return out;
    }
    t.file << t.header << "\n";
    out.files.push_back(path);
  }
  auto& [ball, robots, percepts, inputs, events, radio, refbox, groundtruth] = tables;
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) {
    const std::string at = std::to_string(r.cycle()) + "," + num(r.sim_time_s()) + ",";
    if (r.has_world()) {
      const v1::WorldFrame& f = r.world().frame();
      ball.file << at << num(f.ball().position().x()) << "," << num(f.ball().position().y()) << ","
                << num(f.ball().velocity().x()) << "," << num(f.ball().velocity().y()) << ","
                << r.world().hash() << "\n";
      for (const v1::RobotStateMsg& rb : f.robots()) {
        robots.file << at << rb.team() << "," << rb.number() << "," << num(rb.pose().x()) << ","
                    << num(rb.pose().y()) << "," << num(rb.pose().theta()) << ","
                    << num(rb.velocity().x()) << "," << num(rb.velocity().y()) << ","
                    << num(rb.omega_radps()) << "," << (rb.active() ? 1 : 0) << "\n";
      }
    } else if (r.has_percept()) {
      const v1::Percept& p = r.percept().percept();
      percepts.file << at << r.percept().team() << "," << r.percept().number() << ","
                    << num(p.observed_time_s()) << "," << num(p.own_pose().x()) << ","
                    << num(p.own_pose().y()) << "," << num(p.own_pose().theta()) << ","
                    << (p.ball_seen() ? 1 : 0) << ","
                    << (p.ball_seen() ? num(p.ball_position().x()) : "") << ","
                    << (p.ball_seen() ? num(p.ball_position().y()) : "") << ","
                    << p.teammates_size() << "," << p.opponents_size() << "," << p.radio_size()
                    << "," << v1::RefereeCommand_Name(p.referee().command()) << ","
                    << v1::PlayState_Name(p.referee().play()) << "\n";
    } else if (r.has_input()) {
      const v1::InputRecord& in = r.input();
      const v1::Command& c = in.command();
      std::string x, y, detail;
      if (in.has_place_ball()) {
        x = num(in.place_ball().position().x());
        y = num(in.place_ball().position().y());
      } else if (in.has_place_robot()) {
        x = num(in.place_robot().x());
        y = num(in.place_robot().y());
      } else if (in.has_referee()) {
        detail = v1::RefereeCommand_Name(in.referee().command());
      } else if (in.input_case() == v1::InputRecord::kSpeed) {
        detail = num(in.speed());
      }
      const bool cmd = in.has_command();
      inputs.file << at << in.effective_cycle() << "," << in.team() << "," << in.number() << ","
                  << input_kind(in) << "," << (cmd ? num(c.v_mps()) : "") << ","
                  << (cmd ? num(c.omega_radps()) : "") << ","
                  << (cmd ? num(c.kick_speed_mps()) : "") << "," << (cmd ? num(c.pan_rad()) : "")
                  << "," << (cmd ? std::to_string(c.radio_payload().size()) : "") << ","
                  << (cmd ? std::to_string(c.telemetry().size()) : "") << "," << x << "," << y
                  << "," << csv(detail) << "\n";
    } else if (r.has_event()) {
      const v1::MatchEvent& e = r.event();
      events.file << at << v1::EventKind_Name(e.kind()) << "," << e.team() << "," << e.number()
                  << "," << v1::RefereeCommand_Name(e.referee_command()) << ","
                  << (e.for_both_teams() ? 1 : 0) << ","
                  << (e.has_position() ? num(e.position().x()) : "") << ","
                  << (e.has_position() ? num(e.position().y()) : "") << "," << csv(e.text())
                  << "\n";
    } else if (r.has_radio()) {
      const v1::RadioRecord& rr = r.radio();
      radio.file << at << rr.team() << "," << rr.messages_sent() << "," << rr.bytes_sent() << ","
                 << rr.deliveries() << "," << rr.lost() << "\n";
    } else if (r.has_refbox()) {
      const v1::RefBoxWorldStateRecord& rb = r.refbox();
      refbox.file << at << rb.team() << "," << csv(rb.peer()) << "," << (rb.accepted() ? 1 : 0)
                  << "," << csv(rb.refusal()) << "," << rb.json().size() << "\n";
    } else if (r.has_groundtruth()) {
      const v1::GroundTruthFrame& g = r.groundtruth().frame();
      const std::string head =
          at + std::to_string(g.frame_number()) + "," + num(g.capture_time_s()) + ",";
      for (const v1::DetectedRobot& d : g.robots()) {
        groundtruth.file << head << "robot," << d.team() << "," << d.number() << ","
                         << num(d.pose().x()) << "," << num(d.pose().y()) << ","
                         << num(d.pose().theta()) << "," << num(d.confidence()) << "," << d.camera()
                         << "\n";
      }
      for (const v1::DetectedBall& d : g.balls()) {
        groundtruth.file << head << "ball,,," << num(d.position().x()) << ","
                         << num(d.position().y()) << ",," << num(d.confidence()) << ","
                         << d.camera() << "\n";
      }
    }
  }
  for (Table& t : tables) {
    t.file.flush();
    if (!t.file) out.error = std::string("writing ") + t.name + ".csv failed";
  }
  return out;
}

}  // namespace midsize::replay
