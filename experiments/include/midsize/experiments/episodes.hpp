#pragma once
/// Episodes of one action, run in-process on the simulator (the seed's
/// Ch. 4.1): a random start and goal, the action's controller driving the
/// robot until the end condition, the robot's state sampled at 10 Hz.
/// Episodes come in chains — the goal of one is the start of the next, as
/// in the seed — and a chain of 20 is the unit of work: its seed is a hash
/// of (master seed, chain index), so the episodes do not depend on --jobs
/// or on how the chains are shared out.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "midsize/agents/time_model.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::experiments {

enum class Action : std::uint8_t {
  kGoToPose,      // AGILO: to (x, y, φ) arriving at speed v_g (App. A.1)
  kGoToPosition,  // Sparrow: to (x, y): turn, then drive
  kApproachBall,  // either type: the whole bot plays a (rolling) ball until it is at its handler
  kDribbleBall,   // AGILO: the ball in the rail, carried until it is at the goal position
};
const char* name(Action action);
Result<Action> parse_action(const std::string& name);
/// The robot type an action belongs to ("agilo", "sparrow"); approachBall: "" (either).
const char* robot_of(Action action);

/// What the controller reads: the true state, or the robot's own belief
/// from real percepts (its Kalman filters, as in a match).
enum class Drive : std::uint8_t { kTrueState, kBelief };

/// A robot's state and its goal at one instant (a sample at 10 Hz).
struct Sample {
  double t_s = 0;  // since the episode began
  double x_m = 0, y_m = 0, theta_rad = 0;
  double vx_mps = 0, vy_mps = 0;
  double omega_radps = 0;
  // the belief of its own pose and speed at that instant (= the truth when driven from it)
  double belief_x_m = 0, belief_y_m = 0, belief_theta_rad = 0, belief_v_mps = 0;
  // the ball (approachBall), true
  double ball_x_m = 0, ball_y_m = 0, ball_vx_mps = 0, ball_vy_mps = 0;
};

/// What an episode is for. goToPose/goToPosition: the pose (and speed) to
/// reach. approachBall: the ball's start (x, y), its rolling direction
/// (theta) and speed (v), and where the bot will kick it (target).
struct Goal {
  double x_m = 0, y_m = 0, theta_rad = 0;
  double v_mps = 0;  // speed wanted on arrival (goToPose); the ball's speed (approachBall)
  double target_x_m = 0, target_y_m = 0;
  // approachBall: what its features' interception depends on — the robot's
  // type and the ball's rolling deceleration
  agents::MotionLimits limits{};
  double ball_deceleration_mps2 = 0;
};

struct Episode {
  std::uint32_t chain = 0, index = 0;  // chain number, place in the chain
  Action action = Action::kGoToPose;
  Goal goal;
  bool reached = false;       // false: dropped after the time limit
  bool ball_disturbed = false;  // ball_at_goal: touched, or moved > 2 cm, before the pose was reached
  bool ball_lost = false;       // dribbleBall: the ball left the rail (the episode is dropped)
  double duration_s = 0;      // start to the end condition
  std::vector<Sample> samples;  // at 10 Hz from t = 0; the first is the start state
};

struct GatherOptions {
  Action action = Action::kGoToPose;
  std::string robot;              // approachBall: "agilo" or "sparrow"; others: their own type
  Drive drive = Drive::kTrueState;
  std::uint64_t seed = 1;         // the master seed
  int episodes = 100;             // in all; the last chain may be shorter
  int chain_length = 20;          // the seed's chains
  int jobs = 1;                   // threads; results are the same for any value
  double timeout_s = 20;          // an episode not ended by then is dropped (counted)
  double position_tolerance_m = 0.10;
  double heading_tolerance_rad = 0.25;  // goToPose only
  double goal_inset_m = 0.5;      // goals at least this far inside the field lines
  double max_goal_speed_mps = 1.0;
  double max_ball_speed_mps = 2.0;  // approachBall: the ball rolls at 0 to this
  double still_ball_share = 0.5;    // approachBall: of the balls (drawn), this share lies still
  /// approachBall: before an approach (of every `approach_run_up_share`,
  /// drawn) the robot drives a random command (speed from full reverse to
  /// full forward, any turn rate) for 0 to `approach_run_up_max_s`, so that
  /// approaches start in motion too, as a bot in play decides while it
  /// drives; the others start where the last approach left the robot, at
  /// its ball, nearly at rest. A share of 0: every approach from there.
  double approach_run_up_max_s = 1.5;
  double approach_run_up_share = 0.5;
  std::string config_dir;         // "" = the shipped config
  /// Told, from the gathering threads one at a time, the episodes done of
  /// all after each chain; may be empty.
  std::function<void(int done, int total)> progress;
  /// 0: the simulation's noise of a chain derives from (seed, chain). Else
  /// from (seed, chain, this) too: the same starts and goals (they come from
  /// (seed, chain) alone) under other command and sensor noise — with chains
  /// of one, how repeatable an action is from one start.
  std::uint64_t noise_seed = 0;
  /// The collision experiment (Table 4.4): a ball lies at the goal pose's
  /// handler, and the action (ball-unaware) is judged on whether it bumps it.
  bool ball_at_goal = false;
  double ball_moved_tolerance_m = 0.02;
  /// The collision runs: the ball lies this far beyond the handler of the
  /// goal pose. Touching it (0), 72 % of the approaches bump it; Chapter 4
  /// uses one position tolerance (0.10 m): a robot that stops at the far
  /// edge of the tolerance stands at the ball, and the Fail share is the
  /// seed's (docs/learning.md).
  double ball_gap_m = 0.0;
};

struct Gathered {
  std::vector<Episode> episodes;  // in episode order (chain, index), dropped ones included
  int dropped = 0;      // not reached: timed out or (dribbleBall) lost the ball
  int ball_lost = 0;    // of those, dribbleBall episodes whose ball left the rail
  double sim_seconds = 0;         // simulated time of all episodes
};

/// Runs the episodes. Fails only when the lab match cannot be loaded.
Result<Gathered> gather(const GatherOptions& options);

/// The seed's features of an action (Table 4.1) for a state and a goal.
/// goToPose: v, dist, angle_to, angle_at, v_g, delta_angle; goToPosition: v, dist, angle_to;
/// approachBall (ours): v, dist and angle_to of the ball, angle_at of the kick
/// direction, the ball's speed and its rolling direction against the robot's bearing;
/// dribbleBall: v, dist and angle_to of the goal position.
std::vector<std::string> feature_names(Action action);
std::vector<double> features(Action action, const Sample& state, const Goal& goal);
/// The 7-D direct and 5-D translation-invariant spaces of Fig. 4.3 (goToPose).
std::vector<std::string> direct_feature_names();
std::vector<double> direct_features(const Sample& state, const Goal& goal);
std::vector<std::string> translation_invariant_feature_names();
std::vector<double> translation_invariant_features(const Sample& state, const Goal& goal);

/// Examples of the reached episodes: the first `per_episode` samples of each
/// (0 = all), each labelled with the time left to the end. `space` picks
/// the features: "seed" (Table 4.1), "direct" (7-D) or "invariant" (5-D).
models::Dataset examples(const std::vector<Episode>& episodes, Action action, int per_episode,
                         const std::string& space = "seed");
/// The robot an episode set was gathered with ("agilo" or "sparrow").
std::string robot_for(const GatherOptions& options);

/// The collision examples (Table 4.4): the features of each episode's start
/// (goToPose's), class Fail when the ball was disturbed before the pose was
/// reached, else Success; episodes that timed out untouched are left out.
models::Dataset collision_examples(const std::vector<Episode>& episodes);

/// Episodes as CSV (one row per sample).
std::string episodes_csv(const std::vector<Episode>& episodes);

}  // namespace midsize::experiments
