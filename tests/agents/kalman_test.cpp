#include "midsize/agents/kalman.hpp"

#include <gtest/gtest.h>

#include <random>

TEST(PointFilter, ARollingBallsPositionAndVelocityAreFoundFromNoisyFixes) {
  midsize::agents::PointFilter f(0.5);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int k = 0; k <= 100; ++k) {  // 5 s at 20 Hz, ball at 1.5 m/s along x
    const double t = 0.05 * k;
    f.observe(t, {1.5 * t + noise(rng), -1.0 + noise(rng)}, 0.1);
  }
  EXPECT_NEAR(f.position().x(), 7.5, 0.1);
  EXPECT_NEAR(f.position().y(), -1.0, 0.1);
  EXPECT_NEAR(f.velocity().x(), 1.5, 0.15);
  EXPECT_NEAR(f.velocity().y(), 0.0, 0.15);
  EXPECT_LT(f.position_covariance()(0, 0), 0.1 * 0.1) << "better than one fix";
  const double before = f.position_covariance()(0, 0);
  f.predict(6.0);  // a second unseen: the estimate moves on and grows uncertain
  EXPECT_NEAR(f.position().x(), 9.0, 0.2);
  EXPECT_GT(f.position_covariance()(0, 0), before);
}
