// Subgoal assertion (planning/assertion.hpp) on models whose answer is known
// by hand: straight-line legs at 1 m/s, and a failure model that lets a leg
// succeed only when it arrives from the left of its goal.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "midsize/planning/assertion.hpp"

namespace mp = midsize::planning;

namespace {

double distance(const mp::Pose& a, const mp::Pose& b) { return std::hypot(b[0] - a[0], b[1] - a[1]); }

mp::LegModels from_the_left() {
  mp::LegModels m;
  m.duration = [](const mp::Pose& a, const mp::Pose& b) -> std::optional<double> { return distance(a, b); };
  m.succeeds = [](const mp::Pose& from, const mp::Pose& to) { return from[0] < to[0] - 0.2; };
  return m;
}

const mp::Pose kGoal{0, 0, 0, 0};

TEST(Assertion, ALegPredictedToSucceedIsLeftAlone) {
  const auto a = mp::assert_subgoal(from_the_left(), {-2, 1, 0, 0}, kGoal);
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_FALSE(a->needed);
  EXPECT_FALSE(a->found);
  EXPECT_DOUBLE_EQ(a->predicted_s, std::hypot(2.0, 1.0));
  EXPECT_DOUBLE_EQ(a->direct_predicted_s, a->predicted_s);
}

// From the right the direct leg fails; the best subgoal lies just left of
// the goal's 0.2 m border, so both legs together take a little more than
// the straight line: the start to the border's nearest point and back.
TEST(Assertion, ALegPredictedToFailGetsTheQuickestSubgoalFromWhichItSucceeds) {
  const mp::Pose start{2, 0.5, 3.14, 0};
  // the bound by hand: via (-0.2, y) the legs are at least |start − via| + 0.2
  const double floor = std::hypot(2.2, 0.5) + 0.2 - 1e-9;
  for (const mp::Optimizer optimizer : {mp::Optimizer::kSampling, mp::Optimizer::kGenetic}) {
    mp::AssertionOptions o;
    o.optimizer = optimizer;
    const auto a = mp::assert_subgoal(from_the_left(), start, kGoal, o);
    ASSERT_TRUE(a) << a.error().message();
    EXPECT_TRUE(a->needed);
    ASSERT_TRUE(a->found) << mp::name(optimizer);
    EXPECT_LT(a->subgoal[0], -0.2) << "the second leg is predicted to succeed from it";
    EXPECT_GE(a->predicted_s, floor);
    EXPECT_NEAR(a->predicted_s, distance(start, a->subgoal) + distance(a->subgoal, kGoal), 1e-12);
    // the GA close to the bound; 1000 samples over the field within a few tenths of it
    EXPECT_LT(a->predicted_s, floor + (optimizer == mp::Optimizer::kGenetic ? 0.05 : 0.5)) << mp::name(optimizer);
    if (optimizer == mp::Optimizer::kSampling) {
      EXPECT_EQ(a->valid, 1000u) << "the seed's 1000 states from the region predicted to succeed";
      EXPECT_GT(a->draws, a->valid) << "and some drawn outside it";
    }
    // the same options, the same subgoal
    const auto again = mp::assert_subgoal(from_the_left(), start, kGoal, o);
    EXPECT_EQ(again->subgoal, a->subgoal);
  }
}

// The margin: the second leg must succeed from every corner of the box round
// the subgoal, so the subgoal keeps that far inside the region; the first
// leg's constraint keeps it where the first leg may go.
TEST(Assertion, AMarginKeepsTheSubgoalInsideTheRegionAndTheFirstLegsConstraintHolds) {
  const mp::Pose start{2, 0.5, 3.14, 0};
  mp::AssertionOptions o;
  o.optimizer = mp::Optimizer::kGenetic;
  o.margin = {0.3, 0.3, 0.5, 0.2};
  mp::LegModels m = from_the_left();
  m.first_leg_clear = [](const mp::Pose&, const mp::Pose& to) { return to[1] >= 1.0; };
  const auto a = mp::assert_subgoal(m, start, kGoal, o);
  ASSERT_TRUE(a) << a.error().message();
  ASSERT_TRUE(a->found);
  EXPECT_LT(a->subgoal[0], -0.2 - 0.3) << "the box's left corners succeed too";
  EXPECT_GE(a->subgoal[1], 1.0) << "the first leg's constraint";
  // by hand: via (-0.5, 1) at best
  EXPECT_GE(a->predicted_s, std::hypot(2.5, 0.5) + std::hypot(0.5, 1.0) - 1e-9);
  EXPECT_LT(a->predicted_s, std::hypot(2.5, 0.5) + std::hypot(0.5, 1.0) + 0.05);
}

TEST(Assertion, ASubgoalIsValidOnlyWithItsWholeMarginInsideTheRegion) {
  const mp::LegModels m = from_the_left();
  const std::array<double, 4> margin{0.3, 0.3, 0.5, 0.2};
  EXPECT_TRUE(mp::subgoal_valid(m, {2, 0, 0, 0}, {-0.6, 1, 0, 0}, kGoal, margin)) << "0.1 m inside, margin and all";
  EXPECT_FALSE(mp::subgoal_valid(m, {2, 0, 0, 0}, {-0.4, 1, 0, 0}, kGoal, margin)) << "its right corners cross";
  EXPECT_TRUE(mp::subgoal_valid(m, {2, 0, 0, 0}, {-0.4, 1, 0, 0}, kGoal, {0, 0, 0, 0})) << "the point alone";
}

TEST(Assertion, NothingPredictedToSucceedIsReportedNotForced) {
  mp::LegModels never = from_the_left();
  never.succeeds = [](const mp::Pose&, const mp::Pose&) { return false; };
  mp::AssertionOptions o;
  o.max_draws = 5000;
  const auto a = mp::assert_subgoal(never, {2, 0, 0, 0}, kGoal, o);
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_TRUE(a->needed);
  EXPECT_FALSE(a->found);
  EXPECT_EQ(a->draws, 5000u);
  EXPECT_EQ(a->valid, 0u);
}

TEST(Assertion, BadInputIsRefusedWithTheReason) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto refused = [](const midsize::Result<mp::Assertion>& a, const std::string& why) {
    ASSERT_FALSE(a.ok()) << why;
    EXPECT_NE(a.error().message().find(why), std::string::npos) << a.error().message();
  };
  refused(mp::assert_subgoal(from_the_left(), {nan, 0, 0, 0}, kGoal), "start pose is not finite");
  refused(mp::assert_subgoal(from_the_left(), {1, 0, 0, 0}, {0, 0, nan, 0}), "goal pose is not finite");
  mp::AssertionOptions analytic;
  analytic.optimizer = mp::Optimizer::kAnalytic;
  refused(mp::assert_subgoal(from_the_left(), {1, 0, 0, 0}, kGoal, analytic), "not affine");
  mp::AssertionOptions inverted;
  inverted.ranges[3] = {1, 0};
  refused(mp::assert_subgoal(from_the_left(), {1, 0, 0, 0}, kGoal, inverted), "free parameter 3");
  refused(mp::assert_subgoal(mp::LegModels{}, {1, 0, 0, 0}, kGoal), "duration and failure models");
  mp::AssertionOptions negative;
  negative.margin[0] = -0.1;
  refused(mp::assert_subgoal(from_the_left(), {1, 0, 0, 0}, kGoal, negative), "margin");
}

}  // namespace
