// Chapter 6's Table 6.1 harness, small: a direct approach that must bump the
// ball and whose asserted subgoal must not; the episodes do not depend on
// the threads; the table's counts add up; bad options are refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "midsize/experiments/ch6.hpp"

namespace mx = midsize::experiments;
namespace mp = midsize::planning;

// The robot stands 2 m straight ahead of the goal pose, beyond the ball,
// facing it: goToPose, blind to the ball, drives through the ball to turn
// round at its goal. Through a subgoal to the side it gets there clean.
TEST(Chapter6, ADirectApproachFromBeyondTheBallBumpsItAndTheAssertedOneDoesNot) {
  mx::Ch6Options o;
  const mp::Pose goal{0, 0, 0, 0};  // facing +x, the ball 0.43 m ahead of it
  const mp::Pose start{2.0, 0.2, std::numbers::pi, 0};
  const auto e = mx::ch6_episode(o, start, goal);
  ASSERT_TRUE(e) << e.error().message();
  EXPECT_TRUE(e->predicted_fail) << "the collision tree sees it coming";
  EXPECT_TRUE(e->direct.collided) << "and the direct approach bumps the ball";
  ASSERT_TRUE(e->with.asserted);
  EXPECT_FALSE(e->with.collided) << "the asserted approach does not";
  EXPECT_TRUE(e->with.reached);
  // the subgoal keeps away from the ball (0.435 m ahead of the goal pose)
  EXPECT_GT(std::hypot(e->with.subgoal[0] - 0.435, e->with.subgoal[1]), 0.5);
  EXPECT_GT(e->with.predicted_s, e->direct.predicted_s) << "the detour is predicted to cost time";
}

TEST(Chapter6, Table61IsTheSameForAnyJobsAndItsCountsAddUp) {
  mx::Ch6Options o;
  o.episodes = 40;
  o.jobs = 1;
  const auto one = mx::table_6_1(o);
  ASSERT_TRUE(one) << one.error().message();
  o.jobs = 2;
  const auto two = mx::table_6_1(o);
  ASSERT_TRUE(two) << two.error().message();
  ASSERT_EQ(one->episodes.size(), 40u);
  for (std::size_t k = 0; k < 40; ++k) {
    const mx::Ch6Episode &a = one->episodes[k], &b = two->episodes[k];
    SCOPED_TRACE(k);
    EXPECT_EQ(a.goal, b.goal);
    EXPECT_EQ(a.with.subgoal, b.with.subgoal) << "bit for bit, whatever the threads";
    EXPECT_EQ(a.with.duration_s, b.with.duration_s);
    EXPECT_EQ(a.direct.collided, b.direct.collided);
    // no assertion where success is predicted: the very same run
    if (!a.predicted_fail) {
      EXPECT_FALSE(a.with.asserted);
    }
    if (a.with.asserted) {
      EXPECT_TRUE(a.predicted_fail);
    }
  }
  const mx::Table61& t = *one;
  auto sum = [](const mx::Confusion& c) { return c.fail_fail + c.fail_success + c.success_fail + c.success_success; };
  EXPECT_EQ(sum(t.without), t.n);
  EXPECT_EQ(sum(t.with), t.n);
  EXPECT_EQ(t.without.success_fail, t.with.success_fail) << "the predicted-Success row is not touched";
  EXPECT_EQ(t.without.success_success, t.with.success_success);
  EXPECT_GT(t.without.fail_fail, 0u) << "some direct approaches bump the ball";
  EXPECT_LT(t.with.fail_fail, t.without.fail_fail) << "assertion turns some of them into successes";
}

TEST(Chapter6, BadOptionsAreRefusedWithTheReason) {
  mx::Ch6Options o;
  o.episodes = 0;
  const auto none = mx::table_6_1(o);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message().find("--episodes"), std::string::npos);
  o.episodes = 5;
  o.optimizer = mp::Optimizer::kAnalytic;
  const auto analytic = mx::table_6_1(o);
  ASSERT_FALSE(analytic);
  EXPECT_NE(analytic.error().message().find("not exact"), std::string::npos) << analytic.error().message();
  o.optimizer = mp::Optimizer::kSampling;
  o.config_dir = "/nonexistent";
  const auto missing = mx::table_6_1(o);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("/nonexistent"), std::string::npos) << missing.error().message();
}

TEST(Chapter6, ASmallRunWritesTheTableAndThePictures) {
  mx::Ch6Options o;
  o.episodes = 60;
  o.jobs = 2;
  o.out_dir = (std::filesystem::temp_directory_path() / ("midsize-ch6-" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(o.out_dir);
  const auto summary = mx::reproduce_ch6(o);
  ASSERT_TRUE(summary) << summary.error().message();
  EXPECT_NE(summary->find("Table 6.1"), std::string::npos) << *summary;
  for (const char* f : {"table_6_1.json", "episodes_6_1.csv", "run.json", "fig_6_5.png", "fig_6_6.png",
                        "fig_6_6_subgoals.png", "fig_6_5.csv", "fig_6_6_subgoals.csv"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.out_dir) / f)) << f;
  std::ifstream in(std::filesystem::path(o.out_dir) / "table_6_1.json");
  const auto table = nlohmann::json::parse(in);
  for (const char* k : {"success_rate", "residual_collision_rate"}) {
    const double v = table["with"][k].get<double>();
    EXPECT_GE(v, 0.0) << k;
    EXPECT_LE(v, 1.0) << k;
  }
  EXPECT_GE(table["with"]["success_rate"].get<double>(), table["without"]["success_rate"].get<double>());
  EXPECT_EQ(table["optimizer"], "sampling");
  EXPECT_EQ(table["seed"]["with_success_rate"].get<double>(), 0.97);
  std::filesystem::remove_all(o.out_dir);
}
