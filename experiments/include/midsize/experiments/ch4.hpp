#pragma once
/// The dissertation's Chapter 4 reproduced (docs/learning.md): action models
/// learned from episodes by the seed's protocol, each figure beside the
/// seed's. `midsize-learn reproduce ch4` and `./midsize experiment ch4` run it.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "midsize/sim/result.hpp"

namespace midsize::experiments {

struct Ch4Options {
  std::uint64_t seed = 2007;  // the master seed; every episode's seed derives from it
  int jobs = 1;               // threads; the results do not depend on it
  std::string out_dir = "results/ch4";
  int episodes = 0;               // n_e of every Table 4.3 row; 0: each row's default below
  int go_to_pose_episodes = 20000;  // the error still falls at 2000 (Fig. 4.6); gathering is cheap here
  int other_episodes = 2000;        // goToPosition
  // approachBall starts in motion (GatherOptions::approach_run_up_max_s): the
  // wider space of starts needs more episodes than a start at rest
  int approach_ball_episodes = 10000;
  // its model trees' fewest examples to split (WEKA's -M, 4 its default),
  // chosen with n_i on the validation quarter
  std::vector<int> approach_ball_min_examples = {4, 20, 100};
  // dribbleBall gathers this many times n_e (and as many repeat pairs): about
  // three in four dribbles lose the ball in the passive rail (dropped, counted)
  int dribble_gather_factor = 4;
  int collision_runs = 1000;      // training runs of Table 4.4 (and as many test runs)
  // the shipped collision model's (Chapter 6 asserts subgoals with it): the
  // same protocol on this many runs; at most collision_runs: Table 4.4's tree
  int collision_model_runs = 5000;
  int repeat_pairs = 300;         // per row: starts run twice under other noise (the error's floor)
  int curve_seeds = 5;            // Fig. 4.6: seeds per point
  std::vector<int> curve_episodes = {50, 100, 200, 500, 1000, 2000};
  bool plots = true;              // PNGs with gnuplot
  /// A share of the work (docs/experiments.md, "Shards, merge, resume"):
  /// the chapter comes in seven units (each Table 4.3 row, Fig. 4.3 with
  /// the goToPose row, Fig. 4.6, Table 4.4); shard i of n (1 ≤ i ≤ n) runs
  /// the units whose key hashes to it and writes their files, units.jsonl
  /// and shard.json into out_dir, no summary figures; `merge_ch4` joins n
  /// such shards into exactly the results of the whole run. Every run keeps
  /// its finished units in out_dir/units.jsonl and, killed, resumes from them.
  int shard_index = 1, shard_count = 1;
  std::function<void(const std::string&)> progress;  // one line per step; may be empty
  /// A step's episodes or units as they finish: done of total (from any
  /// worker). When set, it stands in for the step's own "N / M" lines.
  ProgressFn count;
};

/// Runs the chapter and writes results/ch4/ (table_4_3.json, table_4_4.json,
/// CSVs, PNGs, models/, run.json). Returns the printed summary (the seed's
/// figure beside ours for every cell).
Result<std::string> reproduce_ch4(const Ch4Options& options);

/// The chapter ("ch4", "ch7") whose shard `dir` holds, from its shard.json; "" when none.
std::string shard_chapter(const std::string& dir);

/// Joins the shard directories of one sharded run (the same set-up and
/// build, every shard from 1 to n, each finished) into `out_dir`: the same
/// result files, byte for byte, as the run without shards; run.json lists
/// the shards' own. Refuses anything else, naming the problem.
Result<std::string> merge_ch4(const std::vector<std::string>& shard_dirs, const std::string& out_dir,
                              const std::function<void(const std::string&)>& progress = {});

}  // namespace midsize::experiments
