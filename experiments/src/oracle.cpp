#include "midsize/experiments/oracle.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "detail/rollout.hpp"
#include "detail/wilson.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/agents/team.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/sim/model_codec.hpp"
#include "midsize/v1/team.pb.h"

namespace midsize::experiments {
namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kPairs = 4 * agents::kStrategyCount;

/// One robot's recorded decision at a sampled cycle.
struct Decision {
  std::uint32_t number = 0;
  std::uint32_t named = 0;  // the interceptor its telemetry names; 0: nobody
  std::uint32_t would_go = 0, judged = 0;
};

/// A sampled instant: the world to roll out from, and what each robot decided there.
struct Sample {
  std::uint64_t cycle = 0;
  double t_s = 0;
  v1::RefereeState referee;
  sim::SimulationSnapshot snapshot;
  std::vector<Decision> decisions[2];        // by team, in arrival order (sorted before judging)
  std::map<std::uint32_t, double> measured[2];  // by team: field player -> roll-out time, s
};

double round_to(double v, double step) { return std::round(v / step) * step; }

// Wilson's score interval of a share, 95 %, to four digits
json ci95(std::uint64_t hits, std::uint64_t n) {
  const auto [low, high] = detail::wilson95(hits, n);
  return json::array({round_to(low, 1e-4), round_to(high, 1e-4)});
}

/// Each team's field players as its bots see them (the Welcome's goalie rule).
std::vector<std::uint32_t> field_players(const v1::MatchInfo& match, std::uint32_t team) {
  for (const v1::RobotInfo& r : match.robots()) {
    if (r.team() != team) continue;
    v1::Welcome w;
    w.set_team(team);
    w.set_number(r.number());
    *w.mutable_match() = match;
    return agents::Roster::of(w).field_players();
  }
  return {};
}

}  // namespace

Result<json> judge_recording(wire::LogReader& log, const OracleOptions& o) {
  if (!(o.every_s > 0) || !(o.approach_timeout_s > 0) || !(o.tie_s >= 0) || o.jobs < 1)
    return Result<json>::failure("the oracle needs every_s > 0, approach_timeout_s > 0, tie_s >= 0 and jobs >= 1");
  const Result<sim::MatchModel> decoded = sim::decode_model(log.header().match_model());
  if (!decoded) return Result<json>::failure("cannot re-simulate the recording: " + decoded.error().message());
  const sim::MatchModel& model = *decoded;
  const v1::MatchInfo& match = log.header().match();
  std::map<std::pair<std::uint32_t, std::uint32_t>, sim::RobotId> ids;
  for (const sim::RobotDef& r : model.robots)
    ids[{static_cast<std::uint32_t>(r.team.value), static_cast<std::uint32_t>(r.number)}] = r.id;
  std::vector<std::uint32_t> players[2] = {field_players(match, 0), field_players(match, 1)};

  // 1. the re-simulation, with a snapshot at each sampled cycle
  const json identity = replay::recording_identity(log);
  replay::Resimulation resim(model);
  std::vector<Sample> samples;
  std::map<std::uint64_t, std::size_t> sample_of_cycle;
  double last_sample_s = -kInf;
  replay::Possession possession(model.referee.possession_gap_s);
  v1::Telemetry telemetry;
  v1::LogRecord r;
  std::uint64_t worlds = 0;
  while (log.next(r)) {
    if (auto d = resim.feed(r)) return Result<json>::failure("the recording does not re-simulate: " + d->message);
    if (r.has_input() && r.input().has_command()) {
      const v1::InputRecord& in = r.input();
      const auto at = sample_of_cycle.find(in.command().cycle());
      if (at == sample_of_cycle.end() || in.team() > 1 || in.command().telemetry().empty()) continue;
      if (!telemetry.ParseFromString(in.command().telemetry())) continue;
      const auto& field = players[in.team()];
      if (std::find(field.begin(), field.end(), in.number()) == field.end()) continue;  // the goalie does not go
      if (!telemetry.ball_known()) continue;  // no ball to judge a choice by
      samples[at->second].decisions[in.team()].push_back(
          {in.number(), telemetry.interceptor(), telemetry.would_go(), telemetry.would_go_judged()});
    } else if (r.has_world()) {
      ++worlds;
      const v1::WorldFrame& f = r.world().frame();
      possession.add(f);  // free ball as `midsize-replay eval` has it
      if (!possession.free_ball() || f.sim_time_s() < last_sample_s + o.every_s - 1e-9) continue;
      last_sample_s = f.sim_time_s();
      sample_of_cycle[f.cycle()] = samples.size();
      samples.push_back({f.cycle(), f.sim_time_s(), f.referee(), resim.simulation().snapshot(), {}, {}});
    }
  }
  if (worlds == 0) return Result<json>::failure("the recording holds no world record: nothing to re-simulate");
  if (o.progress)
    o.progress("oracle: re-simulated " + std::to_string(resim.cycles_checked()) + " cycles; " +
               std::to_string(samples.size()) + " free-ball samples to roll out");

  // 2. the roll-outs, each from its own copy of the snapshot
  struct Task {
    std::size_t sample;
    std::uint32_t team, number;
  };
  std::vector<Task> tasks;
  for (std::size_t i = 0; i < samples.size(); ++i)
    for (std::uint32_t t = 0; t < 2; ++t)
      if (!samples[i].decisions[t].empty())
        for (std::uint32_t n : players[t]) tasks.push_back({i, t, n});
  std::vector<double> times(tasks.size(), kInf);
  std::vector<sim::RobotId> all;
  for (const sim::RobotDef& rd : model.robots) all.push_back(rd.id);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex progress_mutex;
  auto work = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < tasks.size();) {
      const Task& task = tasks[k];
      const sim::RobotId id = ids.at({task.team, task.number});
      std::vector<sim::RobotId> standing;
      for (sim::RobotId other : all)
        if (other.value != id.value) standing.push_back(other);
      sim::Simulation lab(model);
      lab.restore(samples[task.sample].snapshot);
      times[k] = detail::roll_out_approach(lab, model, detail::solo_welcome(match, task.team, task.number), id, standing,
                                           samples[task.sample].referee, o.approach_timeout_s,
                                           /*out_of_play_ends=*/true);
      const std::size_t finished = done.fetch_add(1) + 1;
      if (o.roll_outs) {
        std::lock_guard lock(progress_mutex);
        o.roll_outs(finished, tasks.size());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < o.jobs; ++j) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  for (std::size_t k = 0; k < tasks.size(); ++k)
    samples[tasks[k].sample].measured[tasks[k].team][tasks[k].number] = times[k];

  // 3. every decision judged against its team's roll-outs
  json teams = json::array(), rows = json::array();
  for (std::uint32_t t = 0; t < 2; ++t) {
    std::uint64_t judged_samples = 0, unmeasurable = 0, decisions = 0, quickest = 0, ties = 0, nobody = 0;
    std::array<std::uint64_t, kPairs> pair_samples{}, pair_success{};
    for (Sample& s : samples) {
      std::vector<Decision>& ds = s.decisions[t];
      if (ds.empty()) continue;
      std::sort(ds.begin(), ds.end(), [](const Decision& a, const Decision& b) { return a.number < b.number; });
      ++judged_samples;
      const auto& measured = s.measured[t];
      double best = kInf;
      for (const auto& [n, time] : measured) best = std::min(best, time);
      json measured_j = json::object(), named_j = json::object();
      for (const auto& [n, time] : measured)
        measured_j[std::to_string(n)] = std::isfinite(time) ? json(round_to(time, 1e-3)) : json(nullptr);
      for (const Decision& d : ds) named_j[std::to_string(d.number)] = d.named;
      rows.push_back({{"cycle", s.cycle}, {"t_s", round_to(s.t_s, 1e-3)}, {"team", t}, {"measured_s", measured_j},
                      {"named", named_j}});
      if (!std::isfinite(best)) {
        ++unmeasurable;  // nobody reached the ball: no decision can be judged
        continue;
      }
      // times are whole cycles: a tie of exactly tie_s must not hang on the last bit of a sum
      constexpr double kRounding_s = 1e-9;
      auto is_quickest = [&](std::uint32_t n) {
        const auto it = measured.find(n);
        return it != measured.end() && it->second <= best + o.tie_s + kRounding_s;
      };
      for (const Decision& d : ds) {
        ++decisions;
        if (d.named == 0) {
          ++nobody;
          continue;
        }
        if (!is_quickest(d.named)) continue;
        ++quickest;
        const double own = measured.at(d.named);
        for (const auto& [n, time] : measured)
          if (n != d.named && std::abs(time - own) <= o.tie_s + kRounding_s) {
            ++ties;
            break;
          }
      }
      // what each strategy and time model would have had the team do: exactly one goes, the quickest
      for (int b = 0; b < kPairs; ++b) {
        bool all_judged = ds.size() == players[t].size();
        int going = 0;
        std::uint32_t goer = 0;
        for (const Decision& d : ds) {
          all_judged = all_judged && (d.judged >> b & 1u);
          if (d.would_go >> b & 1u) {
            ++going;
            goer = d.number;
          }
        }
        if (!all_judged) continue;
        ++pair_samples[static_cast<std::size_t>(b)];
        pair_success[static_cast<std::size_t>(b)] += going == 1 && is_quickest(goer);
      }
    }
    json by_pair = json::object();
    const auto& strategies = agents::strategy_names();
    const auto& models = agents::time_model_names();
    for (std::size_t s = 0; s < strategies.size(); ++s)
      for (std::size_t m = 0; m < models.size(); ++m) {
        const std::size_t b = 4 * s + m;
        if (pair_samples[b] == 0) continue;
        by_pair[strategies[s] + "/" + models[m]] = {
            {"samples", pair_samples[b]},
            {"one_goes_and_is_quickest", round_to(static_cast<double>(pair_success[b]) / pair_samples[b], 1e-4)}};
      }
    const std::uint64_t named = decisions - nobody;
    teams.push_back({{"name", t < static_cast<std::uint32_t>(match.teams_size()) ? match.teams(static_cast<int>(t)).name() : ""},
                     {"field_players", players[t]},
                     {"samples", judged_samples},
                     {"unmeasurable_samples", unmeasurable},
                     {"decisions", decisions},
                     {"quickest", quickest},
                     {"ties", ties},
                     {"named_nobody", nobody},
                     {"quickest_rate", decisions ? round_to(static_cast<double>(quickest) / decisions, 1e-4) : 0.0},
                     {"quickest_ci95", ci95(quickest, decisions)},
                     {"quickest_rate_of_named", named ? round_to(static_cast<double>(quickest) / named, 1e-4) : 0.0},
                     {"team_would_have", by_pair}});
  }
  json report = {{"recording", identity},
                 {"options", {{"every_s", o.every_s}, {"approach_timeout_s", o.approach_timeout_s}, {"tie_s", o.tie_s}}},
                 {"roll_outs", tasks.size()},
                 {"teams", teams},
                 {"samples", rows}};
  return report;
}

}  // namespace midsize::experiments
