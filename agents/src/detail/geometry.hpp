#pragma once
// Small plane-geometry helpers shared by the agents' sources.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace midsize::agents::detail {

inline double wrap_angle(double a_rad) { return std::remainder(a_rad, 2.0 * std::numbers::pi); }

inline double bearing(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  return std::atan2(to.y() - from.y(), to.x() - from.x());
}

inline Eigen::Vector2d unit(double angle_rad) { return {std::cos(angle_rad), std::sin(angle_rad)}; }

/// `p` in the frame of a robot at `pose` (x forward, y left).
inline Eigen::Vector2d to_robot(const Eigen::Vector3d& pose, const Eigen::Vector2d& p) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const Eigen::Vector2d d = p - pose.head<2>();
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

// The sim's ball rolls to a stop (rolling resistance c_rr 0.035 by default): m/s².
inline constexpr double kBallDecelMps2 = 0.34;

/// A ball rolling from `p` with `v` for `dt`, slowing to a stop; its velocity then in `v_out`.
inline Eigen::Vector2d roll_ball(const Eigen::Vector2d& p, const Eigen::Vector2d& v, double dt,
                                 Eigen::Vector2d* v_out = nullptr) {
  const double speed = v.norm();
  if (speed < 1e-6 || dt <= 0) {
    if (v_out) *v_out = dt > 0 ? Eigen::Vector2d::Zero() : v;
    return p;
  }
  const double t = std::min(dt, speed / kBallDecelMps2);
  const Eigen::Vector2d u = v / speed;
  if (v_out) *v_out = u * (speed - kBallDecelMps2 * t);
  return p + u * (speed * t - 0.5 * kBallDecelMps2 * t * t);
}

}  // namespace midsize::agents::detail
