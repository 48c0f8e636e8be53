#pragma once
/// The dissertation's Chapter 4 reproduced (docs/learning.md): action models
/// learned from episodes by the seed's protocol, each figure beside the
/// seed's. `midsize-learn reproduce ch4` and `./midsize experiment ch4` run it.

#include <cstdint>
#include <functional>
#include <string>

#include "midsize/sim/result.hpp"

namespace midsize::experiments {

struct Ch4Options {
  std::uint64_t seed = 2007;  // the master seed; every episode's seed derives from it
  int jobs = 1;               // threads; the results do not depend on it
  std::string out_dir = "results/ch4";
  int episodes = 1000;            // n_e of each Table 4.3 row
  int collision_runs = 1000;      // training runs of Table 4.4 (and as many test runs)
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
