#pragma once
/// The AGILO-style bot (the seed's App. A–B): a differential-drive robot with
/// a passive guide rail and a fixed forward camera. Its actions are the
/// seed's: goToPose with an intermediate point behind the goal pose that
/// slides onto it (App. A.1), approachBall, dribbleBall, kick, positioning.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "midsize/agents/bot.hpp"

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
Action dribble_ball(const Eigen::Vector3d& pose, const Eigen::Vector2d& target);

/// The AGILO brain. With `fixed_goal`, it only drives to that pose and stays
/// there (a calibration and test mode, `midsize-agilo --goto X,Y,DEG`).
std::unique_ptr<Brain> make_brain(const Roster& roster, std::optional<PoseGoal> fixed_goal = {});

}  // namespace midsize::agents::agilo
