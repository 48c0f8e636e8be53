// The bots' time models: the analytic one and the learned approachBall
// models shipped in config/models/, behind one interface.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "midsize/agents/action_models.hpp"

namespace midsize::agents {
namespace {

MotionLimits agilo_limits() {
  MotionLimits m;
  m.max_speed_mps = 1.6;
  m.max_accel_mps2 = 1.2;
  m.max_omega_radps = 3.0;
  m.max_alpha_radps2 = 6.0;
  m.response_lag_s = 0.12;
  m.reach_m = 0.335;
  return m;
}

TEST(ActionModels, TheShippedApproachModelsLoadAndPredict) {
  for (const char* type : {"agilo", "sparrow"}) {
    auto model = learned_time_model(shipped_model_file(type, "approachBall"));
    ASSERT_TRUE(model.ok()) << model.error().message();
    EXPECT_EQ((*model)->name(), "learned");
    const RobotMotion robot{0, 0, 0, 0, 0};
    // a ball 3 m ahead takes longer than one 1 m ahead, and both take a while
    const double near = (*model)->time_to_ball(agilo_limits(), robot, {1, 0, 0, 0}, {5.2, 0});
    const double far = (*model)->time_to_ball(agilo_limits(), robot, {3, 0, 0, 0}, {5.2, 0});
    EXPECT_GT(near, 0.0) << type;
    EXPECT_GT(far, near) << type;
    EXPECT_LT(far, 20.0) << type;
  }
  EXPECT_EQ(analytic_time_model()->name(), "analytic");
}

TEST(ActionModels, AModelOfAnotherActionIsRefusedWithItsFeatures) {
  auto model = learned_time_model(shipped_model_file("agilo", "goToPose"));
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message().find("agilo_goToPose.json"), std::string::npos);
  EXPECT_NE(model.error().message().find("not an approachBall model: its features are (v, dist, angle_to, angle_at, v_g, delta_angle)"),
            std::string::npos)
      << model.error().message();
  auto missing = learned_time_model("/nonexistent/model.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("No such file"), std::string::npos) << missing.error().message();
}

TEST(ActionModels, FeaturesAreSignedByTheSideOfTheBall) {
  const RobotMotion robot{0, 0, 0, 1.0, 0};
  const auto left = approach_ball_features(agilo_limits(), robot, {1, 1, 0, -0.5, 0.34}, {5, 0});
  const auto right = approach_ball_features(agilo_limits(), robot, {1, -1, 0, 0.5, 0.34}, {5, 0});
  ASSERT_EQ(left.size(), approach_ball_feature_names().size());
  for (std::size_t k = 0; k < left.size(); ++k) EXPECT_NEAR(left[k], right[k], 1e-12) << k;  // mirror images
  EXPECT_DOUBLE_EQ(left[0], 1.0);
  EXPECT_NEAR(left[1], std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(left[4], 0.5, 1e-12);
  // where the turn-then-drive model meets the ball: its time and that point
  const Interception meet = intercept_ball(agilo_limits(), robot, {1, 1, 0, -0.5, 0.34});
  EXPECT_DOUBLE_EQ(left[6], meet.time_s);
  EXPECT_NEAR(left[7], std::hypot(meet.x_m, meet.y_m), 1e-12);
  EXPECT_LT(meet.y_m, 1.0);  // the ball rolls towards the robot's line
}

}  // namespace
}  // namespace midsize::agents

namespace ag = midsize::agents;

// The coordination's utilities by name (`--time-model`): the learned one per
// robot type from the shipped models, the naive ones the seed compared with.
TEST(TeamTimeModels, EveryNameGivesAUtilityAndAnUnknownOneIsRefused) {
  const ag::MotionLimits limits;
  const ag::RobotMotion robot{0.0, 0.0, 0.0, 0.0, 0.0};
  const ag::BallMotion ball{3.0, 4.0, 0.0, 0.0, 0.3};
  const Eigen::Vector2d goal(9.0, 0.0);
  for (const std::string& name : ag::time_model_names()) {
    auto models = ag::TeamTimeModels::named(name, {"agilo", "sparrow", "agilo"});
    ASSERT_TRUE(models) << name << ": " << models.error().message();
    EXPECT_EQ(models->name(), name);
    for (const char* type : {"agilo", "sparrow"}) {
      const double t = models->time_to_ball(type, limits, robot, ball, goal);
      EXPECT_TRUE(std::isfinite(t) && t > 0) << name << " " << type << ": " << t;
    }
  }
  auto distance = ag::TeamTimeModels::named("distance", {"agilo"});
  EXPECT_DOUBLE_EQ(distance->time_to_ball("agilo", limits, robot, ball, goal), 5.0);
  auto over_speed = ag::TeamTimeModels::named("distance-over-speed", {"agilo"});
  EXPECT_DOUBLE_EQ(over_speed->time_to_ball("agilo", limits, robot, ball, goal),
                   (5.0 - limits.reach_m) / limits.max_speed_mps);
  // the learned models differ by type, as the shipped trees do
  auto learned = ag::TeamTimeModels::named("learned", {"agilo", "sparrow"});
  EXPECT_NE(learned->time_to_ball("agilo", limits, robot, ball, goal),
            learned->time_to_ball("sparrow", limits, robot, ball, goal));
  const ag::TeamTimeModels analytic;  // the default
  EXPECT_DOUBLE_EQ(analytic.time_to_ball("agilo", limits, robot, ball, goal),
                   ag::time_to_ball(limits, robot, ball));
  auto unknown = ag::TeamTimeModels::named("oracle", {"agilo"});
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message().find("no time model named 'oracle' (learned, analytic, distance-over-speed, distance)"),
            std::string::npos) << unknown.error().message();
  auto no_model = ag::TeamTimeModels::named("learned", {"hovercraft"});
  ASSERT_FALSE(no_model);
  EXPECT_NE(no_model.error().message().find("hovercraft_approachBall.json"), std::string::npos)
      << no_model.error().message();
}
