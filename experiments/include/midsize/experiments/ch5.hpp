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
///
/// Tables 5.2(b)/5.3: an AGILO drives through four way-points with goToPose,
/// the heading and speed free at each (φ ∈ [−π, π), v ∈ [0, 1] m/s, the
/// range the goToPose model learned); with a receding horizon h = 1 … 4 the
/// robot refines the next h actions from the state it has reached, drives the
/// first, and plans again at the next way-point.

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
  int first_episode = 0;         // Table 5.1's episodes are indices first … first + episodes − 1
  int jobs = 1;                  // threads; the results do not depend on it
  std::string out_dir = "results/ch5";
  std::string config_dir;        // "" = the shipped config (the lab and the models)
  bool plots = true;
  planning::Optimizer optimizer = planning::Optimizer::kGenetic;
  double timeout_s = 20;         // an action not done by then: the episode failed
  int waypoint_episodes = 100;   // Tables 5.2(b)/5.3's episodes (the seed's 100; --full: 1000)
  int optimizer_problems = 200;  // problems of each kind the optimisers are compared on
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

/// Tables 5.4–5.6: when does refinement help? Each paired episode is
/// better, the same (|t_h1 − t_h2| < kSameS, our threshold: the seed gives
/// none) or worse with refinement; a C4.5 meta-model learns the class from
/// the robot–ball distance, the angle between robot→ball and ball→destination
/// and the ball–destination distance, is judged on a held-out third, and on
/// fresh episodes refinement runs only where it predicts "better".
constexpr double kSameS = 0.1;
enum class Effect { kBetter = 0, kSame = 1, kWorse = 2 };
Effect effect_of(const Ch5Episode& episode);  // of a completed pair
std::vector<double> meta_features(const Ch5Episode& episode);  // robot_ball_m, alignment_rad, ball_destination_m

struct EffectCounts {
  std::size_t n = 0;
  std::size_t count[3] = {};            // better, same, worse
  double mean_improvement[3] = {};      // Eq. 5.3 within each class
};
EffectCounts count_effects(const std::vector<const Ch5Episode*>& pairs, const std::vector<bool>* refined_where = nullptr);

struct Table55 {
  std::size_t train_n = 0, test_n = 0;
  double accuracy = 0;                       // on the held-out third
  std::vector<std::vector<std::size_t>> confusion;  // [actual][predicted], better/same/worse
  std::size_t leaves = 0;
  std::string rules;                         // as WEKA's J48 prints them
  double majority_accuracy = 0;              // the held-out third's largest class share
};

/// Tables 5.4–5.6 and Fig. 5.16 from Table 5.1's run `t` (and as many fresh
/// episodes after it): table_5_4.json, table_5_5.json (with meta_model.json),
/// table_5_6.json, fig_5_16.csv/.png in out_dir; the summary for people.
Result<std::string> when_refinement_helps(const Ch5Options& options, const Table51& t);

/// A paired comparison of two runs of the same episodes (base, then new):
/// mean totals, the mean of 1 − t_new/t_base (Eq. 5.3) with its 95 % interval
/// and the paired t-test's two-sided p.
struct PairedTimes {
  std::size_t n = 0;
  double t_base_s = 0, t_new_s = 0;
  double improvement_eq53 = 0, improvement_lo = 0, improvement_hi = 0;
  double p_value = 1;
};
PairedTimes compare_paired(const std::vector<double>& base_s, const std::vector<double>& new_s);

constexpr int kWaypoints = 4;

/// One drive through the way-points with one horizon.
struct WaypointRun {
  double heading_rad[kWaypoints] = {}, speed_mps[kWaypoints] = {};  // chosen at each way-point
  double action_s[kWaypoints] = {};                                 // measured, each goToPose
  double predicted_s[kWaypoints] = {};  // the model's time of each, from the state it started in
  double plan_s[kWaypoints] = {};       // the horizon's summed predicted time when it was planned
  bool completed = false;
  std::string failure;
  double total_s() const { return action_s[0] + action_s[1] + action_s[2] + action_s[3]; }
};

struct WaypointEpisode {
  std::uint32_t index = 0;
  double robot_x_m = 0, robot_y_m = 0, robot_theta_rad = 0;
  double x_m[kWaypoints] = {}, y_m[kWaypoints] = {};
  WaypointRun runs[kWaypoints];  // h = 1 … 4
};

/// One row of Table 5.3 (its per-action means: Table 5.2(b)).
struct HorizonRow {
  int horizon = 1;
  double t_s = 0;                      // mean total over the compared episodes
  double action_s[kWaypoints] = {};    // mean of each action
  PairedTimes against_previous;        // h against h − 1 (h = 1: none)
};

struct Table53 {
  std::vector<WaypointEpisode> episodes;
  std::size_t compared = 0;  // episodes every horizon completed: the rows are over these
  std::vector<HorizonRow> rows;
  planning::Optimizer optimizer = planning::Optimizer::kGenetic;
};

Result<Table53> table_5_3(const Ch5Options& options);

/// The optimisers on the same problems (optimizers.json): each problem kind
/// drawn `optimizer_problems` times from the tables' own draws, solved by
/// the GA, by sampling and — where the rules are exact (App. C.3.4) — by
/// the analytic minimiser; the optimum is the models' predicted time at the
/// chosen values.
struct OptimizerRun {
  std::string optimizer;
  double mean_optimum_s = 0;  // mean over the problems
  double median_ms = 0;       // wall time of one solve, median
  double mean_evaluations = 0;
};
struct OptimizerProblem {
  std::string name, description;
  std::size_t n = 0;
  bool exact = false;
  std::string not_exact;             // why the analytic minimiser does not apply, if it does not
  std::vector<OptimizerRun> runs;    // analytic (when exact), genetic, sampling
  double merged_rules_mean = 0;      // analytic: the merged rule set's size
  std::size_t merged_rules_max = 0;
  double analytic_no_worse_share = 0;  // problems where the analytic optimum <= the GA's
  double ga_within_1pct_share = 0;     // problems where the GA's <= 1.01 × the analytic
  std::size_t analytic_fallbacks = 0;  // problems whose rules were not exact after all (GA ran)
};
Result<std::vector<OptimizerProblem>> compare_optimizers(const Ch5Options& options);

/// Runs Table 5.1 and writes out_dir/table_5_1.json (`n`, `t_h1_s`,
/// `t_h2_s`, `improvement_eq53`, `p_value`, `improvement_ci95`,
/// `optimizer`, the seed's figures), out_dir/episodes_5_1.csv and
/// out_dir/table_5_3.json (one entry per horizon, the same keys, and each
/// action's mean: Table 5.2(b)), out_dir/episodes_5_3.csv and
/// out_dir/run.json (wall time, host); the summary for people.
Result<std::string> reproduce_ch5(const Ch5Options& options);

}  // namespace midsize::experiments
