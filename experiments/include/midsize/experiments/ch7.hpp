#pragma once
/// The dissertation's Chapter 7 reproduced (docs/experiments.md): implicit
/// coordination of ball interception, judged on the real bots running in
/// this process on the simulator, radio and perception included.
///
/// - dynamic (Q1): the field players navigate at random, never to the
///   ball, which is re-placed every 10 s; what every strategy and time model
///   would decide is sampled at 10 Hz — do the robots agree on who goes?
/// - static (Q2, Q3): robots at rest and a ball; every robot decides, then
///   each robot's real approach is rolled out from a snapshot of that
///   instant (it approaches, the others stand) — did they name the quickest?
///
/// The work comes in units (a dynamic segment, a static configuration),
/// each simulated from a seed derived from (master seed, team, unit) alone:
/// the results do not depend on --jobs.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "midsize/sim/result.hpp"

namespace midsize::experiments {

struct Ch7Options {
  std::uint64_t seed = 2007;  // the master seed
  int jobs = 1;               // threads; the results do not depend on it
  std::string out_dir = "results/ch7";
  std::string config_dir;     // "" = the shipped config (matches/ch7-*.yaml, models/)
  /// The teams: any of "homogeneous" (three AGILO), "mixed" (AGILO + Sparrow),
  /// "mixed_2_1" (two AGILO + a Sparrow; beyond the seed).
  std::vector<std::string> teams = {"homogeneous", "mixed", "mixed_2_1"};
  double dynamic_s = 1800;     // per team: the seed's half hour, 18 000 samples at 10 Hz
  double segment_s = 60;       // a dynamic unit: its own simulation
  double ball_replace_s = 10;  // the dynamic ball is re-placed this often
  int static_configurations = 1000;  // per team and ball (the seed's fixed ball, a random one)
  double warm_up_s = 1.0;      // before anything is sampled: filters settle, messages flow
  double approach_timeout_s = 20;  // a roll-out not at the ball by then: that robot cannot reach it
  double tie_s = 0.05;         // measured times this close count as a tie
  /// The ceiling of "chose the quickest": in the first this many fixed-ball
  /// configurations every roll-out runs `ceiling_repeats` more times under
  /// other noise; no decision taken before it can name the quickest more
  /// often than the likeliest quickest robot turns out quickest.
  int ceiling_configurations = 200;
  int ceiling_repeats = 4;
  bool others_stand = true;    // the seed's roll-out; false: the others leave the field (an ablation)
  /// Fig. 7.9 (the homogeneous team): the dynamic experiment again with
  /// Gaussian noise of each sigma on every robot's estimates of its
  /// teammates (x, y in m, the heading in rad), drawn per observer.
  bool fig_7_9 = true;
  std::vector<double> noise_sigmas_m = {0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  /// Q5 (Figs. 7.10, 7.11): a C4.5 tree per team learned from its dynamic
  /// samples predicts "more or fewer than one robot goes" from the times a
  /// robot predicts; then, at each of `fallback_sigmas_m` (the Fig. 7.9
  /// noise), a tree learned from that noise's runs is used on line by every
  /// robot (the locker-room fallback) in fresh runs, against the same runs
  /// without it.
  bool failure_prediction = true;
  std::vector<double> fallback_sigmas_m = {0.5};
  /// The cost of a missed failure (a needless fallback costs 1) the trees
  /// are learned with; the one with the fewest failures on validation runs
  /// (seeds of their own) is judged on the test runs.
  std::vector<double> fallback_costs = {1, 2, 3, 4, 6, 8};
  /// Fig. 7.12 (the homogeneous team): the radio's quality (outages only,
  /// in both directions) × the cameras' field of view; every strategy is
  /// recorded at once in each run, `fig_7_12_seeds` runs of
  /// `fig_7_12_cell_s` a cell. Success: exactly one robot intends to go.
  bool fig_7_12 = true;
  std::vector<double> qualities = {0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  std::vector<double> fovs_deg = {0, 45, 90, 135, 180, 225, 270, 315, 360};
  int fig_7_12_seeds = 3;
  double fig_7_12_cell_s = 300;
  bool plots = true;
  /// A share of the work (docs/experiments.md): shard i of n (1 ≤ i ≤ n)
  /// runs the units whose key hashes to it and writes them, with shard.json,
  /// into out_dir and no results; `merge_ch7` joins n such shards into
  /// exactly the results of the whole run. Every run keeps its finished
  /// units in out_dir/units.jsonl and, killed, resumes from them.
  int shard_index = 1, shard_count = 1;
  std::function<void(const std::string&)> progress;  // one line per step; may be empty
  /// A step's episodes or units as they finish: done of total (from any
  /// worker). When set, it stands in for the step's own "N / M" lines.
  ProgressFn count;
};

/// Runs the chapter's experiments and writes results/ch7/ (table_7_1.json,
/// static_decisions.csv, fig_7_9.csv, fig_7_10_tree.txt, failure_prediction.json,
/// fig_7_11.csv, fig_7_12.csv, PNGs, run.json). Returns the
/// printed summary, the seed's figure beside ours.
Result<std::string> reproduce_ch7(const Ch7Options& options);

/// Joins the shard directories of one sharded run (the same set-up and
/// build, every shard from 1 to n, each finished) into `out_dir`: the same
/// result files, byte for byte, as the run without shards; run.json lists
/// the shards' own. Refuses anything else, naming the problem.
Result<std::string> merge_ch7(const std::vector<std::string>& shard_dirs, const std::string& out_dir,
                              int jobs = 1, const std::function<void(const std::string&)>& progress = {});

}  // namespace midsize::experiments
