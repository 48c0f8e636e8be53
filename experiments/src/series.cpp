#include "midsize/experiments/series.hpp"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>

#include "midsize/sim/model_codec.hpp"

namespace midsize::experiments {
namespace {

using nlohmann::json;

constexpr double kShotSpeedUp_mps = 1.0;  // a kick, not a push: the ball this much faster in one cycle
constexpr double kShotMouthMargin_m = 0.5;
constexpr double kBriefTouch_s = 0.5;      // a possession this short that ends with the ball free ...
constexpr double kKickSpeed_mps = 2.5;     // ... and the ball never this fast: pushed away, not kicked

double round_to(double v, double step) { return std::round(v / step) * step; }

json interval_json(const Interval& i) {
  return {{"n", i.n}, {"mean", round_to(i.mean, 1e-4)}, {"ci95", {round_to(i.lo, 1e-4), round_to(i.hi, 1e-4)}},
          {"median", round_to(i.median, 1e-4)}};
}

json test_json(const MannWhitney& t) {
  return {{"test", "Mann-Whitney U, two-sided, normal approximation (tie and continuity corrected)"},
          {"n_a", t.n_a}, {"n_b", t.n_b}, {"u", t.u}, {"z", round_to(t.z, 1e-4)}, {"p", round_to(t.p, 1e-5)}};
}

}  // namespace

MatchFigures match_figures(wire::LogReader& log, const replay::MatchEvaluation& e, std::uint64_t seed) {
  MatchFigures m;
  m.seed = seed;
  for (int t = 0; t < 2; ++t) {
    m.teams[t] = e.summary.teams[t];
    m.goals[t] = e.summary.score[t];
    m.single_interceptor_rate[t] = e.teams[t].single_interceptor_rate;
    m.agreement_rate[t] = e.teams[t].agreement_rate;
    m.switches_per_min[t] = e.teams[t].interceptor_switches_per_min;
    m.quickest_rate[t] = e.teams[t].quickest_rate;
  }
  m.duration_s = e.summary.duration_s;
  const Result<sim::MatchModel> model = sim::decode_model(log.header().match_model());
  if (!model) return m;
  const sim::FieldDef& field = model->field;

  // the free-ball stretches, as eval judges possession
  replay::Possession possession(model->referee.possession_gap_s);
  bool in_stretch = false;
  double stretch_from_s = 0;
  int pending_team = -1;        // a won stretch waiting for its team's shot
  double pending_from_s = 0;
  double last_speed = 0;
  std::uint64_t touched_before = 0;
  int held_by = -1;          // the holder of the possession under way (a robot index), -1: none
  double held_from_s = 0, held_top_speed = 0;
  v1::LogRecord r;
  log.rewind();
  while (log.next(r)) {
    if (!r.has_world()) continue;
    const v1::WorldFrame& f = r.world().frame();
    const double t = f.sim_time_s();
    possession.add(f);
    const std::uint64_t touching = possession.touching_mask();
    const int possessor = possession.holder();
    const bool running = possession.running();
    const bool free_ball = possession.free_ball();
    const int possessor_team = possessor >= 0 ? static_cast<int>(f.robots(possessor).team()) : -1;
    if (!running) {
      if (in_stretch) ++m.stretches_stopped;
      in_stretch = false;
      pending_team = -1;
    } else if (free_ball && !in_stretch) {
      in_stretch = true;
      stretch_from_s = t;
    } else if (in_stretch && possessor_team >= 0 && possessor_team < 2) {
      m.to_possession_s[possessor_team].push_back(t - stretch_from_s);
      in_stretch = false;
      pending_team = possessor_team;
      pending_from_s = stretch_from_s;
    } else if (pending_team >= 0 && possessor_team >= 0 && possessor_team != pending_team) {
      pending_team = -1;  // the other team has it now
    }
    // a shot of the waiting team: a kick at its touch, toward the opponents' goal mouth
    const double vx = f.ball().velocity().x(), vy = f.ball().velocity().y();
    const double speed = std::hypot(vx, vy);
    if (running && pending_team >= 0 && speed - last_speed >= kShotSpeedUp_mps) {
      bool team_touched = false;
      for (int k = 0; k < f.robots_size() && k < 64; ++k)
        team_touched = team_touched || (((touching | touched_before) >> k & 1u) &&
                                        static_cast<int>(f.robots(k).team()) == pending_team);
      const double sign = pending_team == 0 ? 1.0 : -1.0;  // team 0 attacks +x
      const double goal_x = sign * field.half_length();
      const double bx = f.ball().position().x(), by = f.ball().position().y();
      if (team_touched && vx * sign > 0) {
        const double y_at_goal = by + vy * (goal_x - bx) / vx;
        if (std::abs(y_at_goal) <= 0.5 * field.goal_width_m + kShotMouthMargin_m) {
          m.to_shot_s[pending_team].push_back(t - pending_from_s);
          pending_team = -1;
        }
      }
    }
    // the ball pushed away: a brief possession that leaves it free, not kicked
    if (possessor >= 0 && possessor != held_by) {
      held_by = possessor;
      held_from_s = t;
      held_top_speed = 0;
    }
    if (held_by >= 0) held_top_speed = std::max(held_top_speed, speed);
    if (held_by >= 0 && possessor < 0) {
      const int team = static_cast<int>(f.robots(held_by).team());
      if (running && free_ball && t - held_from_s < kBriefTouch_s && held_top_speed < kKickSpeed_mps && team >= 0 &&
          team < 2)
        ++m.pushed_away[team];
      held_by = -1;
    }
    last_speed = speed;
    touched_before = touching;
  }
  log.rewind();
  return m;
}

Interval interval95(const std::vector<double>& values) {
  Interval out;
  out.n = values.size();
  if (values.empty()) return out;
  out.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(out.n);
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  out.median = out.n % 2 ? sorted[out.n / 2] : 0.5 * (sorted[out.n / 2 - 1] + sorted[out.n / 2]);
  if (out.n < 2) {
    out.lo = out.hi = out.mean;
    return out;
  }
  double ss = 0;
  for (double v : values) ss += (v - out.mean) * (v - out.mean);
  const double sd = std::sqrt(ss / static_cast<double>(out.n - 1));
  const boost::math::students_t t(static_cast<double>(out.n - 1));
  const double half = boost::math::quantile(boost::math::complement(t, 0.025)) * sd / std::sqrt(static_cast<double>(out.n));
  out.lo = out.mean - half;
  out.hi = out.mean + half;
  return out;
}

MannWhitney mann_whitney(const std::vector<double>& a, const std::vector<double>& b) {
  MannWhitney out;
  out.n_a = a.size();
  out.n_b = b.size();
  if (a.empty() || b.empty()) return out;
  // ranks of the pooled sample, ties given their mean rank
  std::vector<std::pair<double, int>> pooled;
  for (double v : a) pooled.push_back({v, 0});
  for (double v : b) pooled.push_back({v, 1});
  std::sort(pooled.begin(), pooled.end());
  const double n = static_cast<double>(pooled.size());
  double rank_sum_a = 0, tie_term = 0;
  for (std::size_t i = 0; i < pooled.size();) {
    std::size_t j = i;
    while (j < pooled.size() && pooled[j].first == pooled[i].first) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + 1 + j);  // ranks i+1 .. j
    for (std::size_t k = i; k < j; ++k)
      if (pooled[k].second == 0) rank_sum_a += mean_rank;
    const double ties = static_cast<double>(j - i);
    tie_term += ties * ties * ties - ties;
    i = j;
  }
  const double na = static_cast<double>(out.n_a), nb = static_cast<double>(out.n_b);
  out.u = rank_sum_a - na * (na + 1) / 2;
  const double mu = na * nb / 2;
  const double var = na * nb / 12 * ((n + 1) - tie_term / (n * (n - 1)));
  if (!(var > 0)) return out;  // every value the same: no evidence either way
  const double diff = out.u - mu;
  const double corrected = diff == 0 ? 0.0 : (std::abs(diff) - 0.5) * (diff > 0 ? 1 : -1);
  out.z = corrected / std::sqrt(var);
  const boost::math::normal normal;
  out.p = std::min(1.0, 2 * boost::math::cdf(boost::math::complement(normal, std::abs(out.z))));
  return out;
}

namespace {

// every measure of a series, each a list of values: per match, or pooled intervals
std::map<std::string, std::vector<double>> measures(const std::vector<MatchFigures>& series, int team /* -1: both */) {
  std::map<std::string, std::vector<double>> m;
  for (const MatchFigures& f : series)
    for (int t = 0; t < 2; ++t) {
      if (team >= 0 && t != team) continue;
      m["goals_per_match"].push_back(f.goals[t]);
      m["single_interceptor_rate"].push_back(f.single_interceptor_rate[t]);
      m["agreement_rate"].push_back(f.agreement_rate[t]);
      m["interceptor_switches_per_min"].push_back(f.switches_per_min[t]);
      if (f.quickest_rate[t] >= 0) m["quickest_rate"].push_back(f.quickest_rate[t]);
      auto& p = m["free_ball_to_possession_s"];
      p.insert(p.end(), f.to_possession_s[t].begin(), f.to_possession_s[t].end());
      auto& s = m["free_ball_to_shot_s"];
      s.insert(s.end(), f.to_shot_s[t].begin(), f.to_shot_s[t].end());
      m["balls_won_per_match"].push_back(static_cast<double>(f.to_possession_s[t].size()));
      m["shots_per_match"].push_back(static_cast<double>(f.to_shot_s[t].size()));
      m["pushed_away_per_match"].push_back(f.pushed_away[t]);
    }
  return m;
}

}  // namespace

json series_json(const std::vector<std::string>& labels, const std::vector<std::vector<MatchFigures>>& series) {
  json out = {{"series", json::array()}};
  for (std::size_t s = 0; s < series.size(); ++s) {
    json matches = json::array();
    for (const MatchFigures& f : series[s]) {
      json teams = json::array();
      for (int t = 0; t < 2; ++t)
        teams.push_back({{"name", f.teams[t]},
                         {"goals", f.goals[t]},
                         {"single_interceptor_rate", round_to(f.single_interceptor_rate[t], 1e-4)},
                         {"agreement_rate", round_to(f.agreement_rate[t], 1e-4)},
                         {"interceptor_switches_per_min", round_to(f.switches_per_min[t], 1e-3)},
                         {"quickest_rate", f.quickest_rate[t] < 0 ? json(nullptr) : json(round_to(f.quickest_rate[t], 1e-4))},
                         {"balls_won", f.to_possession_s[t].size()},
                         {"shots", f.to_shot_s[t].size()},
                         {"pushed_away", f.pushed_away[t]},
                         {"free_ball_to_possession_s", interval_json(interval95(f.to_possession_s[t]))},
                         {"free_ball_to_shot_s", interval_json(interval95(f.to_shot_s[t]))}});
      matches.push_back({{"seed", f.seed}, {"log", f.log_path}, {"duration_s", f.duration_s},
                         {"stretches_stopped", f.stretches_stopped}, {"teams", teams}});
    }
    json pooled = {{"teams", json::array()}};
    for (int team = -1; team < 2; ++team) {
      json block = json::object();
      for (const auto& [name, values] : measures(series[s], team)) block[name] = interval_json(interval95(values));
      if (team < 0) {
        pooled["both_teams"] = block;
      } else {
        block["name"] = series[s].empty() ? "" : series[s][0].teams[team];
        pooled["teams"].push_back(block);
      }
    }
    out["series"].push_back({{"label", labels[s]}, {"matches", matches}, {"pooled", pooled}});
  }
  if (series.size() == 2) {
    json comparison = {{"teams", json::array()}};
    for (int team = -1; team < 2; ++team) {
      const auto a = measures(series[0], team), b = measures(series[1], team);
      json block = json::object();
      for (const auto& [name, values] : a) {
        const auto other = b.find(name);
        if (other == b.end()) continue;
        const MannWhitney t = mann_whitney(values, other->second);
        json j = test_json(t);
        j["median_a"] = round_to(interval95(values).median, 1e-4);
        j["median_b"] = round_to(interval95(other->second).median, 1e-4);
        block[name] = j;
      }
      if (team < 0) {
        comparison["both_teams"] = block;
      } else {
        block["name"] = series[0].empty() ? "" : series[0][0].teams[team];
        comparison["teams"].push_back(block);
      }
    }
    out["comparison"] = {{"a", labels[0]}, {"b", labels[1]}, {"measures", comparison}};
  }
  return out;
}

std::string series_text(const json& report) {
  std::string out;
  char line[320];
  const char* rows[] = {"goals_per_match", "balls_won_per_match", "shots_per_match", "pushed_away_per_match",
                        "free_ball_to_possession_s",
                        "free_ball_to_shot_s", "single_interceptor_rate", "agreement_rate",
                        "interceptor_switches_per_min", "quickest_rate"};
  for (const json& s : report["series"]) {
    std::snprintf(line, sizeof line, "\nseries %s: %zu matches\n", s["label"].get<std::string>().c_str(), s["matches"].size());
    out += line;
    for (const json& m : s["matches"]) {
      const json& t0 = m["teams"][0];
      const json& t1 = m["teams"][1];
      std::snprintf(line, sizeof line, "  seed %-6llu %s %d : %d %s\n", static_cast<unsigned long long>(m["seed"].get<std::uint64_t>()),
                    t0["name"].get<std::string>().c_str(), t0["goals"].get<int>(), t1["goals"].get<int>(),
                    t1["name"].get<std::string>().c_str());
      out += line;
    }
    out += "  pooled, both teams              n      mean   95 % interval         median\n";
    const json& both = s["pooled"]["both_teams"];
    for (const char* name : rows) {
      if (!both.contains(name)) continue;
      const json& i = both[name];
      std::snprintf(line, sizeof line, "  %-30s %5zu %9.3f   %8.3f .. %-8.3f %8.3f\n", name, i["n"].get<std::size_t>(),
                    i["mean"].get<double>(), i["ci95"][0].get<double>(), i["ci95"][1].get<double>(),
                    i["median"].get<double>());
      out += line;
    }
  }
  if (report.contains("comparison")) {
    const json& c = report["comparison"];
    out += "\n" + c["a"].get<std::string>() + " against " + c["b"].get<std::string>() +
           ", both teams pooled (Mann-Whitney U, two-sided)\n";
    out += "  measure                          median A  median B        U        z        p\n";
    for (const char* name : rows) {
      if (!c["measures"]["both_teams"].contains(name)) continue;
      const json& t = c["measures"]["both_teams"][name];
      std::snprintf(line, sizeof line, "  %-30s %10.3f %9.3f %8.1f %8.3f %8.4f%s\n", name, t["median_a"].get<double>(),
                    t["median_b"].get<double>(), t["u"].get<double>(), t["z"].get<double>(), t["p"].get<double>(),
                    t["p"].get<double>() < 0.05 ? "  *" : "");
      out += line;
    }
    out += "  (* p < 0.05)\n";
  }
  return out;
}

}  // namespace midsize::experiments
