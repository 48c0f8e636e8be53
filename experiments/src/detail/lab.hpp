#pragma once
// The lab of the episodes: its match file and the motion limits of its robot.

#include <string>

#include "midsize/agents/time_model.hpp"
#include "midsize/sim/match_loader.hpp"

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
  return m;
}

}  // namespace midsize::experiments::detail
