// Chapter 5's Table 5.1 harness, small: the episodes do not depend on the
// threads, the refined subgoal is predicted no slower than the greedy one,
// both runs of an episode start from the identical state, and a bad
// optimiser is refused with the reason.
#include <gtest/gtest.h>

#include "midsize/experiments/ch5.hpp"

namespace mx = midsize::experiments;

TEST(Chapter5, Table51EpisodesAreTheSameForAnyJobsAndRefinementIsPredictedNoSlower) {
  mx::Ch5Options o;
  o.episodes = 8;
  o.jobs = 1;
  const auto one = mx::table_5_1(o);
  ASSERT_TRUE(one) << one.error().message();
  o.jobs = 2;
  const auto two = mx::table_5_1(o);
  ASSERT_TRUE(two) << two.error().message();
  ASSERT_EQ(one->episodes.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) {
    const mx::Ch5Episode &a = one->episodes[k], &b = two->episodes[k];
    SCOPED_TRACE(k);
    EXPECT_EQ(a.index, k);
    EXPECT_EQ(a.ball_x_m, b.ball_x_m);
    EXPECT_EQ(a.refined.heading_rad, b.refined.heading_rad) << "bit for bit, whatever the threads";
    EXPECT_EQ(a.refined.total_s(), b.refined.total_s());
    EXPECT_EQ(a.greedy.failure, b.greedy.failure);
    // h = 2 minimises the sum the greedy choice is judged by too
    EXPECT_LE(a.refined.predicted_s, a.greedy.predicted_s + 0.02);
    EXPECT_GE(a.refined.speed_mps, 0.0);
    EXPECT_LE(a.refined.speed_mps, 0.3);
    EXPECT_TRUE(a.greedy.completed || !a.greedy.failure.empty()) << "a run that did not complete says why";
  }
  // identical start and noise: a subgoal chosen alike runs alike
  mx::Ch5Options same = o;
  same.episodes = 1;
  const auto again = mx::table_5_1(same);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->episodes[0].greedy.approach_s, one->episodes[0].greedy.approach_s);

  mx::Ch5Options analytic = o;
  analytic.optimizer = midsize::planning::Optimizer::kAnalytic;
  const auto refused = mx::table_5_1(analytic);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message().find("not affine in the heading"), std::string::npos) << refused.error().message();
  mx::Ch5Options none = o;
  none.episodes = 0;
  EXPECT_FALSE(mx::table_5_1(none));
}
