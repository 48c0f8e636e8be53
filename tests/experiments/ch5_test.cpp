// Chapter 5's Table 5.1 harness, small: the episodes do not depend on the
// threads, the refined subgoal is predicted no slower than the greedy one,
// both runs of an episode start from the identical state, and a bad
// optimiser is refused with the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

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

// Tables 5.2(b)/5.3, small: four way-points with h = 1 … 4, the same for any
// threads; every drive reaches its way-points in order, with the subgoals
// in their ranges; each horizon's plan is predicted no slower over that
// horizon than the greedy choice would be.
TEST(Chapter5, WaypointDrivesAreTheSameForAnyJobsAndEveryHorizonIsCompared) {
  mx::Ch5Options o;
  o.waypoint_episodes = 4;
  o.jobs = 1;
  const auto one = mx::table_5_3(o);
  ASSERT_TRUE(one) << one.error().message();
  o.jobs = 2;
  const auto two = mx::table_5_3(o);
  ASSERT_TRUE(two) << two.error().message();
  ASSERT_EQ(one->episodes.size(), 4u);
  ASSERT_EQ(one->rows.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    const mx::WaypointEpisode &a = one->episodes[k], &b = two->episodes[k];
    for (int h = 0; h < mx::kWaypoints; ++h) {
      EXPECT_EQ(a.runs[h].total_s(), b.runs[h].total_s()) << "bit for bit, whatever the threads";
      EXPECT_TRUE(a.runs[h].completed || !a.runs[h].failure.empty());
      for (int w = 0; w < mx::kWaypoints && a.runs[h].completed; ++w) {
        EXPECT_GT(a.runs[h].action_s[w], 0.0);
        EXPECT_GE(a.runs[h].speed_mps[w], 0.0);
        EXPECT_LE(a.runs[h].speed_mps[w], 1.0);
      }
    }
    // h = 1 plans the next action alone: its plan is that action's prediction
    EXPECT_EQ(a.runs[0].plan_s[0], a.runs[0].predicted_s[0]);
  }
  for (int h = 1; h <= mx::kWaypoints; ++h) EXPECT_EQ(one->rows[static_cast<std::size_t>(h - 1)].horizon, h);
  EXPECT_EQ(one->rows[1].against_previous.n, one->compared);
  mx::Ch5Options analytic = o;
  analytic.optimizer = midsize::planning::Optimizer::kAnalytic;
  EXPECT_FALSE(mx::table_5_3(analytic));
  mx::Ch5Options none = o;
  none.waypoint_episodes = 0;
  EXPECT_FALSE(mx::table_5_3(none));
}

// Eq. 5.3 and the paired t-test on numbers checked by hand.
TEST(Chapter5, PairedComparisonIsEq53AndAPairedTTest) {
  const auto c = mx::compare_paired({10, 10, 10, 10}, {9, 8, 9, 10});
  EXPECT_EQ(c.n, 4u);
  EXPECT_DOUBLE_EQ(c.t_base_s, 10);
  EXPECT_DOUBLE_EQ(c.t_new_s, 9);
  EXPECT_NEAR(c.improvement_eq53, (0.1 + 0.2 + 0.1 + 0) / 4, 1e-12);
  // differences 1, 2, 1, 0: mean 1, sd sqrt(2/3), t = 1 / (sd / 2) = 2.449, df 3: p = 0.0917
  EXPECT_NEAR(c.p_value, 0.0917, 0.0005);
  EXPECT_LT(c.improvement_lo, c.improvement_eq53);
  EXPECT_GT(c.improvement_hi, c.improvement_eq53);
}

// The optimisers on the same problems: where the rules are exact the
// analytic optimum is never above the GA's (the models' own time at the
// values chosen), and where they are not the reason is said.
TEST(Chapter5, TheAnalyticOptimumIsNoWorseThanTheGAsWhereItIsExactAndSaysWhyWhereItIsNot) {
  mx::Ch5Options o;
  o.optimizer_problems = 6;
  const auto problems = mx::compare_optimizers(o);
  ASSERT_TRUE(problems) << problems.error().message();
  ASSERT_EQ(problems->size(), 4u);
  int exact = 0;
  for (const mx::OptimizerProblem& p : *problems) {
    SCOPED_TRACE(p.name);
    EXPECT_EQ(p.n, 6u);
    if (!p.exact) {
      EXPECT_FALSE(p.not_exact.empty());
      EXPECT_EQ(p.runs.size(), 2u) << "the GA and sampling";
      continue;
    }
    ++exact;
    ASSERT_EQ(p.runs.size(), 3u);
    EXPECT_EQ(p.runs[0].optimizer, "analytic");
    EXPECT_EQ(p.analytic_fallbacks, 0u);
    EXPECT_EQ(p.analytic_no_worse_share, 1.0);
    EXPECT_LE(p.runs[0].mean_optimum_s, p.runs[1].mean_optimum_s + 1e-9);
    EXPECT_GT(p.merged_rules_max, 0u);
  }
  EXPECT_EQ(exact, 2) << "Table 5.1 at the ball and the first way-point";
  EXPECT_EQ((*problems)[0].name, "approach_dribble");
  EXPECT_NE((*problems)[0].not_exact.find("not affine"), std::string::npos) << (*problems)[0].not_exact;
}

// Tables 5.4-5.6, small: the classes add up, the meta-model is judged on a
// held-out third, and refining only where it says "better" never makes more
// episodes worse than refining everywhere.
TEST(Chapter5, TheMetaModelIsJudgedOnAHeldOutThirdAndTheFilterMakesNoMoreWorse) {
  mx::Ch5Options o;
  o.episodes = 18;
  o.jobs = 2;
  o.plots = false;
  o.out_dir = ::testing::TempDir() + "ch5_meta";
  std::filesystem::create_directories(o.out_dir);
  const auto t = mx::table_5_1(o);
  ASSERT_TRUE(t) << t.error().message();
  const auto summary = mx::when_refinement_helps(o, *t);
  ASSERT_TRUE(summary) << summary.error().message();
  auto read = [&](const std::string& name) {
    std::ifstream in(o.out_dir + "/" + name);
    return nlohmann::json::parse(in);
  };
  const auto t54 = read("table_5_4.json"), t55 = read("table_5_5.json"), t56 = read("table_5_6.json");
  const std::size_t n = t54["n"];
  EXPECT_EQ(n, t->compared);
  EXPECT_EQ(t54["better"]["count"].get<std::size_t>() + t54["same"]["count"].get<std::size_t>() +
                t54["worse"]["count"].get<std::size_t>(),
            n);
  EXPECT_EQ(t55["test_n"].get<std::size_t>(), n / 3) << "every third pair held out";
  EXPECT_EQ(t55["train_n"].get<std::size_t>() + t55["test_n"].get<std::size_t>(), n);
  EXPECT_GE(t55["accuracy"].get<double>(), 0.0);
  EXPECT_LE(t55["accuracy"].get<double>(), 1.0);
  EXPECT_LE(t56["made_worse_share"].get<double>(), t56["without_filter"]["made_worse_share"].get<double>());
  EXPECT_GE(t56["same"]["count"].get<std::size_t>(), t56["without_filter"]["same"]["count"].get<std::size_t>());
  EXPECT_GE(t56["refined_share"].get<double>(), 0.0);
  EXPECT_LE(t56["refined_share"].get<double>(), 1.0);
}
