#pragma once
/// Predicted time for a robot to reach the ball (the seed's Ch. 7): the
/// turn it needs, then acceleration to its top speed, from the parameters of
/// its type as every teammate learns them from the Welcome. Learned action
/// models replace it later; a distance-over-top-speed model is the baseline.

#include <cstdint>
#include <vector>

#include "midsize/v1/midsize.pb.h"

namespace midsize::agents {

struct MotionLimits {
  double max_speed_mps = 2.0, max_accel_mps2 = 2.0;
  double max_omega_radps = 4.0, max_alpha_radps2 = 8.0;
  double response_lag_s = 0.0;
  double reach_m = 0.35;  // centre to ball centre when the ball is at the handler
  double handler_grip_mps2 = 0;  // an active handler's grip on the ball; 0: passive
  static MotionLimits of(const v1::RobotTypeParams& type, double ball_radius_m);
};

struct RobotMotion {
  double x_m = 0, y_m = 0, theta_rad = 0;
  double vx_mps = 0, vy_mps = 0;
};

struct BallMotion {
  double x_m = 0, y_m = 0, vx_mps = 0, vy_mps = 0;
  double deceleration_mps2 = 0.3;  // rolling resistance, as the ball slows
};

/// Turn, then drive: the time to a standing point.
double time_to_point(const MotionLimits& limits, const RobotMotion& robot, double x_m, double y_m);
/// Where the robot meets the rolling ball: the earliest time it can be at
/// the ball (searched over the ball's path, at most 10 s) and where the ball
/// is then.
struct Interception {
  double time_s = 0;
  double x_m = 0, y_m = 0;
};
Interception intercept_ball(const MotionLimits& limits, const RobotMotion& robot, const BallMotion& ball);
/// intercept_ball's time.
double time_to_ball(const MotionLimits& limits, const RobotMotion& robot, const BallMotion& ball);
/// The seed's baseline: straight-line distance over top speed.
double naive_time_to_ball(const MotionLimits& limits, const RobotMotion& robot,
                          const BallMotion& ball);

/// Implicit coordination: who of the field players should go, given each
/// one's predicted time; within `margin_s` of the best, the higher player
/// number goes (the locker-room agreement). 0 when the list is empty.
struct Candidate {
  std::uint32_t number = 0;
  double time_s = 0;
};
std::uint32_t choose_interceptor(const std::vector<Candidate>& candidates, double margin_s = 0.15);

}  // namespace midsize::agents
