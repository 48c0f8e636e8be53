#pragma once
/// The AGILO-style bot (the seed's App. A–B): a differential-drive robot with
/// a passive guide rail and a fixed forward camera. Its actions are the
/// seed's: goToPose with an intermediate point behind the goal pose that
/// slides onto it (App. A.1), approachBall, dribbleBall, kick, positioning.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "midsize/agents/assertion.hpp"
#include "midsize/agents/bot.hpp"
#include "midsize/agents/refinement.hpp"

namespace midsize::agents::agilo {

struct PoseGoal {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m
  double theta_rad = 0;
  double speed_mps = 0;  // speed wanted at the goal pose
};

/// goToPose(x, y, φ, v → x_g, y_g, φ_g, v_g): motor set-points towards an
/// intermediate point `lead` behind the goal pose along its heading; the
/// lead shrinks with the distance, so the point slides onto the goal pose
/// and the robot arrives driving along φ_g.
Action go_to_pose(const MotionLimits& limits, const Eigen::Vector3d& pose, const PoseGoal& goal);
/// Where goToPose aims now (for tests and drawing).
Eigen::Vector2d intermediate_point(const Eigen::Vector3d& pose, const PoseGoal& goal);

/// dribbleBall: with the ball in the guide rail, drive it towards `target`.
/// With an active handler (limits.handler_grip_mps2 > 0) it turns and
/// brakes as hard as the grip keeps the ball: the ball's acceleration — v·ω
/// along the curve plus ω²·reach round the robot sideways, the change of
/// speed along — within 60 % of the grip, slowing down to turn (`speed_mps`:
/// the robot's forward speed now); with a passive rail, gently at a fixed rate.
Action dribble_ball(const MotionLimits& limits, const Eigen::Vector3d& pose, double speed_mps,
                    const Eigen::Vector2d& target);

/// The approach's fixed subgoal: behind the ball, looking along the shot, at this speed.
inline constexpr double kApproachSpeedAtBall_mps = 0.6;

struct AgiloOptions {
  /// The refined approach (`--refine on`, docs/bots.md): the heading and
  /// speed at the ball chosen by subgoal refinement with these models
  /// (ApproachPlanner, with the dribble to the shot as the next action);
  /// null: the fixed subgoal (`--refine off`, the default).
  std::shared_ptr<const ApproachModels> refine;
  PlannerOptions planner;
  /// The asserted approach (`--assert on`, docs/bots.md): where the
  /// collision tree predicts that the approach bumps the ball, it drives
  /// through an asserted subgoal (ApproachAsserter) instead of the
  /// hand-written way-point round the ball; null: the hand-written one
  /// (`--assert off`, the default).
  std::shared_ptr<const CollisionModels> assert_subgoals;
  AsserterOptions asserter;
};

/// The AGILO brain. With `fixed_goal`, it only drives to that pose and stays
/// there (a calibration and test mode, `midsize-agilo --goto X,Y,DEG`).
std::unique_ptr<Brain> make_brain(const Roster& roster, std::optional<PoseGoal> fixed_goal = {});
std::unique_ptr<Brain> make_brain(const Roster& roster, const AgiloOptions& options);

/// Where the refined approach's dribble ends: towards the kick target from
/// the ball, until the ball is in shooting range of it (a metre at least,
/// never past the target) — the shot's context for refinement.
Eigen::Vector2d dribble_destination(const Eigen::Vector2d& ball, const Eigen::Vector2d& kick_target);

}  // namespace midsize::agents::agilo
