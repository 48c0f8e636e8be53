#include "midsize/agents/sparrow.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/geometry.hpp"

namespace midsize::agents::sparrow {
namespace {

using detail::bearing;
using detail::to_robot;
using detail::unit;
using detail::wrap_angle;

constexpr double kTurnOnSpotRad = 0.5;  // farther off the bearing than this: turn first
constexpr double kArrivedM = 0.1;
constexpr double kSteerGain = 3.0;
constexpr double kBehindBallM = 0.45;
constexpr double kObstacleM = 0.35;  // a range reading closer than this ahead is something to dodge
constexpr double kShotRangeM = 7.0;
constexpr double kPressedM = 0.7;  // an opponent this close: shoot now if roughly on target

class SparrowBrain final : public Brain {
 public:
  SparrowBrain(const Roster& roster, std::optional<Eigen::Vector2d> fixed)
      : roster_(roster), fixed_(fixed) {}

  Action act(const Situation& s) override {
    const Eigen::Vector3d pose = s.belief.own_pose();
    const MotionLimits& limits = s.roster.me().limits;
    const v1::RobotTypeParams& type = s.roster.me().type;
    const double pan = pan_for_ball(s.belief, type.pan_limit_rad(), s.belief.now_s());
    if (fixed_) {
      Action a = go_to_position(limits, pose, *fixed_);
      a.pan_rad = pan;
      return a;
    }
    const Plan& plan = s.plan;
    if (plan.rules.stand_still) return {0, 0, 0, pan};
    // the referee holds the ball on its spot at a set piece
    const bool ball_known =
        plan.rules.set_piece || s.belief.ball_known() || s.coordination.ball_known;
    const Eigen::Vector2d ball = plan.rules.set_piece    ? plan.rules.spot
                                 : s.belief.ball_known() ? s.belief.ball().position
                                                         : s.coordination.ball;
    Action a;
    switch (plan.role) {
      case Role::kGoalie:
        a = goalie(s, pose, ball, ball_known);
        break;
      case Role::kInterceptor:
        if (!ball_known) {
          a = {0, 2.0, 0, 0};  // turn and let the pan unit sweep
        } else if (plan.kicker && !plan.rules.may_kick) {
          a = arrive(s, pose, plan.target, plan.target_heading_rad);
        } else {
          a = play_ball(s, pose, ball);
        }
        break;
      case Role::kDefender:
        if (!ball_known) {
          a = {0, 1.0, 0, 0};  // turn slowly while the pan unit sweeps
          break;
        }
        a = arrive(s, pose, plan.target, ball_known ? bearing(plan.target, ball) : pose.z());
        a = dodge(s, a);
        break;
      case Role::kSupporter:
        if (!ball_known) {
          a = {0, 1.0, 0, 0};
          break;
        }
        a = arrive(s, pose, open_space(s, plan.target),
                   ball_known ? bearing(plan.target, ball) : pose.z());
        a = dodge(s, a);
        break;
    }
    a.pan_rad = pan;
    return a;
  }

 private:
  // goToPosition, then face `heading` once there (the Sparrow has no goal heading while driving)
  static Action arrive(const Situation& s, const Eigen::Vector3d& pose,
                       const Eigen::Vector2d& target, double heading) {
    const MotionLimits& limits = s.roster.me().limits;
    const Eigen::Vector2d via = way_point(pose.head<2>(), target, obstacles(s.belief));
    if (via != target) return go_to_position(limits, pose, via, 0.8);
    if ((target - pose.head<2>()).norm() > kArrivedM) return go_to_position(limits, pose, target);
    return {0, std::clamp(kSteerGain * wrap_angle(heading - pose.z()), -2.0, 2.0), 0, 0};
  }

  // its own idea of support: away from the nearest opponent of the team's spot
  static Eigen::Vector2d open_space(const Situation& s, Eigen::Vector2d target) {
    if (s.plan.rules.set_piece) return target;  // the team's spot keeps the referee's distances
    for (const PointEstimate& o : s.belief.opponents()) {
      const Eigen::Vector2d d = target - o.position;
      if (d.norm() < 1.0)
        target = s.roster.inside(o.position +
                                 (d.norm() > 1e-3 ? d.normalized() : Eigen::Vector2d(0, 1)) * 1.0);
    }
    return target;
  }

  // the infrared rangers: steer away from what is close ahead
  static Action dodge(const Situation& s, Action a) {
    const auto& r = s.percept.ranges_m();
    const int n = r.size();
    if (n < 2 || a.v_mps <= 0) return a;
    for (int i = 0; i < n; ++i) {
      const double angle = -std::numbers::pi / 2 + std::numbers::pi * i / (n - 1);
      if (std::abs(angle) < std::numbers::pi / 4 + 1e-9 && r[i] < kObstacleM) {
        a.v_mps *= 0.4;
        a.omega_radps += angle >= 0 ? -2.0 : 2.0;
      }
    }
    return a;
  }

  Action play_ball(const Situation& s, const Eigen::Vector3d& pose, const Eigen::Vector2d& ball) {
    const Plan& plan = s.plan;
    const MotionLimits& limits = s.roster.me().limits;
    const v1::RobotTypeParams& type = s.roster.me().type;
    const double front = type.length_m() / 2 + s.roster.ball_radius_m;
    const double shoot = bearing(ball, plan.kick_target);
    const Eigen::Vector2d p = pose.head<2>();
    const bool pass = plan.kick_speed_mps > 0;
    const double to_ball = wrap_angle(bearing(p, ball) - pose.z());
    const double err = wrap_angle(bearing(p, plan.kick_target) - pose.z());
    bool pressed = false;
    for (const PointEstimate& o : s.belief.opponents())
      pressed = pressed || (o.position - p).norm() < kPressedM;
    // shoot on target, or early when pressed; armed while the ball is just
    // ahead, the kicker fires as it reaches the plate
    const double range = (plan.kick_target - p).norm();
    const bool shoot_now =
        (std::abs(err) < aim_tolerance_rad(range, pass) && (pass || range < kShotRangeM)) ||
        (!pass && pressed && std::abs(err) < 0.6);
    const double kick = shoot_now && (ball - p).norm() < front + 0.8 && std::abs(to_ball) < 0.6
                            ? (pass ? plan.kick_speed_mps : type.kick_max_speed_mps())
                            : 0.0;
    // our set piece, from the place behind the ball: straight up to it, kicker armed
    if (plan.kicker) return {0.4, std::clamp(1.5 * err, -0.3, 0.3), plan.kick_speed_mps, 0};
    // a shot once begun goes on for a moment with the kicker armed
    const double now = s.belief.now_s();
    if (kick > 0 && !pass) shot_until_s_ = now + 0.6;
    if (!pass && now < shot_until_s_ && std::abs(err) < 0.6)
      return {1.0, std::clamp(2.0 * err, -0.6, 0.6), type.kick_max_speed_mps(), 0};
    // close and ahead: the ball is at the pocket (its belief is too noisy this close to chase)
    if ((ball - p).norm() < front + 0.25 && std::abs(to_ball) < 0.45) {
      if (shoot_now) return {pass ? 0.3 : 0.5, 0, kick, 0};
      if (pass)
        return {0, std::clamp(2.5 * err, -2.0, 2.0), 0, 0};   // one touch only at a set piece
      return {0.35, std::clamp(2.5 * err, -1.6, 1.6), 0, 0};  // turn with the ball
    }
    // behind the ball, looking at the target: then drive through it
    const double off_line = std::abs(wrap_angle(bearing(p, ball) - shoot));
    if (off_line < 0.45 || (ball - p).norm() < 0.5) {
      Action a = go_to_position(limits, pose, ball, pass ? 0.5 : 1.0);
      a.kick_speed_mps = kick;
      return a;
    }
    const Eigen::Vector2d behind = ball - kBehindBallM * unit(shoot);
    // a straight way to the point behind would hit the ball: go round it on the nearer side
    const Eigen::Vector2d to = behind - p;
    const double t = std::clamp((ball - p).dot(to) / std::max(1e-9, to.squaredNorm()), 0.0, 1.0);
    if ((p + t * to - ball).norm() < 0.35) {
      const Eigen::Vector2d left = ball + 0.6 * unit(shoot + std::numbers::pi / 2);
      const Eigen::Vector2d right = ball + 0.6 * unit(shoot - std::numbers::pi / 2);
      return go_to_position(limits, pose, (left - p).norm() < (right - p).norm() ? left : right,
                            0.8);
    }
    return go_to_position(limits, pose, way_point(p, behind, obstacles(s.belief)), 0.6);
  }

  Action goalie(const Situation& s, const Eigen::Vector3d& pose, const Eigen::Vector2d& ball,
                bool ball_known) const {
    const Eigen::Vector2d target = s.plan.target;
    if (std::abs(pose.x() - target.x()) > 0.35)
      return arrive(s, pose, target, std::numbers::pi / 2);
    // sideways along the line: face ±90° and drive, reversing as needed
    const double along = std::sin(pose.z()) >= 0 ? std::numbers::pi / 2 : -std::numbers::pi / 2;
    const double err = wrap_angle(along - pose.z());
    const double dy = (target.y() - pose.y()) * (along > 0 ? 1.0 : -1.0);
    Action a{std::clamp(3.5 * dy, -1.5, 2.0) * std::max(0.0, std::cos(err)),
             std::clamp(3.0 * err, -3.0, 3.0), 0, 0};
    if (ball_known && s.plan.rules.may_kick && (ball - pose.head<2>()).norm() < 0.45)
      a.kick_speed_mps = s.roster.me().type.kick_max_speed_mps();
    return a;
  }

  const Roster& roster_;
  std::optional<Eigen::Vector2d> fixed_;
  double shot_until_s_ = -1e9;  // a shot under way: kicker armed until then
};

}  // namespace

Action go_to_position(const MotionLimits& limits, const Eigen::Vector3d& pose,
                      const Eigen::Vector2d& target, double arrive_speed_mps) {
  Action a;
  const Eigen::Vector2d d = target - pose.head<2>();
  const double dist = d.norm();
  if (dist < kArrivedM && arrive_speed_mps <= 0) return a;
  const double err = wrap_angle(std::atan2(d.y(), d.x()) - pose.z());
  a.omega_radps = std::clamp(kSteerGain * err, -limits.max_omega_radps, limits.max_omega_radps);
  if (std::abs(err) > kTurnOnSpotRad) return a;  // turn on the spot first
  const double brake =
      std::sqrt(arrive_speed_mps * arrive_speed_mps + 2.0 * 0.6 * limits.max_accel_mps2 * dist);
  a.v_mps = std::min(limits.max_speed_mps, brake) * std::cos(err);
  return a;
}

double pan_for_ball(const BeliefState& belief, double pan_limit_rad, double t_s) {
  if (pan_limit_rad <= 0) return 0;
  if (belief.ball_known() && belief.ball_unseen_by_me_s() < 1.0) {
    const Eigen::Vector3d pose = belief.own_pose();
    return std::clamp(wrap_angle(bearing(pose.head<2>(), belief.ball().position) - pose.z()),
                      -pan_limit_rad, pan_limit_rad);
  }
  return pan_limit_rad * std::sin(2.0 * t_s);  // sweep until it shows up
}

std::unique_ptr<Brain> make_brain(const Roster& roster, std::optional<Eigen::Vector2d> fixed_goal) {
  return std::make_unique<SparrowBrain>(roster, fixed_goal);
}

}  // namespace midsize::agents::sparrow
