#pragma once
// Benchmark suites of midsize-bench. Each returns one JSON object that
// echoes its settings and reports medians.

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace midsize::bench {

/// The median of the runs (the mean of the middle two for an even count); 0 for none.
inline double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/// Progress across the measured runs, printed by midsize-bench on stderr:
/// a suite plans its runs before each loop and counts each one as it ends.
void plan_runs(int runs);
void run_measured();
/// Counts the run of the scope it lives in when the scope ends.
struct MeasuredRun {
  MeasuredRun() = default;
  MeasuredRun(const MeasuredRun&) = delete;
  MeasuredRun& operator=(const MeasuredRun&) = delete;
  ~MeasuredRun() { run_measured(); }
};

struct SimSuiteSettings {
  std::string match_file;  // match to run (field, robots, rates come from it)
  double sim_seconds = 300.0;
  int runs = 5;
};

nlohmann::json run_sim_suite(const SimSuiteSettings& settings);

struct NetSuiteSettings {
  std::string match_file;
  double sim_seconds = 300.0;  // per sync run
  int runs = 5;                // sync runs
  int realtime_cycles = 3000;  // per realtime run at 1x (0: skip)
  int realtime_runs = 5;
};

nlohmann::json run_net_suite(const NetSuiteSettings& settings);
/// The web monitor: the sync rate with 8 viewers against none, the frame latency in realtime.
nlohmann::json run_web_suite(const NetSuiteSettings& settings);
/// Recording: the sync rate with the recorder off and on, and the log's size.
nlohmann::json run_replay_suite(const NetSuiteSettings& settings);

struct GroundTruthSuiteSettings {
  std::string match_file;     // the default match: two cameras over the seed-lab field
  double sim_seconds = 60.0;  // of play; a frame pair per camera cycle
};

/// Rendering and detecting each camera cycle's images.
nlohmann::json run_groundtruth_suite(const GroundTruthSuiteSettings& settings);

struct BotsSuiteSettings {
  std::string match_file;  // mixed-vs-agilo: 4 v 4
  double half_s = 0;       // 0: the match file's halves
  int runs = 3;
  std::string bin_dir;  // where midsize-match is ("" skips the loopback runs)
};

/// Whole matches of the real bots: in-process and over loopback.
nlohmann::json run_bots_suite(const BotsSuiteSettings& settings);

struct LearnSuiteSettings {
  std::string match_file;  // the restore timing's world (msl-5v5: 5 v 5)
  int runs = 5;
  int snapshots = 1000;    // restore-then-run against the uninterrupted run
  int jobs = 1;            // threads of the episode gathering
};

/// Snapshots, episodes and learning: sim_restore_us, gather_1000_gotopose_s, …
nlohmann::json run_learn_suite(const LearnSuiteSettings& settings);

struct PlanningSuiteSettings {
  int runs = 5;
};

/// Subgoal refinement with the shipped AGILO models: refine_ga_ms (2 free
/// parameters), refine_ga_8_params_ms, refine_sampling_1000_ms, refine_analytic_ms.
nlohmann::json run_planning_suite(const PlanningSuiteSettings& settings);

}  // namespace midsize::bench
