#pragma once
/// Action models (the seed's Ch. 4, docs/learning.md): the features each
/// action's model is learned on, and the time models the bots predict with
/// — the hand-written analytic one, or one learned from episodes (a model
/// tree in config/models/, written by `midsize-learn reproduce ch4`).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/agents/time_model.hpp"
#include "midsize/models/model_tree.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::agents {

/// Table 4.1's goToPose features: v, dist, angle_to (unsigned), angle_at
/// (signed by the side the goal lies on), v_g, delta_angle.
std::vector<std::string> go_to_pose_feature_names();
std::vector<double> go_to_pose_features(const RobotMotion& robot, double x_m, double y_m,
                                        double theta_rad, double v_mps);
/// The Sparrow's goToPosition: v, dist, angle_to.
std::vector<std::string> go_to_position_feature_names();
std::vector<double> go_to_position_features(const RobotMotion& robot, double x_m, double y_m);
/// approachBall (midsize's): v; dist and angle_to of the ball; angle_at of
/// the kick direction at the ball; the ball's speed and its rolling
/// direction against the robot's bearing — angles signed by the ball's side;
/// then where the turn-then-drive model meets the rolling ball (`limits`,
/// the ball's deceleration): its time t_meet, and dist, angle_to and
/// angle_at of that point, signed by its side.
std::vector<std::string> approach_ball_feature_names();
std::vector<double> approach_ball_features(const MotionLimits& limits, const RobotMotion& robot,
                                           const BallMotion& ball, const Eigen::Vector2d& kick_target);

/// The time for a robot to have the ball at its handler.
class TimeModel {
 public:
  virtual ~TimeModel() = default;
  virtual std::string_view name() const = 0;
  virtual double time_to_ball(const MotionLimits& limits, const RobotMotion& robot,
                              const BallMotion& ball, const Eigen::Vector2d& kick_target) const = 0;
};

/// Turn, then drive (time_model.hpp): what the bots use today.
std::unique_ptr<TimeModel> analytic_time_model();
/// A learned approachBall model tree. Refused, with the file and the reason,
/// when it is not a model tree, its features are not approachBall's, or
/// (with `robot_type`) it says it was learned for another robot type or
/// action (its "about": robot, action; Chapter 4 writes them).
Result<std::unique_ptr<TimeModel>> learned_time_model(const std::string& model_file,
                                                      const std::string& robot_type = {});
/// Where the shipped model of an action for a robot type lies:
/// <config>/models/<type>_<action>.json.
std::string shipped_model_file(const std::string& robot_type, const std::string& action);

/// The seed's naive utilities (Table 7.1's "distance" row): the distance to
/// the ball over the top speed, in seconds, and the raw distance, in metres
/// (comparable between robots, not with a time).
std::unique_ptr<TimeModel> distance_over_speed_time_model();
std::unique_ptr<TimeModel> distance_time_model();

/// The names `--time-model` takes: learned, analytic, distance-over-speed, distance.
const std::vector<std::string>& time_model_names();

/// One time model per robot type of a team, by name: "learned" loads each
/// type's shipped approachBall model (config/models/<type>_approachBall.json),
/// the others are the same for every type. Refused, naming the name or the
/// model file and why, before anything plays.
class TeamTimeModels {
 public:
  TeamTimeModels();  // analytic for every type
  static Result<TeamTimeModels> named(std::string_view name, const std::vector<std::string>& robot_types);
  std::string_view name() const { return name_; }
  double time_to_ball(const std::string& robot_type, const MotionLimits& limits, const RobotMotion& robot,
                      const BallMotion& ball, const Eigen::Vector2d& kick_target) const;

 private:
  std::string name_;
  std::shared_ptr<const TimeModel> shared_;  // every type's, unless it has its own
  std::vector<std::pair<std::string, std::shared_ptr<const TimeModel>>> by_type_;
};

}  // namespace midsize::agents
