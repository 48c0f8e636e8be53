#include "midsize/replay/analysis.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string_view>
#include <variant>

#include "midsize/referee/referee.hpp"
#include "midsize/sim/model_codec.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/v1/team.pb.h"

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

namespace {

/// One cell of an exported table: nothing, a whole number, a real, a text.
using Cell = std::variant<std::monostate, std::uint64_t, double, std::string>;

std::string csv_text(const Cell& c) {
  if (const auto* i = std::get_if<std::uint64_t>(&c)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&c)) return num(*d);
  if (const auto* t = std::get_if<std::string>(&c)) return csv(*t);
  return "";
}

nlohmann::ordered_json json_value(const Cell& c) {
  if (const auto* i = std::get_if<std::uint64_t>(&c)) return *i;
  if (const auto* d = std::get_if<double>(&c)) return std::isfinite(*d) ? nlohmann::ordered_json(*d) : nlohmann::ordered_json();
  if (const auto* t = std::get_if<std::string>(&c)) return *t;
  return nullptr;
}

Cell whole(std::uint64_t v) { return v; }

/// One table, written as CSV (a header row, then a row per line) and/or as
/// JSON lines (an object per line, the same columns as keys, null for nothing).
class Table {
 public:
  Table(std::string name, std::vector<std::string> columns) : name_(std::move(name)), columns_(std::move(columns)) {}

  std::optional<std::string> open(const std::string& csv_dir, const std::string& jsonl_dir,
                                  std::vector<std::string>& files) {
    if (!csv_dir.empty()) {
      const std::string path = (std::filesystem::path(csv_dir) / (name_ + ".csv")).string();
      csv_.open(path);
      if (!csv_) return "cannot write " + path + ": " + std::strerror(errno);
      for (std::size_t k = 0; k < columns_.size(); ++k) csv_ << (k ? "," : "") << columns_[k];
      csv_ << "\n";
      files.push_back(path);
    }
    if (!jsonl_dir.empty()) {
      const std::string path = (std::filesystem::path(jsonl_dir) / (name_ + ".jsonl")).string();
      jsonl_.open(path);
      if (!jsonl_) return "cannot write " + path + ": " + std::strerror(errno);
      files.push_back(path);
    }
    return std::nullopt;
  }

  void row(const std::vector<Cell>& cells) {
    MIDSIZE_ASSERT(cells.size() == columns_.size());
    if (csv_.is_open()) {
      for (std::size_t k = 0; k < cells.size(); ++k) csv_ << (k ? "," : "") << csv_text(cells[k]);
      csv_ << "\n";
    }
    if (jsonl_.is_open()) {
      nlohmann::ordered_json o = nlohmann::ordered_json::object();  // the columns in their order
      for (std::size_t k = 0; k < cells.size(); ++k) o[columns_[k]] = json_value(cells[k]);
      jsonl_ << o.dump() << "\n";
    }
  }

  std::optional<std::string> close() {
    for (std::ofstream* f : {&csv_, &jsonl_}) {
      if (!f->is_open()) continue;
      f->flush();
      if (!*f) return "writing the " + name_ + " table failed";
      f->close();
    }
    return std::nullopt;
  }

 private:
  std::string name_;
  std::vector<std::string> columns_;
  std::ofstream csv_, jsonl_;
};

double sigma(double variance) { return variance > 0 ? std::sqrt(variance) : 0.0; }

}  // namespace

ExportResult export_tables(wire::LogReader& log, const std::string& csv_dir, const std::string& jsonl_dir) {
  ExportResult out;
  if (csv_dir.empty() && jsonl_dir.empty()) {
    out.error = "export needs a folder for the CSV tables or the JSON lines";
    return out;
  }
  for (const std::string& dir : {csv_dir, jsonl_dir}) {
    if (dir.empty()) continue;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) {
      out.error = "cannot create " + dir + ": " + ec.message();
      return out;
    }
  }
  // the columns of every table, with their units (docs/recording.md#export)
  Table ball("world_ball", {"cycle", "sim_time_s", "x_m", "y_m", "vx_mps", "vy_mps", "hash"});
  Table robots("world_robots", {"cycle", "sim_time_s", "team", "number", "x_m", "y_m", "theta_rad", "vx_mps",
                                "vy_mps", "omega_radps", "active"});
  Table percepts("percepts", {"cycle", "sim_time_s", "team", "number", "observed_time_s", "own_x_m", "own_y_m",
                              "own_theta_rad", "ball_seen", "ball_x_m", "ball_y_m", "teammates_seen",
                              "opponents_seen", "radio_messages", "referee_command", "play"});
  Table inputs("inputs", {"cycle", "sim_time_s", "effective_cycle", "team", "number", "kind", "v_mps",
                          "omega_radps", "kick_speed_mps", "pan_rad", "radio_bytes", "telemetry_bytes", "x_m",
                          "y_m", "detail"});
  Table telemetry("telemetry", {"cycle", "sim_time_s", "team", "number", "own_x_m", "own_y_m", "own_theta_rad",
                                "own_vx_mps", "own_vy_mps", "own_sigma_x_m", "own_sigma_y_m",
                                "own_sigma_theta_rad", "ball_known", "ball_x_m", "ball_y_m", "ball_vx_mps",
                                "ball_vy_mps", "ball_sigma_x_m", "ball_sigma_y_m", "ball_age_s", "intention",
                                "interceptor", "own_time_to_ball_s", "teammates_believed",
                                "opponents_believed", "approach_heading_rad", "approach_speed_mps",
                                "approach_predicted_s", "approach_fixed_predicted_s", "approach_refined",
                                "assert_predicted_fail", "assert_to_subgoal", "assert_subgoal_x_m", "assert_subgoal_y_m"});
  Table events("events", {"cycle", "sim_time_s", "kind", "team", "number", "referee_command", "for_both_teams",
                          "x_m", "y_m", "text"});
  Table radio("radio", {"cycle", "sim_time_s", "team", "messages_sent", "bytes_sent", "deliveries", "lost"});
  Table refbox("refbox", {"cycle", "sim_time_s", "team", "peer", "accepted", "refusal", "json_bytes"});
  Table groundtruth("groundtruth", {"cycle", "sim_time_s", "frame", "capture_time_s", "kind", "team", "number",
                                    "x_m", "y_m", "theta_rad", "confidence", "camera"});
  Table* tables[] = {&ball, &robots, &percepts, &inputs, &telemetry, &events, &radio, &refbox, &groundtruth};
  for (Table* t : tables) {
    if (auto err = t->open(csv_dir, jsonl_dir, out.files)) {
      out.error = *err;
      return out;
    }
  }
  const Cell none;
  log.rewind();
  v1::LogRecord r;
  v1::Telemetry report;
  while (log.next(r)) {
    const Cell cycle = whole(r.cycle()), t = r.sim_time_s();
    if (r.has_world()) {
      const v1::WorldFrame& f = r.world().frame();
      ball.row({cycle, t, f.ball().position().x(), f.ball().position().y(), f.ball().velocity().x(),
                f.ball().velocity().y(), whole(r.world().hash())});
      for (const v1::RobotStateMsg& rb : f.robots()) {
        robots.row({cycle, t, whole(rb.team()), whole(rb.number()), rb.pose().x(), rb.pose().y(), rb.pose().theta(),
                    rb.velocity().x(), rb.velocity().y(), rb.omega_radps(), whole(rb.active() ? 1 : 0)});
      }
    } else if (r.has_percept()) {
      const v1::Percept& p = r.percept().percept();
      const bool seen = p.ball_seen();
      percepts.row({cycle, t, whole(r.percept().team()), whole(r.percept().number()), p.observed_time_s(),
                    p.own_pose().x(), p.own_pose().y(), p.own_pose().theta(), whole(seen ? 1 : 0),
                    seen ? Cell(p.ball_position().x()) : none, seen ? Cell(p.ball_position().y()) : none,
                    whole(static_cast<std::uint64_t>(p.teammates_size())),
                    whole(static_cast<std::uint64_t>(p.opponents_size())),
                    whole(static_cast<std::uint64_t>(p.radio_size())),
                    v1::RefereeCommand_Name(p.referee().command()), v1::PlayState_Name(p.referee().play())});
    } else if (r.has_input()) {
      const v1::InputRecord& in = r.input();
      const v1::Command& c = in.command();
      Cell x = none, y = none, detail = none;
      if (in.has_place_ball()) {
        x = in.place_ball().position().x();
        y = in.place_ball().position().y();
      } else if (in.has_place_robot()) {
        x = in.place_robot().x();
        y = in.place_robot().y();
      } else if (in.has_referee()) {
        detail = v1::RefereeCommand_Name(in.referee().command());
      } else if (in.input_case() == v1::InputRecord::kSpeed) {
        detail = num(in.speed());
      }
      const bool cmd = in.has_command();
      inputs.row({cycle, t, whole(in.effective_cycle()), whole(in.team()), whole(in.number()), input_kind(in),
                  cmd ? Cell(c.v_mps()) : none, cmd ? Cell(c.omega_radps()) : none,
                  cmd ? Cell(c.kick_speed_mps()) : none, cmd ? Cell(c.pan_rad()) : none,
                  cmd ? whole(c.radio_payload().size()) : none, cmd ? whole(c.telemetry().size()) : none, x, y,
                  detail});
      // what the bot believed and intended in that cycle, when it said so
      if (cmd && !c.telemetry().empty() && report.ParseFromString(c.telemetry())) {
        Cell own_time = none;
        for (const v1::TeammateTime& tt : report.times())
          if (tt.number() == in.number()) own_time = tt.time_s();
        const bool known = report.ball_known();
        const v1::PointBelief& b = report.ball();
        const bool refining = report.has_refinement();
        const v1::ApproachRefinement& a = report.refinement();
        const bool asserting = report.has_assertion();
        const v1::ApproachAssertion& g = report.assertion();
        telemetry.row({cycle, t, whole(in.team()), whole(in.number()), report.own_pose().x(), report.own_pose().y(),
                       report.own_pose().theta(), report.own_velocity().x(), report.own_velocity().y(),
                       sigma(report.own_var_xx()), sigma(report.own_var_yy()), sigma(report.own_var_theta()),
                       whole(known ? 1 : 0), known ? Cell(b.position().x()) : none,
                       known ? Cell(b.position().y()) : none, known ? Cell(b.velocity().x()) : none,
                       known ? Cell(b.velocity().y()) : none, known ? Cell(sigma(b.var_xx())) : none,
                       known ? Cell(sigma(b.var_yy())) : none, known ? Cell(b.age_s()) : none,
                       v1::Intention_Name(report.intention()),
                       report.interceptor() != 0 ? whole(report.interceptor()) : none, own_time,
                       whole(static_cast<std::uint64_t>(report.teammates_size())),
                       whole(static_cast<std::uint64_t>(report.opponents_size())),
                       refining ? Cell(a.heading_rad()) : none, refining ? Cell(a.speed_mps()) : none,
                       refining ? Cell(a.predicted_s()) : none, refining ? Cell(a.fixed_predicted_s()) : none,
                       refining ? whole(a.refined() ? 1 : 0) : none,
                       asserting ? whole(g.predicted_fail() ? 1 : 0) : none,
                       asserting ? whole(g.to_subgoal() ? 1 : 0) : none,
                       asserting && g.to_subgoal() ? Cell(g.subgoal_x_m()) : none,
                       asserting && g.to_subgoal() ? Cell(g.subgoal_y_m()) : none});
      }
    } else if (r.has_event()) {
      const v1::MatchEvent& e = r.event();
      events.row({cycle, t, v1::EventKind_Name(e.kind()), whole(e.team()), whole(e.number()),
                  v1::RefereeCommand_Name(e.referee_command()), whole(e.for_both_teams() ? 1 : 0),
                  e.has_position() ? Cell(e.position().x()) : none, e.has_position() ? Cell(e.position().y()) : none,
                  e.text()});
    } else if (r.has_radio()) {
      const v1::RadioRecord& rr = r.radio();
      radio.row({cycle, t, whole(rr.team()), whole(rr.messages_sent()), whole(rr.bytes_sent()),
                 whole(rr.deliveries()), whole(rr.lost())});
    } else if (r.has_refbox()) {
      const v1::RefBoxWorldStateRecord& rb = r.refbox();
      refbox.row({cycle, t, whole(rb.team()), rb.peer(), whole(rb.accepted() ? 1 : 0), rb.refusal(),
                  whole(rb.json().size())});
    } else if (r.has_groundtruth()) {
      const v1::GroundTruthFrame& g = r.groundtruth().frame();
      for (const v1::DetectedRobot& d : g.robots()) {
        groundtruth.row({cycle, t, whole(g.frame_number()), g.capture_time_s(), std::string("robot"), whole(d.team()),
                         whole(d.number()), d.pose().x(), d.pose().y(), d.pose().theta(), d.confidence(),
                         whole(d.camera())});
      }
      for (const v1::DetectedBall& d : g.balls()) {
        groundtruth.row({cycle, t, whole(g.frame_number()), g.capture_time_s(), std::string("ball"), none, none,
                         d.position().x(), d.position().y(), none, d.confidence(), whole(d.camera())});
      }
    }
  }
  for (Table* table : tables) {
    if (auto err = table->close(); err && !out.error) out.error = *err;
  }
  return out;
}

}  // namespace midsize::replay
