#include "midsize/replay/eval.hpp"

#include <algorithm>
#include <filesystem>
#include <bit>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <string_view>
#include <unordered_map>

#include "midsize/replay/groundtruth.hpp"
#include "midsize/sim/model_codec.hpp"
#include "midsize/v1/team.pb.h"

namespace midsize::replay {
namespace {

constexpr std::uint8_t kNoReport = 0xff;

struct Truth {
  float x = 0, y = 0, theta = 0;
};

/// Per recorded cycle: the true ball and whether it was free in running play.
struct CycleTruth {
  float ball_x = 0, ball_y = 0;
  bool recorded = false;
  bool free_ball = false;
};

/// What one robot's telemetry said for one cycle.
struct Report {
  std::uint8_t intention = kNoReport;
  std::uint8_t interceptor = 0;
  bool field_player = false;  // it predicted times (the goalie does not)
};

double mean(const std::vector<float>& v) {
  if (v.empty()) return 0.0;
  double sum = 0.0;
  for (float x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

/// The 95th percentile (nearest rank) of `v`, which it reorders.
double p95(std::vector<float>& v) {
  if (v.empty()) return 0.0;
  const std::size_t rank =
      static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size()))) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank), v.end());
  return v[rank];
}

double wrap_deg(double rad) {
  double d = std::remainder(rad, 2.0 * std::numbers::pi);
  return std::abs(d) * 180.0 / std::numbers::pi;
}

class Evaluator {
 public:
  explicit Evaluator(const v1::LogHeader& header) {
    out_.summary = summary_of_header(header);
    const v1::MatchInfo& m = header.match();
    for (int t = 0; t < m.teams_size() && t < 2; ++t) out_.teams[t].name = m.teams(t).name();
    for (const v1::RobotInfo& r : m.robots()) {
      RobotEvaluation e;
      e.team = r.team();
      e.number = r.number();
      e.type = r.type();
      index_[{r.team(), r.number()}] = out_.robots.size();
      out_.robots.push_back(e);
    }
    n_ = out_.robots.size();
    possession_cycles_.assign(n_, 0);
    loc_err_.resize(n_);
    heading_err_.resize(n_);
    ball_err_.resize(n_);
    if (Result<sim::MatchModel> decoded = sim::decode_model(header.match_model())) {
      model_ = std::move(*decoded);
      possession_ = Possession(model_->referee.possession_gap_s);
      cycle_s_ = model_->rates.control_cycle_s;
      cameras_ = groundtruth::cameras_of(model_->groundtruth);
    }
  }

  void add(const v1::LogRecord& r) {
    add_to_summary(r, out_.summary);
    switch (r.body_case()) {
      case v1::LogRecord::kWorld:
        world(r.world().frame());
        break;
      case v1::LogRecord::kInput:
        if (r.input().has_command()) command(r.input());
        break;
      case v1::LogRecord::kEvent: {
        const v1::MatchEvent& e = r.event();
        EventLine line{e.sim_time_s(), e.cycle(), event_kind_name(e.kind()), "", -1,
                       e.number(),     e.text()};
        const bool referee =
            e.kind() == v1::EVENT_KIND_REFEREE || e.kind() == v1::EVENT_KIND_REFEREE_PROPOSAL;
        if (referee && e.referee_command() != v1::REFEREE_COMMAND_NONE) {
          const std::string& name = v1::RefereeCommand_Name(e.referee_command());
          line.referee_command =
              name.size() > 16 ? name.substr(std::string_view("REFEREE_COMMAND_").size()) : name;
        }
        // a referee decision names its team unless it is for both; other events name a robot
        const bool has_team = referee ? !e.for_both_teams() : e.number() > 0;
        if (has_team && e.team() < 2) line.team = static_cast<int>(e.team());
        if (referee && !e.for_both_teams()) line.number = 0;
        out_.events.push_back(std::move(line));
        break;
      }
      case v1::LogRecord::kRadio:
        if (r.radio().team() < 2) last_radio_[r.radio().team()] = r.radio();
        break;
      case v1::LogRecord::kGroundtruth:
        ++out_.detection_frames;
        if (model_ && !cameras_.empty()) {
          from_record(r.groundtruth(), *model_, gt_frame_, gt_truth_);
          out_.groundtruth.add(gt_frame_, *model_, gt_truth_, cameras_);
        }
        break;
      default:
        break;
    }
  }

  MatchEvaluation finish(const wire::ReadReport& report) {
    out_.summary.read = report;
    for (std::size_t k = 0; k < n_; ++k) {
      RobotEvaluation& e = out_.robots[k];
      e.loc_err_mean_m = mean(loc_err_[k]);
      e.loc_err_p95_m = p95(loc_err_[k]);
      e.heading_err_mean_deg = mean(heading_err_[k]);
      e.heading_err_p95_deg = p95(heading_err_[k]);
      e.ball_belief_cycles = ball_err_[k].size();
      e.ball_err_mean_m = mean(ball_err_[k]);
      e.ball_err_p95_m = p95(ball_err_[k]);
      e.possession_s = static_cast<double>(possession_cycles_[k]) * cycle_s_;
      if (e.team < 2) out_.teams[e.team].possession_s += e.possession_s;
    }
    tally_interceptors();
    const double duration_s = out_.summary.duration_s;
    for (int t = 0; t < 2; ++t) {
      const v1::RadioRecord& rr = last_radio_[t];
      TeamEvaluation& te = out_.teams[t];
      te.radio_messages = rr.messages_sent();
      const double pairs = static_cast<double>(rr.deliveries() + rr.lost());
      te.radio_delivery_rate = pairs > 0 ? static_cast<double>(rr.deliveries()) / pairs : 0.0;
      te.radio_bytes_per_s = duration_s > 0 ? static_cast<double>(rr.bytes_sent()) / duration_s : 0;
    }
    return std::move(out_);
  }

 private:
  /// The slot of a recorded cycle in the per-cycle arrays, made on its first
  /// world record: memory follows the records, whatever cycle numbers a
  /// damaged log holds.
  std::size_t slot_for(std::uint64_t cycle) {
    const auto [it, fresh] = slot_.emplace(cycle, cycles_.size());
    if (fresh) {
      cycles_.emplace_back();
      truth_.resize(truth_.size() + n_);
      reports_.resize(reports_.size() + n_);
    }
    return it->second;
  }

  void world(const v1::WorldFrame& f) {
    if (n_ == 0) return;
    const std::size_t c = slot_for(f.cycle());
    CycleTruth& cycle = cycles_[c];
    const int robots = std::min<int>(f.robots_size(), static_cast<int>(n_));
    for (int k = 0; k < robots; ++k) {
      const v1::RobotStateMsg& r = f.robots(k);
      truth_[c * n_ + static_cast<std::size_t>(k)] = {static_cast<float>(r.pose().x()),
                                                      static_cast<float>(r.pose().y()),
                                                      static_cast<float>(r.pose().theta())};
    }
    cycle.ball_x = static_cast<float>(f.ball().position().x());
    cycle.ball_y = static_cast<float>(f.ball().position().y());
    cycle.recorded = true;
    possession_.add(f);
    const int holder = possession_.holder();
    if (holder >= 0 && static_cast<std::size_t>(holder) < n_) ++possession_cycles_[static_cast<std::size_t>(holder)];
    cycle.free_ball = possession_.free_ball();
  }

  void command(const v1::InputRecord& in) {
    const auto it = index_.find({in.team(), in.number()});
    if (it == index_.end()) return;
    const std::size_t k = it->second;
    const v1::Command& c = in.command();
    if (c.telemetry().empty()) return;
    if (!telemetry_.ParseFromString(c.telemetry())) {
      ++out_.robots[k].telemetry_unreadable;
      return;
    }
    ++out_.robots[k].telemetry_cycles;
    const auto slot = slot_.find(c.cycle());
    if (slot == slot_.end()) return;  // no world record of that cycle to compare with
    const std::size_t cycle = slot->second;
    const Truth& truth = truth_[cycle * n_ + k];
    const v1::Pose2& own = telemetry_.own_pose();
    loc_err_[k].push_back(static_cast<float>(std::hypot(own.x() - truth.x, own.y() - truth.y)));
    heading_err_[k].push_back(static_cast<float>(wrap_deg(own.theta() - truth.theta)));
    if (telemetry_.ball_known()) {
      const CycleTruth& truth_c = cycles_[cycle];
      ball_err_[k].push_back(
          static_cast<float>(std::hypot(telemetry_.ball().position().x() - truth_c.ball_x,
                                        telemetry_.ball().position().y() - truth_c.ball_y)));
    }
    Report& rep = reports_[cycle * n_ + k];
    rep.intention =
        static_cast<std::uint8_t>(std::clamp<int>(telemetry_.intention(), 0, v1::Intention_MAX));
    rep.interceptor =
        static_cast<std::uint8_t>(std::min<std::uint32_t>(telemetry_.interceptor(), 254));
    rep.field_player = telemetry_.times_size() > 0;
  }

  void tally_interceptors() {
    for (int t = 0; t < 2; ++t) {
      std::uint64_t base = 0, none = 0, one = 0, more = 0, agreed = 0, switches = 0;
      std::size_t going_last = n_;  // the last robot seen going alone (n_: none yet)
      for (std::size_t c = 0; c < cycles_.size(); ++c) {
        if (!cycles_[c].free_ball) {
          going_last = n_;  // a stoppage or a possession ends the run
          continue;
        }
        int reporting = 0, approaching = 0, voters = 0;
        std::size_t going = n_;
        int named = -1;
        bool agree = true;
        for (std::size_t k = 0; k < n_; ++k) {
          if (out_.robots[k].team != static_cast<std::uint32_t>(t)) continue;
          const Report& rep = reports_[c * n_ + k];
          if (rep.intention == kNoReport) continue;
          ++reporting;
          if (rep.intention == v1::INTENTION_APPROACH_BALL) {
            ++approaching;
            going = k;
          }
          if (!rep.field_player) continue;  // the goalie predicts nobody's time
          ++voters;
          if (named < 0) named = rep.interceptor;
          agree = agree && named == rep.interceptor;
        }
        if (reporting == 0) continue;
        ++base;
        if (approaching == 0) ++none;
        if (approaching == 1) {
          ++one;
          switches += going_last != n_ && going_last != going;
          going_last = going;
        }
        if (approaching >= 2) ++more;
        if (voters > 0 && agree) ++agreed;
      }
      TeamEvaluation& te = out_.teams[t];
      te.free_ball_cycles = base;
      if (base == 0) continue;
      const double b = static_cast<double>(base);
      te.interceptors_0_rate = static_cast<double>(none) / b;
      te.single_interceptor_rate = static_cast<double>(one) / b;
      te.interceptors_2plus_rate = static_cast<double>(more) / b;
      te.agreement_rate = static_cast<double>(agreed) / b;
      te.interceptor_switches_per_min = static_cast<double>(switches) / (b * cycle_s_ / 60.0);
    }
  }

  MatchEvaluation out_;
  std::size_t n_ = 0;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> index_;
  std::vector<std::vector<float>> loc_err_, heading_err_, ball_err_;
  std::unordered_map<std::uint64_t, std::size_t> slot_;  // cycle -> slot
  std::vector<CycleTruth> cycles_;                       // by slot
  std::vector<Truth> truth_;                             // [slot * robots + robot]
  std::vector<Report> reports_;                          // [slot * robots + robot]
  std::vector<std::uint64_t> possession_cycles_;
  Possession possession_{0.3};
  double cycle_s_ = 0.01;
  v1::RadioRecord last_radio_[2];
  std::optional<sim::MatchModel> model_;
  std::vector<groundtruth::Camera> cameras_;
  groundtruth::Frame gt_frame_;
  sim::WorldState gt_truth_;
  v1::Telemetry telemetry_;
};

}  // namespace

MatchEvaluation evaluate(wire::LogReader& log) {
  Evaluator ev(log.header());
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) ev.add(r);
  return ev.finish(log.report());
}

void Possession::add(const v1::WorldFrame& f) {
  mask_ = 0;
  for (int k = 0; k < f.robots_size() && k < 64; ++k)
    if (f.robots(k).touching_ball()) mask_ |= std::uint64_t{1} << k;
  touching_ = std::popcount(mask_);
  const double t = f.sim_time_s();
  if (touching_ == 1) {
    holder_ = std::countr_zero(mask_);
    last_touch_s_ = t;
  } else if (touching_ > 1) {
    holder_ = -1;  // contested
  } else if (holder_ >= 0 && t - last_touch_s_ > gap_s_) {
    holder_ = -1;
  }
  running_ = f.state() == v1::GAME_STATE_RUNNING && f.referee().play() == v1::PLAY_STATE_RUNNING;
}

std::string oracle_report_path(const std::string& log_path) {
  std::filesystem::path p(log_path);
  if (p.extension() == ".mslog") p.replace_extension();
  return p.string() + ".oracle.json";
}

std::optional<std::string> add_oracle(MatchEvaluation& e, const nlohmann::json& report,
                                      const nlohmann::json& identity) {
  if (!report.is_object() || !report.contains("recording") || !report.contains("teams") ||
      !report["teams"].is_array() || report["teams"].size() != 2)
    return "not an oracle report (midsize-replay oracle writes one): it lacks \"recording\" or two \"teams\"";
  if (report["recording"] != identity)
    return "the oracle report is of another recording: it names " + report["recording"].dump() +
           ", this recording is " + identity.dump();
  try {
    for (int t = 0; t < 2; ++t) {
      const nlohmann::json& team = report["teams"][static_cast<std::size_t>(t)];
      e.teams[t].quickest_decisions = team.at("decisions").get<std::uint64_t>();
      e.teams[t].quickest_ties = team.at("ties").get<std::uint64_t>();
      e.teams[t].quickest_rate = e.teams[t].quickest_decisions ? team.at("quickest_rate").get<double>() : -1.0;
    }
  } catch (const nlohmann::json::exception& x) {
    return std::string("the oracle report's teams are not readable: ") + x.what();
  }
  return std::nullopt;
}

namespace {

/// Rounded for reading; the JSON keeps what a comparison needs (0.1 mm, 0.001).
double round_to(double x, double step) { return std::round(x / step) * step; }

}  // namespace

nlohmann::json to_json(const MatchEvaluation& e) {
  using nlohmann::json;
  const LogSummary& s = e.summary;
  json out;
  out["match"] = {{"name", s.match_name},
                  {"teams", {s.teams[0], s.teams[1]}},
                  {"score", {s.score[0], s.score[1]}},
                  {"mode", s.mode},
                  {"seed", s.seed},
                  {"duration_s", s.duration_s},
                  {"cycles", s.cycles},
                  {"reproducible", s.reproducible()},
                  {"not_reproducible", s.not_reproducible},
                  {"phase_at_end", s.phase}};
  json events = json::array();
  for (const EventLine& ev : e.events) {
    json j = {{"t_s", ev.sim_time_s}, {"cycle", ev.cycle}, {"kind", ev.kind}, {"text", ev.text}};
    if (!ev.referee_command.empty()) j["referee_command"] = ev.referee_command;
    if (ev.team >= 0) j["team"] = ev.team;
    if (ev.number > 0) j["number"] = ev.number;
    events.push_back(std::move(j));
  }
  out["events"] = std::move(events);
  json robots = json::array();
  for (const RobotEvaluation& r : e.robots) {
    robots.push_back({{"team", r.team},
                      {"number", r.number},
                      {"type", r.type},
                      {"telemetry_cycles", r.telemetry_cycles},
                      {"telemetry_unreadable", r.telemetry_unreadable},
                      {"loc_err_mean_m", round_to(r.loc_err_mean_m, 1e-4)},
                      {"loc_err_p95_m", round_to(r.loc_err_p95_m, 1e-4)},
                      {"heading_err_mean_deg", round_to(r.heading_err_mean_deg, 1e-3)},
                      {"heading_err_p95_deg", round_to(r.heading_err_p95_deg, 1e-3)},
                      {"ball_belief_cycles", r.ball_belief_cycles},
                      {"ball_err_mean_m", round_to(r.ball_err_mean_m, 1e-4)},
                      {"ball_err_p95_m", round_to(r.ball_err_p95_m, 1e-4)},
                      {"possession_s", round_to(r.possession_s, 1e-3)}});
  }
  out["robots"] = std::move(robots);
  json teams = json::array();
  for (const TeamEvaluation& t : e.teams) {
    teams.push_back({{"name", t.name},
                     {"free_ball_cycles", t.free_ball_cycles},
                     {"interceptors_0_rate", round_to(t.interceptors_0_rate, 1e-4)},
                     {"single_interceptor_rate", round_to(t.single_interceptor_rate, 1e-4)},
                     {"interceptors_2plus_rate", round_to(t.interceptors_2plus_rate, 1e-4)},
                     {"agreement_rate", round_to(t.agreement_rate, 1e-4)},
                     {"interceptor_switches_per_min", round_to(t.interceptor_switches_per_min, 1e-3)},
                     {"possession_s", round_to(t.possession_s, 1e-3)},
                     {"quickest_rate", t.quickest_rate < 0 ? json(nullptr) : json(round_to(t.quickest_rate, 1e-4))},
                     {"quickest_decisions", t.quickest_decisions},
                     {"radio_messages", t.radio_messages},
                     {"radio_delivery_rate", round_to(t.radio_delivery_rate, 1e-4)},
                     {"radio_bytes_per_s", round_to(t.radio_bytes_per_s, 0.1)}});
  }
  out["teams"] = std::move(teams);
  out["groundtruth"] = {{"detection_frames", e.detection_frames}};
  if (e.groundtruth.frames > 0) out["groundtruth"]["accuracy"] = e.groundtruth.to_json();
  out["file"] = {{"records", s.read.records},
                 {"skipped_bytes", s.read.skipped_bytes},
                 {"damaged_stretches", s.read.damaged_stretches},
                 {"truncated", s.read.truncated},
                 {"summary", s.read.summary()}};
  return out;
}

std::string to_text(const MatchEvaluation& e) {
  const LogSummary& s = e.summary;
  std::string out;
  char line[256];
  auto add = [&](const char* fmt, auto... args) {
    std::snprintf(line, sizeof line, fmt, args...);
    out += line;
  };
  add("%s: %s %d:%d %s, %.1f s sim time (%s, seed %llu), %s\n",
      s.match_name.empty() ? "match" : s.match_name.c_str(), s.teams[0].c_str(), s.score[0],
      s.score[1], s.teams[1].c_str(), s.duration_s, s.mode.c_str(),
      static_cast<unsigned long long>(s.seed),
      s.reproducible() ? "reproducible"
                       : ("not reproducible: " + s.not_reproducible.front() +
                          (s.not_reproducible.size() > 1
                               ? " (and " + std::to_string(s.not_reproducible.size() - 1) + " more)"
                               : std::string()))
                             .c_str());
  out += "\nevents\n";
  for (const EventLine& ev : e.events) {
    if (ev.kind == "ROBOT_CLAIMED" || ev.kind == "REFEREE_PROPOSAL") continue;  // counted below
    std::string what = ev.referee_command.empty() ? ev.kind : ev.referee_command;
    if (ev.team >= 0 && ev.team < 2) what.append(" ").append(s.teams[ev.team]);
    if (ev.number > 0) what.append(" ").append(std::to_string(ev.number));
    add("  %8.2f s  %-22s %s\n", ev.sim_time_s, what.c_str(), ev.text.c_str());
  }
  std::string counts;
  for (const auto& [kind, count] : s.events) counts += " " + kind + "=" + std::to_string(count);
  add("  counts:%s\n", counts.c_str());
  out +=
      "\nrobots        type      telemetry  loc err mean/p95 m  heading mean/p95 deg"
      "  ball err mean/p95 m  possession s\n";
  for (const RobotEvaluation& r : e.robots) {
    const std::string who = (r.team < 2 ? s.teams[r.team] : "?") + " " + std::to_string(r.number);
    if (r.telemetry_cycles == 0) {
      add("  %-12s %-9s %9s  %18s  %20s  %19s  %12.2f\n", who.c_str(), r.type.c_str(), "none", "-",
          "-", "-", r.possession_s);
      continue;
    }
    char ball[32] = "-";
    if (r.ball_belief_cycles > 0) {
      std::snprintf(ball, sizeof ball, "%8.3f / %8.3f", r.ball_err_mean_m, r.ball_err_p95_m);
    }
    add("  %-12s %-9s %9llu  %8.3f / %7.3f  %9.2f / %8.2f  %19s  %12.2f\n", who.c_str(),
        r.type.c_str(), static_cast<unsigned long long>(r.telemetry_cycles), r.loc_err_mean_m,
        r.loc_err_p95_m, r.heading_err_mean_deg, r.heading_err_p95_deg, ball, r.possession_s);
  }
  out +=
      "\nteams         free-ball cycles  0 going  1 going  2+ going  agreement  switches/min"
      "  possession s  radio delivered  radio B/s\n";
  for (const TeamEvaluation& t : e.teams) {
    add("  %-12s %16llu  %7.3f  %7.3f  %8.3f  %9.3f  %12.1f  %12.2f  %15.3f  %9.0f\n", t.name.c_str(),
        static_cast<unsigned long long>(t.free_ball_cycles), t.interceptors_0_rate,
        t.single_interceptor_rate, t.interceptors_2plus_rate, t.agreement_rate,
        t.interceptor_switches_per_min, t.possession_s,
        t.radio_delivery_rate, t.radio_bytes_per_s);
  }
  if (e.teams[0].quickest_decisions + e.teams[1].quickest_decisions > 0) {
    out += "\nchose the quickest (the oracle's roll-outs)\n";
    for (const TeamEvaluation& t : e.teams) {
      if (t.quickest_decisions == 0) {
        add("  %-12s no decision judged\n", t.name.c_str());
        continue;
      }
      add("  %-12s %5.1f %% of %llu decisions (%llu of them ties)\n", t.name.c_str(),
          100.0 * t.quickest_rate, static_cast<unsigned long long>(t.quickest_decisions),
          static_cast<unsigned long long>(t.quickest_ties));
    }
  }
  if (e.detection_frames == 0) {
    out += "\nground truth: no detection frames in this recording\n";
  } else {
    out += "\nground truth: " + e.groundtruth.summary() + "\n";
  }
  add("\nfile: %s\n", s.read.summary().c_str());
  return out;
}

}  // namespace midsize::replay
