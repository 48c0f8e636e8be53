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
  int repeat_pairs = 300;         // per row: starts run twice under other noise (the error's floor)
  int curve_seeds = 5;            // Fig. 4.6: seeds per point
  std::vector<int> curve_episodes = {50, 100, 200, 500, 1000, 2000};
  bool plots = true;              // PNGs with gnuplot
  std::function<void(const std::string&)> progress;  // one line per step; may be empty
};

/// Runs the chapter and writes results/ch4/ (table_4_3.json, table_4_4.json,
/// CSVs, PNGs, models/, run.json). Returns the printed summary (the seed's
/// figure beside ours for every cell).
Result<std::string> reproduce_ch4(const Ch4Options& options);

}  // namespace midsize::experiments
