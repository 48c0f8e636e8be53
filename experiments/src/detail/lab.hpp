#pragma once
// The lab of the episodes: its match file and the motion limits of its robot.

#include <string>

#include "midsize/agents/agilo.hpp"
#include "midsize/agents/time_model.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/simulation.hpp"
#include <cmath>

namespace midsize::experiments::detail {

inline std::string lab_file(const std::string& config_dir, const std::string& robot) {
  const std::string dir = config_dir.empty() ? sim::default_config_dir() : config_dir;
  return dir + "/matches/episodes-" + robot + ".yaml";
}

inline agents::MotionLimits limits_of(const sim::RobotTypeDef& t, double ball_radius_m) {
  agents::MotionLimits m;
  m.max_speed_mps = t.max_speed_mps;
  m.max_accel_mps2 = t.max_accel_mps2;
  m.max_omega_radps = t.max_omega_radps;
  m.max_alpha_radps2 = t.max_alpha_radps2;
  m.response_lag_s = t.response_lag_s;
  m.reach_m = 0.5 * t.length_m + ball_radius_m;
  m.handler_grip_mps2 = t.handler_grip_mps2;
  return m;
}

/// The ball at the robot's handler: just in front of it, within the mouth
/// (an approachBall's end).
inline bool ball_at_handler(const sim::Simulation& sim, const sim::MatchModel& model, sim::RobotId robot) {
  const sim::RobotState& r = sim.state().robots[robot.value];
  const sim::RobotTypeDef& t = model.type_of(robot);
  const double dx = sim.state().ball.position.x - r.pose.x, dy = sim.state().ball.position.y - r.pose.y;
  const double ahead = dx * std::cos(r.pose.theta) + dy * std::sin(r.pose.theta);
  const double side = -dx * std::sin(r.pose.theta) + dy * std::cos(r.pose.theta);
  return ahead > 0 && ahead <= 0.5 * t.length_m + model.ball.radius_m + 0.05 &&
         std::abs(side) <= 0.5 * t.handler_mouth_m;
}

/// One cycle of goToPose from the robot's true pose.
inline void drive_to_pose(sim::Simulation& sim, sim::RobotId robot, const agents::MotionLimits& limits,
                          const agents::agilo::PoseGoal& goal) {
  const sim::Pose2& p = sim.state().robots[robot.value].pose;
  const agents::Action a = agents::agilo::go_to_pose(limits, {p.x, p.y, p.theta}, goal);
  sim::Command c;
  c.v_mps = a.v_mps;
  c.omega_radps = a.omega_radps;
  sim.submit(robot, c);
  sim.advance_cycle();
}

}  // namespace midsize::experiments::detail
