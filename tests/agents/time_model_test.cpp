#include "midsize/agents/time_model.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace ma = midsize::agents;

TEST(TimeModel, TurningAndDistanceCost) {
  ma::MotionLimits l;
  l.reach_m = 0.0;
  const ma::RobotMotion facing{0, 0, 0, 0, 0};
  const ma::RobotMotion away{0, 0, std::numbers::pi, 0, 0};
  const double ahead = ma::time_to_point(l, facing, 4, 0);
  // 2 m/s², 2 m/s: 1 s and 1 m to top speed, then 3 m in 1.5 s
  EXPECT_NEAR(ahead, 2.5, 1e-9);
  EXPECT_GT(ma::time_to_point(l, away, 4, 0), ahead + 0.5) << "a half turn first";
  EXPECT_EQ(ma::time_to_point(l, facing, 0, 0), 0.0);
}

TEST(TimeModel, ARollingBallIsMetOnItsPath) {
  ma::MotionLimits l;
  const ma::RobotMotion r{0, 0, 0, 0, 0};
  const ma::BallMotion towards{3, 0, -1.0, 0};
  const ma::BallMotion still{3, 0, 0, 0};
  EXPECT_LT(ma::time_to_ball(l, r, towards), ma::time_to_ball(l, r, still));
  EXPECT_NEAR(ma::naive_time_to_ball(l, r, still), (3 - l.reach_m) / l.max_speed_mps, 1e-9);
}

TEST(Coordination, TheFastestGoesAndTiesGoToTheHigherNumber) {
  EXPECT_EQ(ma::choose_interceptor({{2, 1.0}, {3, 2.0}, {4, 0.5}}), 4u);
  EXPECT_EQ(ma::choose_interceptor({{2, 1.0}, {3, 1.1}}), 3u) << "within the margin";
  EXPECT_EQ(ma::choose_interceptor({{2, 1.0}, {3, 1.2}}), 2u);
  EXPECT_EQ(ma::choose_interceptor({}), 0u);
}
