#include "midsize/agents/action_models.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>

#include "detail/shipped.hpp"
#include "detail/geometry.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/sim/match_loader.hpp"

namespace midsize::agents {
namespace {

using detail::wrap_angle;

double forward_speed(const RobotMotion& r) {
  return r.vx_mps * std::cos(r.theta_rad) + r.vy_mps * std::sin(r.theta_rad);
}

class Analytic final : public TimeModel {
 public:
  std::string_view name() const override { return "analytic"; }
  double time_to_ball(const MotionLimits& limits, const RobotMotion& robot, const BallMotion& ball,
                      const Eigen::Vector2d&) const override {
    return agents::time_to_ball(limits, robot, ball);
  }
};

class Learned final : public TimeModel {
 public:
  explicit Learned(models::ModelTree tree) : tree_(std::move(tree)) {}
  std::string_view name() const override { return "learned"; }
  double time_to_ball(const MotionLimits& limits, const RobotMotion& robot, const BallMotion& ball,
                      const Eigen::Vector2d& kick_target) const override {
    // a linear leaf may dip below zero at the edge of its region: no time is negative
    return std::max(0.0, tree_.predict(approach_ball_features(limits, robot, ball, kick_target)));
  }

 private:
  models::ModelTree tree_;
};

double distance_to(const RobotMotion& r, const BallMotion& b) { return std::hypot(b.x_m - r.x_m, b.y_m - r.y_m); }

class DistanceOverSpeed final : public TimeModel {
 public:
  std::string_view name() const override { return "distance-over-speed"; }
  double time_to_ball(const MotionLimits& limits, const RobotMotion& robot, const BallMotion& ball,
                      const Eigen::Vector2d&) const override {
    return std::max(0.0, distance_to(robot, ball) - limits.reach_m) / std::max(limits.max_speed_mps, 1e-6);
  }
};

class Distance final : public TimeModel {
 public:
  std::string_view name() const override { return "distance"; }
  double time_to_ball(const MotionLimits&, const RobotMotion& robot, const BallMotion& ball,
                      const Eigen::Vector2d&) const override {
    return distance_to(robot, ball);
  }
};

}  // namespace

std::vector<std::string> go_to_pose_feature_names() {
  return {"v", "dist", "angle_to", "angle_at", "v_g", "delta_angle"};
}

std::vector<double> go_to_pose_features(const RobotMotion& r, double x, double y, double theta,
                                        double v_goal) {
  const double dx = x - r.x_m, dy = y - r.y_m;
  const double bearing = std::atan2(dy, dx);
  const double to = wrap_angle(bearing - r.theta_rad);
  const double side = to < 0 ? -1.0 : 1.0;
  return {forward_speed(r), std::hypot(dx, dy), std::abs(to), side * wrap_angle(theta - bearing),
          v_goal, std::abs(wrap_angle(theta - r.theta_rad))};
}

std::vector<std::string> go_to_position_feature_names() { return {"v", "dist", "angle_to"}; }

std::vector<double> go_to_position_features(const RobotMotion& r, double x, double y) {
  const double dx = x - r.x_m, dy = y - r.y_m;
  return {forward_speed(r), std::hypot(dx, dy), std::abs(wrap_angle(std::atan2(dy, dx) - r.theta_rad))};
}

std::vector<std::string> approach_ball_feature_names() {
  return {"v",      "dist",      "angle_to",      "angle_at",      "ball_speed",
          "ball_angle", "t_meet", "dist_meet", "angle_to_meet", "angle_at_meet"};
}

namespace {

// dist, angle_to (unsigned) and angle_at (the kick direction there against
// the robot's bearing, signed by the side the point lies on) of a point
std::array<double, 3> approach_geometry(const RobotMotion& r, double x, double y,
                                        const Eigen::Vector2d& target, double* side_out = nullptr) {
  const double bx = x - r.x_m, by = y - r.y_m;
  const double bearing = std::atan2(by, bx);
  const double to = wrap_angle(bearing - r.theta_rad);
  const double side = to < 0 ? -1.0 : 1.0;
  if (side_out) *side_out = side;
  const double shot = std::atan2(target.y() - y, target.x() - x);
  return {std::hypot(bx, by), std::abs(to), side * wrap_angle(shot - bearing)};
}

}  // namespace

std::vector<double> approach_ball_features(const MotionLimits& limits, const RobotMotion& r,
                                           const BallMotion& b, const Eigen::Vector2d& target) {
  double side = 1;
  const auto [dist, to, at] = approach_geometry(r, b.x_m, b.y_m, target, &side);
  const double to_ball = std::atan2(b.y_m - r.y_m, b.x_m - r.x_m);
  const double speed = std::hypot(b.vx_mps, b.vy_mps);
  const double rolling = speed > 1e-6 ? side * wrap_angle(std::atan2(b.vy_mps, b.vx_mps) - to_ball) : 0.0;
  // where the turn-then-drive model meets the rolling ball, and how the robot comes to it there
  const Interception meet = intercept_ball(limits, r, b);
  const auto [dist_meet, to_meet, at_meet] = approach_geometry(r, meet.x_m, meet.y_m, target);
  return {forward_speed(r), dist, to, at, speed, rolling, meet.time_s, dist_meet, to_meet, at_meet};
}

std::unique_ptr<TimeModel> analytic_time_model() { return std::make_unique<Analytic>(); }

Result<std::unique_ptr<TimeModel>> learned_time_model(const std::string& model_file, const std::string& robot_type) {
  auto text = models::read_text_file(model_file);
  if (!text) return text.error();
  auto tree = models::ModelTree::from_json(*text, model_file);
  if (!tree) return tree.error();
  if (tree->features() != approach_ball_feature_names()) {
    auto listed = [](const std::vector<std::string>& names) {
      std::string out;
      for (const std::string& f : names) out += (out.empty() ? "" : ", ") + f;
      return out;
    };
    return Error{"not an approachBall model: its features are (" + listed(tree->features()) +
                     "), approachBall's are (" + listed(approach_ball_feature_names()) + ")",
                 model_file};
  }
  const auto& about = tree->about();
  if (const auto action = about.find("action"); action != about.end() && action->second != "approachBall")
    return Error{"a model of " + action->second + ", not of approachBall", model_file};
  if (const auto robot = about.find("robot"); !robot_type.empty() && robot != about.end() && robot->second != robot_type)
    return Error{"a model learned for robot type '" + robot->second + "', not for '" + robot_type + "'", model_file};
  return std::unique_ptr<TimeModel>(std::make_unique<Learned>(std::move(*tree)));
}

std::string shipped_model_file(const std::string& robot_type, const std::string& action) {
  return sim::default_config_dir() + "/models/" + robot_type + "_" + action + ".json";
}

std::unique_ptr<TimeModel> distance_over_speed_time_model() { return std::make_unique<DistanceOverSpeed>(); }
std::unique_ptr<TimeModel> distance_time_model() { return std::make_unique<Distance>(); }

const std::vector<std::string>& time_model_names() {
  static const std::vector<std::string> names = {"learned", "analytic", "distance-over-speed", "distance"};
  return names;
}

namespace {

Result<std::shared_ptr<const TimeModel>> shipped_learned_model(const std::string& robot_type) {
  const std::string file = shipped_model_file(robot_type, "approachBall");
  return detail::shipped_once<TimeModel>(file, [&] { return learned_time_model(file, robot_type); });
}

}  // namespace

TeamTimeModels::TeamTimeModels() : name_("analytic"), shared_(analytic_time_model()) {}

Result<TeamTimeModels> TeamTimeModels::named(std::string_view name, const std::vector<std::string>& robot_types) {
  TeamTimeModels out;
  out.name_ = std::string(name);
  if (name == "analytic") return out;
  if (name == "distance-over-speed") {
    out.shared_ = distance_over_speed_time_model();
    return out;
  }
  if (name == "distance") {
    out.shared_ = distance_time_model();
    return out;
  }
  if (name != "learned") {
    std::string known;
    for (const std::string& n : time_model_names()) known += (known.empty() ? "" : ", ") + n;
    return Error{"no time model named '" + std::string(name) + "' (" + known + ")"};
  }
  for (const std::string& type : robot_types) {
    if (std::any_of(out.by_type_.begin(), out.by_type_.end(), [&](const auto& e) { return e.first == type; }))
      continue;
    auto model = shipped_learned_model(type);
    if (!model) return model.error();
    out.by_type_.emplace_back(type, std::move(*model));
  }
  return out;
}

double TeamTimeModels::time_to_ball(const std::string& robot_type, const MotionLimits& limits,
                                    const RobotMotion& robot, const BallMotion& ball,
                                    const Eigen::Vector2d& kick_target) const {
  for (const auto& [type, model] : by_type_)
    if (type == robot_type) return model->time_to_ball(limits, robot, ball, kick_target);
  return shared_->time_to_ball(limits, robot, ball, kick_target);
}

}  // namespace midsize::agents
