#pragma once
/// Chapter 5 (subgoal refinement), Table 5.1 in the soccer simulation: an
/// AGILO approaches a lying ball with goToPose and dribbles it to a
/// destination; the heading and speed at the ball (φ ∈ [−π, π), v ∈ [0, 0.3]
/// m/s) are free. Each episode — a random (robot, ball, destination) triple —
/// runs twice from an identical state and noise: with h = 1 (greedy: the
/// approach's own predicted time chooses them) and h = 2 (the approach's and
/// the dribble's together), predicted by the shipped models
/// (config/models/agilo_goToPose.json, agilo_dribbleBall.json). Reported:
/// the mean durations, the mean of the per-episode improvement 1 − t_h2/t_h1
/// (Eq. 5.3, not the ratio of the means) with its 95 % interval, and the
/// paired t-test's two-sided p — the seed's figures beside ours.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "midsize/planning/sequence.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::experiments {

struct Ch5Options {
  std::uint64_t seed = 2007;     // the master seed: every episode's seed derives from it
  int episodes = 1000;           // the seed's n
  int jobs = 1;                  // threads; the results do not depend on it
  std::string out_dir = "results/ch5";
  std::string config_dir;        // "" = the shipped config (the lab and the models)
  bool plots = true;
  planning::Optimizer optimizer = planning::Optimizer::kGenetic;
  double timeout_s = 20;         // an action not done by then: the episode failed
  std::function<void(const std::string&)> progress;  // one line per step; may be empty
  ProgressFn count;              // episodes done of all; may be empty
};

/// One run of the sequence: the chosen subgoal, what the models predicted, what happened.
struct SequenceRun {
  double heading_rad = 0, speed_mps = 0;   // the subgoal at the ball
  double predicted_s = 0;                  // the models' time of both actions for it
  double approach_s = 0, dribble_s = 0;    // measured
  bool completed = false;                  // both actions ended in time, the ball kept
  std::string failure;                     // else what went wrong, in words
  double total_s() const { return approach_s + dribble_s; }
};

struct Ch5Episode {
  std::uint32_t index = 0;
  double robot_x_m = 0, robot_y_m = 0, robot_theta_rad = 0;
  double ball_x_m = 0, ball_y_m = 0, destination_x_m = 0, destination_y_m = 0;
  SequenceRun greedy, refined;  // h = 1, h = 2
};

struct Table51 {
  std::vector<Ch5Episode> episodes;  // every one, in index order
  std::size_t compared = 0;          // those both runs completed
  double t_h1_s = 0, t_h2_s = 0;     // mean totals over the compared
  double improvement_eq53 = 0;       // mean of 1 − t_h2/t_h1
  double improvement_lo = 0, improvement_hi = 0;  // its 95 % interval
  double p_value = 1;                // paired t-test, two-sided
  planning::Optimizer optimizer = planning::Optimizer::kGenetic;
};

/// The episodes and, where at least two completed with both horizons, their
/// statistics (no files). Refused only when the lab or a model cannot be read.
Result<Table51> table_5_1(const Ch5Options& options);

/// Runs Table 5.1 and writes out_dir/table_5_1.json (`n`, `t_h1_s`,
/// `t_h2_s`, `improvement_eq53`, `p_value`, `improvement_ci95`,
/// `optimizer`, the seed's figures), out_dir/episodes_5_1.csv and
/// out_dir/run.json (wall time, host); the summary for people.
Result<std::string> reproduce_ch5(const Ch5Options& options);

}  // namespace midsize::experiments
