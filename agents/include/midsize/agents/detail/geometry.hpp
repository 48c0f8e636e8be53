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

}  // namespace midsize::agents::detail
