#pragma once
/// Chapter 6 (subgoal assertion), Table 6.1 in the soccer simulation: an
/// AGILO approaches a ball lying at the handler of a goal pose with the
/// ball-unaware goToPose. Each episode — a random start at rest and a random
/// goal pose (as Table 4.4's) — runs twice from an identical state and
/// noise: without assertion (goToPose straight to the goal) and with it
/// (where the shipped collision tree, config/models/agilo_goToPose_collision.json,
/// predicts Fail for the direct approach, goToPose to a subgoal from which
/// the tree predicts Success, then to the goal; the subgoal minimises the
/// two legs' time by the shipped goToPose model). An approach fails when the
/// ball is touched or moves 2 cm before the goal pose is reached (10 cm,
/// 0.25 rad); one that ends neither way within the time limit is left out.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "midsize/experiments/ch5.hpp"
#include "midsize/planning/assertion.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::experiments {

struct Ch6Options {
  std::uint64_t seed = 2007;  // the master seed: every episode's seed derives from it
  int episodes = 1000;        // the n (the seed ran 100)
  int jobs = 1;               // threads; the results do not depend on it
  std::string out_dir = "results/ch6";
  std::string config_dir;     // "" = the shipped config (the lab and the models)
  bool plots = true;
  planning::Optimizer optimizer = planning::Optimizer::kSampling;  // the seed's
  double timeout_s = 20;      // a leg not done by then: the episode is left out
  /// The subgoal's margin (planning::AssertionOptions::margin): twice where
  /// the first leg may end — the pose tolerance (0.10 m, 0.25 rad) and 0.1
  /// m/s of speed — as the optimum lies on the border of the region
  /// predicted to succeed, where the tree errs most (`margin_sweep` in
  /// table_6_1.json measures 0, 1, 1.5 and 2 times the tolerance).
  std::array<double, 4> margin{0.20, 0.20, 0.50, 0.20};
  bool margin_sweep = true;  // reproduce_ch6: Table 6.1 again with the other margins
  /// The first leg keeps clear of the ball (the straight line to the
  /// subgoal passes it by the robot's half diagonal and more); false: the seed's.
  bool clear_first_leg = true;
  std::function<void(const std::string&)> progress;  // one line per step; may be empty
  ProgressFn count;           // episodes done of all; may be empty
};

struct ApproachRun {
  bool asserted = false;       // drove through a subgoal
  planning::Pose subgoal{};    // when asserted
  double predicted_s = 0;      // the model's time for what was driven (both legs, or the direct one)
  double duration_s = 0;       // to the goal pose, when reached
  bool reached = false;        // the goal pose reached with the ball untouched
  bool collided = false;       // the ball disturbed before that
  int collided_leg = -1;       // in which leg (0: the first, or the only one; 1: the second)
  bool timed_out = false;      // neither within the time limit
};

struct Ch6Episode {
  std::uint32_t index = 0;
  planning::Pose start{}, goal{};  // x m, y m, φ rad, v m/s
  bool predicted_fail = false;     // the collision tree on the direct approach
  bool no_subgoal = false;         // predicted Fail, but no subgoal predicted to succeed was found
  ApproachRun direct, with;        // without and with assertion
  bool judged() const { return !direct.timed_out && !with.timed_out; }
};

/// Counts of a confusion matrix: predicted (by the tree, on the direct approach) × observed.
struct Confusion {
  std::size_t fail_fail = 0, fail_success = 0, success_fail = 0, success_success = 0;
};

struct Table61 {
  std::vector<Ch6Episode> episodes;  // every one, in index order
  std::size_t n = 0;                 // those judged in both runs
  Confusion without, with;
  std::size_t unnecessary = 0;       // asserted where the direct approach succeeded
  PairedTimes unnecessary_times;     // those, both successful: direct (base) against asserted
  std::size_t no_subgoal = 0;
  planning::Optimizer optimizer = planning::Optimizer::kSampling;
};

/// The episodes and their table (no files). Refused when the lab or a model
/// cannot be read, n < 1, or the optimiser is the analytic one (not exact
/// with the subgoal's x and y free).
Result<Table61> table_6_1(const Ch6Options& options);

/// One approach from `start` (at rest) to `goal`, both ways, under the noise
/// of episode `index` — a situation chosen by hand (tests, pictures).
Result<Ch6Episode> ch6_episode(const Ch6Options& options, const planning::Pose& start, const planning::Pose& goal,
                               std::uint32_t index = 0);

/// Table 6.1 and Figs. 6.5/6.6 into options.out_dir (table_6_1.json,
/// episodes_6_1.csv, PNGs with their CSVs, run.json); the summary for people.
Result<std::string> reproduce_ch6(const Ch6Options& options);

}  // namespace midsize::experiments
