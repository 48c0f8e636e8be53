#include "midsize/agents/time_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <type_traits>
#include <utility>

namespace midsize::agents {
namespace {

/// A rest-to-rest move of `distance` with acceleration `a` and top speed
/// `v` (symmetric: accelerate, cruise, no braking for the last stretch).
double accelerate_time(double distance, double v0, double a, double v) {
  if (distance <= 0) return 0.0;
  v0 = std::clamp(v0, 0.0, v);
  const double d_acc = (v * v - v0 * v0) / (2.0 * a);
  if (distance <= d_acc) return (-v0 + std::sqrt(v0 * v0 + 2.0 * a * distance)) / a;
  return (v - v0) / a + (distance - d_acc) / v;
}

}  // namespace

MotionLimits MotionLimits::of(const v1::RobotTypeParams& type, double ball_radius_m) {
  MotionLimits m;
  m.max_speed_mps = type.max_speed_mps();
  m.max_accel_mps2 = type.max_accel_mps2();
  m.max_omega_radps = type.max_omega_radps();
  m.max_alpha_radps2 = type.max_alpha_radps2();
  m.response_lag_s = type.response_lag_s();
  m.reach_m = 0.5 * type.length_m() + ball_radius_m;
  m.handler_grip_mps2 = type.handler_grip_mps2();
  return m;
}

double time_to_point(const MotionLimits& l, const RobotMotion& r, double x, double y) {
  const double dx = x - r.x_m, dy = y - r.y_m;
  const double dist = std::max(0.0, std::hypot(dx, dy) - l.reach_m);
  if (dist <= 0.0) return 0.0;
  const double heading = std::atan2(dy, dx);
  const double turn = std::abs(std::remainder(heading - r.theta_rad, 2.0 * std::numbers::pi));
  // the turn: accelerate and decelerate the spin, capped at the top turn rate
  const double w = l.max_omega_radps, a = l.max_alpha_radps2;
  const double turn_s = turn <= w * w / a ? 2.0 * std::sqrt(turn / a) : turn / w + w / a;
  // what speed already points at the target carries over
  const double along = (r.vx_mps * dx + r.vy_mps * dy) / std::max(1e-9, std::hypot(dx, dy));
  return l.response_lag_s + turn_s +
         accelerate_time(dist, turn > 0.3 ? 0.0 : along, l.max_accel_mps2, l.max_speed_mps);
}

namespace {

Interception search_interception(const MotionLimits& l, const RobotMotion& r, const BallMotion& b);

// The coordination judges every strategy with every time model each cycle,
// and the analytic and learned models both start from this search: the same
// question comes several times a cycle. A few recent answers per thread,
// keyed by the inputs' exact bits, answer it again (a pure function: cached
// or not, the result is the same).
struct Question {
  MotionLimits limits;
  RobotMotion robot;
  BallMotion ball;
  bool operator==(const Question& o) const { return std::memcmp(this, &o, sizeof(Question)) == 0; }
};
static_assert(std::is_trivially_copyable_v<Question> && sizeof(Question) == 17 * sizeof(double),
              "no padding: the questions compare by their bytes");

}  // namespace

Interception intercept_ball(const MotionLimits& l, const RobotMotion& r, const BallMotion& b) {
  constexpr std::size_t kRecent = 32;
  thread_local std::array<std::pair<Question, Interception>, kRecent> recent{};
  thread_local std::size_t filled = 0, next = 0;
  const Question q{l, r, b};  // no padding (asserted above): every byte is an input's
  for (std::size_t k = 0; k < filled; ++k)
    if (recent[k].first == q) return recent[k].second;
  const Interception at = search_interception(l, r, b);
  recent[next] = {q, at};
  next = (next + 1) % kRecent;
  filled = std::min(filled + 1, kRecent);
  return at;
}

namespace {

Interception search_interception(const MotionLimits& l, const RobotMotion& r, const BallMotion& b) {
  const double speed = std::hypot(b.vx_mps, b.vy_mps);
  const double stop_s = b.deceleration_mps2 > 0 ? speed / b.deceleration_mps2 : 10.0;
  const double ux = speed > 1e-9 ? b.vx_mps / speed : 0.0;
  const double uy = speed > 1e-9 ? b.vy_mps / speed : 0.0;
  // A cheap bound skips most steps exactly: time_to_point is at least the
  // lag plus the distance at top speed (0 within reach), and that bound less
  // t falls by at most (1 + ball speed / top speed) per second — so from a
  // step whose bound exceeds t by e, the steps within e / that rate cannot
  // meet the ball either (a 0.1 % margin for rounding).
  const double top = std::max(l.max_speed_mps, 1e-9);
  const double fall_rate = 1.0 + speed / top;
  double skip_until = -1.0;
  Interception at;
  for (double t = 0.0; t <= 10.0; t += 0.02) {
    const double s = std::min(t, stop_s);
    const double travelled = speed * s - 0.5 * b.deceleration_mps2 * s * s;
    at = {t, b.x_m + ux * travelled, b.y_m + uy * travelled};
    if (t < skip_until) continue;
    const double dist = std::hypot(at.x_m - r.x_m, at.y_m - r.y_m) - l.reach_m;
    const double bound = dist > 0.0 ? l.response_lag_s + dist / top : 0.0;
    if (bound > t) {
      skip_until = t + 0.999 * (bound - t) / fall_rate;
      continue;
    }
    if (t >= stop_s) {
      // the ball lies still from here on: the robot's time to it is one
      // number, and the first step of the same grid that reaches it is the answer
      const double need = time_to_point(l, r, at.x_m, at.y_m);
      for (; t <= 10.0; t += 0.02) {
        at.time_s = t;
        if (need <= t) return at;
      }
      break;
    }
    if (time_to_point(l, r, at.x_m, at.y_m) <= t) return at;
  }
  at.time_s = 10.0;  // not within 10 s: where the ball is then
  return at;
}

}  // namespace

double time_to_ball(const MotionLimits& l, const RobotMotion& r, const BallMotion& b) {
  return intercept_ball(l, r, b).time_s;
}

double naive_time_to_ball(const MotionLimits& l, const RobotMotion& r, const BallMotion& b) {
  return std::max(0.0, std::hypot(b.x_m - r.x_m, b.y_m - r.y_m) - l.reach_m) / l.max_speed_mps;
}

std::uint32_t choose_interceptor(const std::vector<Candidate>& candidates, double margin_s) {
  if (candidates.empty()) return 0;
  double best = candidates.front().time_s;
  for (const Candidate& c : candidates) best = std::min(best, c.time_s);
  std::uint32_t chosen = 0;
  for (const Candidate& c : candidates) {
    if (c.time_s <= best + margin_s) chosen = std::max(chosen, c.number);
  }
  return chosen;
}

}  // namespace midsize::agents
