#pragma once
/// Value types shared by the simulation core: ids, poses and small vectors.
/// Units are SI (m, s, rad); the field frame has its origin at the centre spot,
/// +x towards the goal that team 0 attacks, +y to the left, angles
/// counter-clockwise from +x in [-pi, pi).

#include <cmath>
#include <compare>
#include <cstdint>
#include <numbers>

namespace midsize::sim {

/// Index of a team in the match model: 0 or 1.
struct TeamId {
  std::uint8_t value = 0;
  auto operator<=>(const TeamId&) const = default;
};

/// Dense index of a robot in the match model (team 0 first, then by number).
struct RobotId {
  std::uint8_t value = 0;
  auto operator<=>(const RobotId&) const = default;
};

/// A 2D vector in metres (or m/s, depending on the field it is stored in).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  friend Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
  friend Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
  friend Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
  friend bool operator==(Vec2, Vec2) = default;
  double dot(Vec2 o) const { return x * o.x + y * o.y; }
  double cross(Vec2 o) const { return x * o.y - y * o.x; }
  double norm() const { return std::sqrt(x * x + y * y); }
  double squared_norm() const { return x * x + y * y; }
};

/// A pose in the field frame: position in m, heading in rad.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  Vec2 position() const { return {x, y}; }
  friend bool operator==(Pose2, Pose2) = default;
};

/// Wraps an angle to [-pi, pi).
inline double normalize_angle(double a) {
  constexpr double kPi = std::numbers::pi;
  if (a >= -kPi && a < kPi) return a;
  const double wrapped = a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi));
  return wrapped < kPi ? wrapped : wrapped - 2.0 * kPi;  // guard the rounding at +pi
}

/// Unit vector for a heading in rad.
inline Vec2 heading_vector(double theta) { return {std::cos(theta), std::sin(theta)}; }

}  // namespace midsize::sim
