#include "midsize/agents/agilo.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/geometry.hpp"

namespace midsize::agents::agilo {
namespace {

using detail::bearing;
using detail::to_robot;
using detail::unit;
using detail::wrap_angle;

constexpr double kArrivedM = 0.06;
constexpr double kHoldM = 0.1;      // closer than this to a pose to stay at: there
constexpr double kReleaseM = 0.35;  // pushed or wandered this far off it: drive again
constexpr double kLeadGain = 0.5;   // lead = gain × distance ...
constexpr double kMaxLeadM = 0.8;   // ... at most this far behind the goal pose
constexpr double kHeadingBlendM = 0.25;
constexpr double kTurnGain = 2.5;       // rad/s per rad of heading error
constexpr double kGoalieWatchM = 0.12;  // the goalie this close to its spot on the line: watch
constexpr double kGoalieDriveM = 0.35;  // this far off it: turn along the line and drive
constexpr double kShotRangeM = 6.5;
constexpr double kJamS = 1.5;
constexpr double kShotCommitS = 0.8;  // a shot keeps the kicker armed this long  // pushing the
                                      // ball this long without moving: kick it free

class AgiloBrain final : public Brain {
 public:
  AgiloBrain(const Roster& roster, std::optional<PoseGoal> fixed, const AgiloOptions& options = {})
      : roster_(roster), fixed_(fixed) {
    // each robot its own plan stream: the same match plans the same
    if (options.refine)
      planner_.emplace(options.refine, 0x5ef1ULL + 131ULL * roster.team + roster.number, options.planner);
    if (options.assert_subgoals)
      asserter_.emplace(options.assert_subgoals, 0xa55eULL + 131ULL * roster.team + roster.number, options.asserter);
  }

  Action act(const Situation& s) override {
    approaching_ = asserting_ = false;
    to_subgoal_.reset();
    const Action a = decide(s);
    // the approach ended (the ball taken, another robot's, a set piece): the next one plans afresh
    if (planner_ && !approaching_) {
      planner_->forget();
      held_.reset();
    }
    if (asserter_ && !asserting_) asserter_->forget();
    return a;
  }

  void fill(v1::Telemetry& t) const override {
    if (asserter_ && asserting_) {
      v1::ApproachAssertion* a = t.mutable_assertion();
      a->set_predicted_fail(asserter_->predicted_fail());
      a->set_to_subgoal(to_subgoal_.has_value());
      if (to_subgoal_) {
        a->set_subgoal_x_m((*to_subgoal_)[0]);
        a->set_subgoal_y_m((*to_subgoal_)[1]);
        a->set_subgoal_theta_rad((*to_subgoal_)[2]);
        a->set_subgoal_v_mps((*to_subgoal_)[3]);
      }
      a->set_plans(asserter_->counters().plans);
      a->set_asserted(asserter_->counters().asserted);
      a->set_no_subgoal(asserter_->counters().no_subgoal);
    }
    if (!planner_ || !approaching_) return;
    v1::ApproachRefinement* r = t.mutable_refinement();
    r->set_heading_rad(choice_.heading_rad);
    r->set_speed_mps(choice_.speed_mps);
    r->set_predicted_s(choice_.predicted_s);
    r->set_fixed_predicted_s(choice_.fixed_predicted_s);
    r->set_refined(choice_.refined);
    r->set_plans(planner_->counters().plans);
    r->set_fallbacks(planner_->counters().fallbacks);
  }

 private:
  Action decide(const Situation& s) {
    const Eigen::Vector3d pose = s.belief.own_pose();
    const MotionLimits& limits = s.roster.me().limits;
    if (fixed_) return hold(limits, pose, *fixed_);
    const Plan& plan = s.plan;
    if (plan.rules.stand_still) return {};
    // the referee holds the ball on its spot at a set piece
    const bool ball_known =
        plan.rules.set_piece || s.belief.ball_known() || s.coordination.ball_known;
    const Eigen::Vector2d ball = plan.rules.set_piece    ? plan.rules.spot
                                 : s.belief.ball_known() ? s.belief.ball().position
                                                         : s.coordination.ball;
    switch (plan.role) {
      case Role::kGoalie:
        return goalie(s, pose, ball, ball_known);
      case Role::kInterceptor:
        if (!ball_known) return search(pose);
        if (plan.kicker && !plan.rules.may_kick)
          return position(s, pose, plan.target, plan.target_heading_rad);
        return play_ball(s, pose, ball);
      case Role::kDefender:
      case Role::kSupporter:
        // the fixed camera must be turned to find a ball nobody knows of
        if (!ball_known) return search(pose);
        return position(s, pose, plan.target,
                        ball_known ? bearing(plan.target, ball) : plan.target_heading_rad);
    }
    return {};
  }

  Action search(const Eigen::Vector3d&) const { return {0.0, 1.2, 0, 0}; }

  // positioning: goToPose onto the target, facing the ball
  Action position(const Situation& s, const Eigen::Vector3d& pose, const Eigen::Vector2d& target,
                  double heading) {
    const Eigen::Vector2d via = way_point(pose.head<2>(), target, obstacles(s.belief));
    if (via != target)
      return go_to_pose(s.roster.me().limits, pose, {via, bearing(pose.head<2>(), via), 0.8});
    return hold(s.roster.me().limits, pose, {target, heading, 0.0});
  }

  // goToPose onto a pose to stay at: once there, only turn — the own-pose
  // belief wanders by its noise, and chasing it would be driving to and fro
  Action hold(const MotionLimits& limits, const Eigen::Vector3d& pose, const PoseGoal& goal) {
    const double d = (goal.position - pose.head<2>()).norm();
    if (holding_ && (goal.position - *holding_).norm() > 0.05) holding_.reset();
    if (holding_ && d > kReleaseM) holding_.reset();
    if (!holding_ && d < kHoldM) holding_ = goal.position;
    if (holding_) {
      return {0.0,
              std::clamp(kTurnGain * wrap_angle(goal.theta_rad - pose.z()), -limits.max_omega_radps,
                         limits.max_omega_radps),
              0, 0};
    }
    return go_to_pose(limits, pose, goal);
  }

  // approachBall, dribbleBall and kick
  Action play_ball(const Situation& s, const Eigen::Vector3d& pose, const Eigen::Vector2d& ball) {
    const Plan& plan = s.plan;
    const v1::RobotTypeParams& type = s.roster.me().type;
    const double front = type.length_m() / 2 + s.roster.ball_radius_m;
    const double shoot = bearing(ball, plan.kick_target);
    const Eigen::Vector2d p = pose.head<2>();
    const double to_ball = wrap_angle(bearing(p, ball) - pose.z());
    // the ball close and ahead: it is in (or just before) the rail. The
    // ball's belief is too noisy this close to chase it; trust the rail and
    // drive for the target instead
    const bool in_rail = (ball - p).norm() < front + 0.3 && std::abs(to_ball) < 0.5;
    const bool pass = plan.kick_speed_mps > 0;
    const double err = wrap_angle(bearing(p, plan.kick_target) - pose.z());
    const bool aimed = std::abs(err) < aim_tolerance_rad((plan.kick_target - p).norm(), pass) &&
                       (pass || (plan.kick_target - p).norm() < kShotRangeM);
    // kick: the kicker is armed while the robot looks at the target with the
    // ball just ahead, and fires as the ball reaches the plate — the kick is
    // the touch (full strength at the goal, the plan's speed for a pass)
    const double kick = aimed && (ball - p).norm() < front + 0.8 && std::abs(to_ball) < 0.6
                            ? (pass ? plan.kick_speed_mps : type.kick_max_speed_mps())
                            : 0.0;
    // our set piece, from the place behind the ball: walk straight up to it
    // with the kicker armed, so the first touch is the kick
    if (plan.kicker) return {0.4, std::clamp(1.5 * err, -0.3, 0.3), plan.kick_speed_mps, 0};
    // a shot once begun goes on for a moment with the kicker armed: the ball's
    // belief is too noisy this close to say when it reaches the plate
    const double now = s.belief.now_s();
    if (kick > 0 && !pass) shot_until_s_ = now + kShotCommitS;
    if (!pass && now < shot_until_s_ &&
        std::abs(err) < 2.0 * aim_tolerance_rad((plan.kick_target - p).norm(), false))
      return {0.9, std::clamp(2.0 * err, -0.5, 0.5), type.kick_max_speed_mps(), 0};
    // jammed against robots with the ball in the rail: kick it out of there
    const bool jammed = in_rail && !pass && std::abs(s.belief.own_speed_mps()) < 0.1;
    if (!jammed) jam_since_s_.reset();
    if (jammed && !jam_since_s_) jam_since_s_ = s.belief.now_s();
    if (jammed && s.belief.now_s() - *jam_since_s_ > kJamS)
      return {0.3, 0.0, type.kick_max_speed_mps(), 0};
    if (in_rail) {
      // a set piece's ball may be touched once: turn onto the target before touching it
      if (pass && !aimed) return {0.0, std::clamp(2.0 * err, -1.5, 1.5), 0, 0};
      if (aimed) return {pass ? 0.3 : 0.8, 0.0, kick, 0};
      return dribble_ball(s.roster.me().limits, pose, s.belief.own_speed_mps(), plan.kick_target);
    }
    // close, behind the ball and roughly facing it: drive through it along the
    // shot — gently where rollers are to take it (a ball bumped at 1 m/s
    // bounces off the plate faster than their grip can hold it)
    const bool gripping = s.roster.me().limits.handler_grip_mps2 > 0;
    // approachBall's subgoal: behind the ball, looking along the shot — or
    // the heading and speed refinement chooses for it (--refine on)
    const auto [heading, speed] = subgoal(s, pose, ball, front, shoot, pass);
    if ((ball - p).norm() < front + 0.5 && std::abs(to_ball) < 0.6 &&
        std::abs(wrap_angle(bearing(p, ball) - heading)) < 0.6)
      return {pass || gripping ? 0.5 : 1.0, std::clamp(2.0 * to_ball, -1.0, 1.0), kick, 0};
    // approachBall: the goal pose is behind the ball, looking along the subgoal's heading
    const PoseGoal goal{ball - (front - 0.05) * unit(heading), heading, speed};
    if (asserter_) return asserted_approach(s, pose, ball, front, goal);
    // on the wrong side of the ball: round it, not through it
    std::vector<Eigen::Vector2d> around = obstacles(s.belief);
    if (std::abs(wrap_angle(bearing(p, ball) - heading)) > 0.6) around.push_back(ball);
    const Eigen::Vector2d via = way_point(p, intermediate_point(pose, goal), around);
    if (via != intermediate_point(pose, goal))
      return go_to_pose(s.roster.me().limits, pose, {via, bearing(pose.head<2>(), via), 0.8});
    return go_to_pose(s.roster.me().limits, pose, goal);
  }

  // the heading and speed at the ball the approach drives for: fixed, or
  // refined (Ch. 5) with the dribble towards the shot as the next action.
  // A pass has no dribble after it: fixed. Near the ball the plan holds —
  // a new one there would turn the robot away from a ball it is taking.
  std::pair<double, double> subgoal(const Situation& s, const Eigen::Vector3d& pose, const Eigen::Vector2d& ball,
                                    double front, double shoot, bool pass) {
    const std::pair<double, double> fixed{shoot, kApproachSpeedAtBall_mps};
    if (!planner_ || pass) return fixed;
    approaching_ = true;
    if (held_ && (ball - pose.head<2>()).norm() < front + 0.6) return *held_;
    ApproachProblem problem;
    problem.robot = {pose.x(), pose.y(), pose.z(), s.belief.own_velocity().x(), s.belief.own_velocity().y()};
    problem.ball = ball;
    problem.destination = dribble_destination(ball, s.plan.kick_target);
    problem.stand_off_m = front - 0.05;  // where the fixed subgoal's goal pose lies
    problem.max_speed_at_ball_mps = kApproachSpeedAtBall_mps;
    choice_ = planner_->choose(s.belief.now_s(), problem, fixed.first, fixed.second);
    held_ = {choice_.heading_rad, choice_.speed_mps};
    return *held_;
  }

  // approachBall by subgoal assertion (Ch. 6): the collision tree judges
  // goToPose onto the pose a position tolerance short of the ball — where
  // it learned to judge it — and where it predicts a bump, the approach
  // drives through the asserted subgoal first; robots are still gone round
  Action asserted_approach(const Situation& s, const Eigen::Vector3d& pose, const Eigen::Vector2d& ball,
                           double front, const PoseGoal& goal) {
    asserting_ = true;
    const MotionLimits& limits = s.roster.me().limits;
    const Eigen::Vector2d p = pose.head<2>();
    const Eigen::Vector2d before = ball - (front + kLegTolerance[0]) * unit(goal.theta_rad);
    const RobotMotion robot{p.x(), p.y(), pose.z(), s.belief.own_velocity().x(), s.belief.own_velocity().y()};
    to_subgoal_ = asserter_->subgoal(robot, {before.x(), before.y(), goal.theta_rad, goal.speed_mps}, ball);
    const PoseGoal target =
        to_subgoal_ ? PoseGoal{{(*to_subgoal_)[0], (*to_subgoal_)[1]}, (*to_subgoal_)[2], (*to_subgoal_)[3]} : goal;
    const Eigen::Vector2d aim = intermediate_point(pose, target);
    const Eigen::Vector2d via = way_point(p, aim, obstacles(s.belief));
    if (via != aim) return go_to_pose(limits, pose, {via, bearing(p, via), 0.8});
    return go_to_pose(limits, pose, target);
  }

  // the goalie faces along its goal line and drives back and forth on it
  Action goalie(const Situation& s, const Eigen::Vector3d& pose, const Eigen::Vector2d& ball,
                bool ball_known) {
    const Eigen::Vector2d target = s.plan.target;
    const double along = pose.z() >= 0 ? std::numbers::pi / 2 : -std::numbers::pi / 2;
    if (std::abs(pose.x() - target.x()) > 0.3 || std::abs(pose.y() - target.y()) > 1.5)
      return go_to_pose(s.roster.me().limits, pose, {target, along, 0.0});
    Action a;
    // on its spot it looks at the ball (its fixed camera sees along its
    // heading only); it turns along the line again to drive
    const double off = std::abs(target.y() - pose.y());
    if (off > kGoalieDriveM) watching_ = false;
    if (off < kGoalieWatchM) watching_ = true;
    if (watching_ && ball_known) {
      a.omega_radps =
          std::clamp(kTurnGain * wrap_angle(bearing(pose.head<2>(), ball) - pose.z()), -2.0, 2.0);
    } else {
      const double err = wrap_angle(along - pose.z());
      a.omega_radps = std::clamp(kTurnGain * err, -2.0, 2.0);
      const double dy = (target.y() - pose.y()) * (along > 0 ? 1.0 : -1.0);
      a.v_mps = std::clamp(3.0 * dy, -0.8, 1.5) * std::max(0.0, std::cos(err));
    }
    // clear a ball that reaches it
    if (ball_known && s.plan.rules.may_kick && (ball - pose.head<2>()).norm() < 0.45) {
      a.kick_speed_mps = s.roster.me().type.kick_max_speed_mps();
    }
    return a;
  }

  const Roster& roster_;
  std::optional<PoseGoal> fixed_;
  std::optional<Eigen::Vector2d> holding_;  // the position it has reached and stays at
  std::optional<double> jam_since_s_;       // since when it pushes the ball without moving
  double shot_until_s_ = -1e9;              // a shot under way: kicker armed until then
  bool watching_ = false;                   // the goalie is on its spot, facing the ball
  std::optional<ApproachPlanner> planner_;  // the refined approach's; none: the fixed subgoal
  bool approaching_ = false;                // this cycle drove for an approach's subgoal
  std::optional<std::pair<double, double>> held_;  // the subgoal driven for (heading rad, speed m/s)
  ApproachChoice choice_;                   // the last plan's, for the telemetry
  std::optional<ApproachAsserter> asserter_;  // the asserted approach's; none: the hand-written way-point
  bool asserting_ = false;                  // this cycle approached by assertion
  std::optional<planning::Pose> to_subgoal_;  // this cycle drove for an asserted subgoal
};

}  // namespace

Eigen::Vector2d intermediate_point(const Eigen::Vector3d& pose, const PoseGoal& goal) {
  const double d = (goal.position - pose.head<2>()).norm();
  const double lead = std::clamp(kLeadGain * d, 0.0, kMaxLeadM);
  return goal.position - lead * unit(goal.theta_rad);
}

Action go_to_pose(const MotionLimits& limits, const Eigen::Vector3d& pose, const PoseGoal& goal) {
  Action a;
  const Eigen::Vector2d p = pose.head<2>();
  const double d = (goal.position - p).norm();
  if (d < kArrivedM && goal.speed_mps <= 0) {
    // there: turn on the spot onto the goal heading
    a.omega_radps = std::clamp(kTurnGain * wrap_angle(goal.theta_rad - pose.z()),
                               -limits.max_omega_radps, limits.max_omega_radps);
    return a;
  }
  double aim = bearing(p, intermediate_point(pose, goal));
  if (d < kHeadingBlendM) {
    // passed the goal pose without reaching it (heading or offset not
    // there yet): back up onto it along the goal heading, rather than turn
    // round and orbit it — a unicycle that tries to turn onto a point this
    // close circles it
    const Eigen::Vector2d along = unit(goal.theta_rad);
    const double ahead = (goal.position - p).dot(along);
    if (ahead < 0 && std::abs(wrap_angle(goal.theta_rad - pose.z())) < 0.6) {
      const double lateral = (goal.position - p).dot(Eigen::Vector2d{-along.y(), along.x()});
      a.v_mps = std::max(-0.5 * limits.max_speed_mps, 2.0 * ahead);
      // reversing, steering the tail towards the line through the goal pose
      const double steer = goal.theta_rad - std::clamp(3.0 * lateral, -0.5, 0.5);
      a.omega_radps = std::clamp(kTurnGain * wrap_angle(steer - pose.z()),
                                 -limits.max_omega_radps, limits.max_omega_radps);
      return a;
    }
    aim = goal.theta_rad + wrap_angle(aim - goal.theta_rad) * (d / kHeadingBlendM);
  }
  const double err = wrap_angle(aim - pose.z());
  // the speed from which the robot can still brake to the goal speed, and
  // less of it the further it looks away from where it goes
  const double brake =
      std::sqrt(goal.speed_mps * goal.speed_mps + 2.0 * 0.7 * limits.max_accel_mps2 * d);
  const double align = std::max(0.0, std::cos(err));
  a.v_mps = std::min({limits.max_speed_mps, brake}) * align * align * align;
  a.omega_radps = std::clamp(kTurnGain * err, -limits.max_omega_radps, limits.max_omega_radps);
  return a;
}

Action dribble_ball(const MotionLimits& limits, const Eigen::Vector3d& pose, double speed_mps,
                    const Eigen::Vector2d& target) {
  const double err = wrap_angle(bearing(pose.head<2>(), target) - pose.z());
  if (limits.handler_grip_mps2 <= 0) {
    // carry the ball in the passive rail, turning gently towards the target:
    // a sharp turn or full speed off the target's bearing loses it
    return {std::abs(err) < 0.6 ? 1.0 : 0.5, std::clamp(1.5 * err, -1.2, 1.2), 0, 0};
  }
  const double budget = 0.6 * limits.handler_grip_mps2;  // m/s², the rest for noise
  const double reach = limits.reach_m;
  const double v_now = std::max(0.0, speed_mps);
  // sideways: at most 70 % of the budget, the turn round the robot alone at most half
  const double lateral = 0.7 * budget;
  double w = std::min({limits.max_omega_radps, std::sqrt(0.5 * budget / reach), std::abs(2.0 * err)});
  if (v_now * w + w * w * reach > lateral)  // the largest w with v·w + w²·reach within it
    w = (-v_now + std::sqrt(v_now * v_now + 4 * reach * lateral)) / (2 * reach);
  const double omega = std::copysign(w, err);
  // along: what the budget leaves, reached through the motors' lag
  const double along = std::sqrt(std::max(0.0, budget * budget - std::pow(v_now * w + w * w * reach, 2)));
  const double step = along * std::max(limits.response_lag_s, 0.05);
  const double dribble_top = 0.8 * limits.max_speed_mps;
  const double curve = w > 1e-6 ? (lateral - w * w * reach) / w : dribble_top;
  // a turning circle through the target (radius d / (2 sin err)), not round it
  const double d = (target - pose.head<2>()).norm();
  const double through = std::abs(std::sin(err)) > 0.05 ? w * d / (2 * std::abs(std::sin(err))) : dribble_top;
  const double wanted =
      std::clamp(std::min({curve, through, dribble_top * std::max(0.0, std::cos(err))}), 0.0, dribble_top);
  return {std::clamp(wanted, v_now - step, v_now + step), omega, 0, 0};
}

std::unique_ptr<Brain> make_brain(const Roster& roster, std::optional<PoseGoal> fixed_goal) {
  return std::make_unique<AgiloBrain>(roster, fixed_goal);
}

std::unique_ptr<Brain> make_brain(const Roster& roster, const AgiloOptions& options) {
  return std::make_unique<AgiloBrain>(roster, std::nullopt, options);
}

Eigen::Vector2d dribble_destination(const Eigen::Vector2d& ball, const Eigen::Vector2d& kick_target) {
  const double to_target = (kick_target - ball).norm();
  if (to_target < 1e-6) return kick_target;
  const double along = std::min(to_target, std::max(1.0, to_target - (kShotRangeM - 0.5)));
  return ball + along * (kick_target - ball) / to_target;
}

}  // namespace midsize::agents::agilo
