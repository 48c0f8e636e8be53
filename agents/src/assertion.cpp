#include "midsize/agents/assertion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/shipped.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/sim/match_loader.hpp"

namespace midsize::agents {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kSuccess = 1;  // the collision tree's classes: Fail, Success

RobotMotion motion(const planning::Pose& p) { return {p[0], p[1], p[2], p[3] * std::cos(p[2]), p[3] * std::sin(p[2])}; }

std::vector<double> features(const planning::Pose& from, const planning::Pose& to) {
  return go_to_pose_features(motion(from), to[0], to[1], to[2], to[3]);
}

}  // namespace

Result<CollisionModels> CollisionModels::load(const std::string& models_dir, const std::string& robot_type) {
  const std::string stem = models_dir + "/" + robot_type + "_goToPose";
  auto duration_text = models::read_text_file(stem + ".json");
  if (!duration_text) return duration_text.error();
  auto duration = models::ModelTree::from_json(*duration_text, stem + ".json");
  if (!duration) return duration.error();
  auto collision_text = models::read_text_file(stem + "_collision.json");
  if (!collision_text) return collision_text.error();
  auto collision = models::DecisionTree::from_json(*collision_text, stem + "_collision.json");
  if (!collision) return collision.error();
  if (duration->features() != go_to_pose_feature_names())
    return Error{"not a goToPose model: its features are not goToPose's", stem + ".json"};
  if (collision->features() != go_to_pose_feature_names())
    return Error{"not a goToPose collision model: its features are not goToPose's", stem + "_collision.json"};
  if (collision->classes() != std::vector<std::string>{"Fail", "Success"})
    return Error{"not a collision model: its classes must be Fail and Success", stem + "_collision.json"};
  return CollisionModels{std::move(*duration), std::move(*collision)};
}

Result<std::shared_ptr<const CollisionModels>> CollisionModels::shipped(const std::string& robot_type) {
  const std::string dir = sim::default_config_dir() + "/models";
  return detail::shipped_once<CollisionModels>(dir + "/" + robot_type, [&] { return load(dir, robot_type); });
}

planning::LegModels CollisionModels::legs() const {
  planning::LegModels m;
  m.duration = [this](const planning::Pose& from, const planning::Pose& to) -> std::optional<double> {
    return go_to_pose.predict(features(from, to));
  };
  m.succeeds = [this](const planning::Pose& from, const planning::Pose& to) {
    return collision.predict(features(from, to)) == kSuccess;
  };
  return m;
}

std::function<bool(const planning::Pose&, const planning::Pose&)> clear_of(const Eigen::Vector2d& ball,
                                                                             double clearance_m) {
  return [ball, clearance_m](const planning::Pose& from, const planning::Pose& to) {
    const Eigen::Vector2d a{from[0], from[1]}, d = Eigen::Vector2d{to[0], to[1]} - a;
    const double length2 = d.squaredNorm();
    const double u = length2 > 0 ? std::clamp((ball - a).dot(d) / length2, 0.0, 1.0) : 0.0;
    return (a + u * d - ball).norm() >= clearance_m;
  };
}

ApproachAsserter::ApproachAsserter(std::shared_ptr<const CollisionModels> models, std::uint64_t seed,
                                   AsserterOptions options)
    : models_(std::move(models)), legs_(models_->legs()), seed_(seed), options_(options) {}

std::optional<planning::Pose> ApproachAsserter::subgoal(const RobotMotion& robot, const planning::Pose& goal,
                                                        const Eigen::Vector2d& ball) {
  bool moved = plan_ && (std::hypot(goal[0] - plan_->goal[0], goal[1] - plan_->goal[1]) > options_.goal_moved_m ||
                               std::abs(std::remainder(goal[2] - plan_->goal[2], 2 * kPi)) > options_.goal_turned_rad);
  const planning::Pose here{robot.x_m, robot.y_m, robot.theta_rad,
                            robot.vx_mps * std::cos(robot.theta_rad) + robot.vy_mps * std::sin(robot.theta_rad)};
  if (moved && plan_->subgoal) {
    // the subgoal still serves the moved goal: keep it, no new plan
    planning::LegModels legs = legs_;
    legs.first_leg_clear = clear_of(ball, options_.clearance_m);
    if (planning::subgoal_valid(legs, here, *plan_->subgoal, goal, options_.margin)) {
      plan_->goal = goal;
      ++counters_.kept;
      moved = false;
    }
  }
  if (!plan_ || moved) {
    ++counters_.plans;
    Plan p;
    p.goal = goal;
    planning::LegModels legs = legs_;
    legs.first_leg_clear = clear_of(ball, options_.clearance_m);
    planning::AssertionOptions o;
    o.margin = options_.margin;
    o.samples = options_.samples;
    o.max_draws = options_.max_draws;
    o.seed = seed_ * 0x9e3779b97f4a7c15ULL + counters_.plans;  // a stream per plan, in plan order
    const auto a = planning::assert_subgoal(legs, here, goal, o);
    // refused (a belief that is not a number) or nothing valid: approach directly, counted
    p.predicted_fail = !a || a->needed;
    if (a && a->found) {
      p.subgoal = a->subgoal;
      ++counters_.asserted;
    } else if (p.predicted_fail) {
      ++counters_.no_subgoal;
    }
    plan_ = p;
  }
  if (!plan_->subgoal) return std::nullopt;
  const planning::Pose& via = *plan_->subgoal;
  // the first leg is done once the subgoal pose is reached, as an episode's goal is
  if (std::hypot(here[0] - via[0], here[1] - via[1]) <= kLegTolerance[0] &&
      std::abs(std::remainder(here[2] - via[2], 2 * kPi)) <= kLegTolerance[2]) {
    plan_->subgoal.reset();
    return std::nullopt;
  }
  return via;
}

}  // namespace midsize::agents
