#pragma once
/// The ULM-Sparrow-style bot (the seed's Ch. 7.3): differential drive, a
/// front pocket, a pneumatic kicker, infrared near-range finders and a
/// narrow camera on a pan unit. Unlike the AGILO bot it has no goal
/// heading: goToPosition turns on the spot, then drives; it points its
/// camera at the ball itself and selects its own actions (shoot early,
/// dodge what the range finders see).

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "midsize/agents/bot.hpp"

namespace midsize::agents::sparrow {

/// goToPosition(x, y): turn towards the target while far off its bearing, then drive and steer.
Action go_to_position(const MotionLimits& limits, const Eigen::Vector3d& pose,
                      const Eigen::Vector2d& target, double arrive_speed_mps = 0);
/// The camera pan that keeps the ball in view: at its bearing when the robot
/// saw it lately, else a sweep over the pan range (sim time `t_s`).
double pan_for_ball(const BeliefState& belief, double pan_limit_rad, double t_s);

/// The Sparrow brain. With `fixed_goal`, it only drives to that position
/// (`midsize-sparrow --goto X,Y`).
std::unique_ptr<Brain> make_brain(const Roster& roster,
                                  std::optional<Eigen::Vector2d> fixed_goal = {});

}  // namespace midsize::agents::sparrow
