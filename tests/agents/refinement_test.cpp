// The refined and the asserted approach (agents/refinement.hpp,
// assertion.hpp). Refined: the shipped models load and
// are checked, the planner chooses no worse than the fixed subgoal by its
// own prediction, reuses its plan until something changes, repeats itself,
// and falls back on the fixed subgoal when nothing valid is found.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>

#include "midsize/agents/agilo.hpp"
#include "midsize/agents/assertion.hpp"
#include "midsize/agents/refinement.hpp"
#include "midsize/sim/match_loader.hpp"

namespace midsize::agents {
namespace {

constexpr double kPi = std::numbers::pi;

std::shared_ptr<const ApproachModels> shipped() {
  auto models = ApproachModels::shipped("agilo");
  EXPECT_TRUE(models.ok()) << models.error().message();
  return models.ok() ? *models : nullptr;
}

/// The seed's situation of Fig. 5.8: robot (0, 1) facing +x, ball (3, 1), destination (1, 3).
ApproachProblem fig_5_8() {
  ApproachProblem p;
  p.robot = {0, 1, 0, 0, 0};
  p.ball = {3, 1};
  p.destination = {1, 3};
  p.stand_off_m = 0.335;
  p.max_speed_at_ball_mps = 0.3;
  return p;
}

TEST(RefinedApproach, TheShippedModelsLoadAndAreSharedWithinTheProcess) {
  auto a = ApproachModels::shipped("agilo");
  auto b = ApproachModels::shipped("agilo");
  ASSERT_TRUE(a.ok()) << a.error().message();
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->get(), b->get());
  // the Sparrow has no dribbleBall model: refused, naming the file
  auto sparrow = ApproachModels::shipped("sparrow");
  ASSERT_FALSE(sparrow.ok());
  EXPECT_NE(sparrow.error().message().find("sparrow_goToPose.json"), std::string::npos)
      << sparrow.error().message();
}

TEST(RefinedApproach, AModelOfAnotherActionOrFeaturesIsRefusedWithTheFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "midsize_refinement_models";
  std::filesystem::create_directories(dir);
  const std::string models = sim::default_config_dir() + "/models/";
  // the approachBall tree where goToPose's should be: other features
  std::filesystem::copy_file(models + "agilo_approachBall.json", dir / "agilo_goToPose.json",
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(models + "agilo_dribbleBall.json", dir / "agilo_dribbleBall.json",
                             std::filesystem::copy_options::overwrite_existing);
  auto wrong = ApproachModels::load(dir.string(), "agilo");
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message().find("not a goToPose model"), std::string::npos) << wrong.error().message();
  EXPECT_NE(wrong.error().message().find("agilo_goToPose.json"), std::string::npos);
  // the AGILO's models asked for as another type's
  std::filesystem::copy_file(models + "agilo_goToPose.json", dir / "other_goToPose.json",
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(models + "agilo_dribbleBall.json", dir / "other_dribbleBall.json",
                             std::filesystem::copy_options::overwrite_existing);
  auto other = ApproachModels::load(dir.string(), "other");
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message().find("learned for robot type 'agilo', not for 'other'"), std::string::npos)
      << other.error().message();
  std::filesystem::remove_all(dir);
}

TEST(RefinedApproach, TheSequenceIsTheApproachThenTheDribbleWithHeadingAndSpeedFree) {
  const auto models = shipped();
  ASSERT_TRUE(models);
  const ApproachProblem p = fig_5_8();
  const planning::Sequence q = approach_then_dribble(*models, p);
  EXPECT_FALSE(planning::sequence_problem(q)) << *planning::sequence_problem(q);
  ASSERT_EQ(q.steps.size(), 2u);
  EXPECT_TRUE(q.free.at(kHeadingAtBallId).periodic);
  EXPECT_DOUBLE_EQ(q.free.at(kSpeedAtBallId).hi, 0.3);
  // the approach's goal lies a stand-off behind the ball along the heading
  const Eigen::Vector2d at = approach_point(p, kPi / 2);
  EXPECT_NEAR(at.x(), 3.0, 1e-12);
  EXPECT_NEAR(at.y(), 1.0 - 0.335, 1e-12);
  // arriving facing the destination (up and left) is predicted quicker than
  // arriving facing away from it: the dribble's turn counts
  const auto toward = planning::predicted_time(q, 2, {{1, std::atan2(2.0, -2.0)}, {2, 0.2}});
  const auto away = planning::predicted_time(q, 2, {{1, std::atan2(-2.0, 2.0)}, {2, 0.2}});
  ASSERT_TRUE(toward && away);
  EXPECT_LT(*toward, *away);
}

TEST(RefinedApproach, ThePlanIsNoWorseThanTheFixedSubgoalAndIsReusedUntilSomethingChanges) {
  const auto models = shipped();
  ASSERT_TRUE(models);
  ApproachPlanner planner(models, 7);
  const ApproachProblem p = fig_5_8();
  const double shoot = std::atan2(2.0, -2.0) + 0.9;  // a fixed heading the dribble does not like
  const ApproachChoice first = planner.choose(10.0, p, shoot, 0.3);
  EXPECT_EQ(planner.counters().plans, 1u);
  EXPECT_LE(first.predicted_s, first.fixed_predicted_s + 1e-12);
  EXPECT_TRUE(first.refined);  // the GA finds better than that heading in the seed's own situation
  EXPECT_GE(first.speed_mps, 0.0);
  EXPECT_LE(first.speed_mps, 0.3);
  // 0.2 s later, the ball where it was: the plan, not a new one
  const ApproachChoice again = planner.choose(10.2, p, shoot, 0.3);
  EXPECT_EQ(planner.counters().plans, 1u);
  EXPECT_EQ(planner.counters().reused, 1u);
  EXPECT_EQ(again.heading_rad, first.heading_rad);
  // the ball moved: a new plan
  ApproachProblem moved = p;
  moved.ball.x() += 0.5;
  planner.choose(10.3, moved, shoot, 0.3);
  EXPECT_EQ(planner.counters().plans, 2u);
  // half a second on: a new plan, though nothing moved
  planner.choose(10.8, moved, shoot, 0.3);
  EXPECT_EQ(planner.counters().plans, 3u);
  EXPECT_EQ(planner.counters().fallbacks, 0u);
  // forgotten (the approach ended): the next choice plans afresh
  planner.forget();
  planner.choose(10.9, moved, shoot, 0.3);
  EXPECT_EQ(planner.counters().plans, 4u);
}

TEST(RefinedApproach, TwoPlannersWithOneSeedChooseTheSame) {
  const auto models = shipped();
  ASSERT_TRUE(models);
  ApproachPlanner a(models, 11), b(models, 11);
  const ApproachProblem p = fig_5_8();
  for (double t : {0.0, 0.5, 1.0}) {
    const ApproachChoice x = a.choose(t, p, 0.0, 0.3), y = b.choose(t, p, 0.0, 0.3);
    EXPECT_EQ(x.heading_rad, y.heading_rad);
    EXPECT_EQ(x.speed_mps, y.speed_mps);
    EXPECT_EQ(x.predicted_s, y.predicted_s);
  }
}

TEST(RefinedApproach, NothingValidFallsBackOnTheFixedSubgoalAndCountsIt) {
  const auto models = shipped();
  ASSERT_TRUE(models);
  ApproachPlanner planner(models, 3);
  ApproachProblem p = fig_5_8();
  // a belief gone bad: no candidate has a finite predicted time
  p.robot.x_m = std::numeric_limits<double>::quiet_NaN();
  const ApproachChoice c = planner.choose(0.0, p, 1.25, 0.3);
  EXPECT_FALSE(c.refined);
  EXPECT_EQ(c.heading_rad, 1.25);
  EXPECT_EQ(c.speed_mps, 0.3);
  EXPECT_EQ(planner.counters().fallbacks, 1u);
}

TEST(RefinedApproach, TheDribbleGoesTowardsTheShotUntilInRange) {
  using agilo::dribble_destination;
  // far from the goal: to 6 m off it
  const Eigen::Vector2d far = dribble_destination({-4, 0}, {5, 0});
  EXPECT_NEAR(far.x(), -1.0, 1e-12);
  EXPECT_NEAR(far.y(), 0.0, 1e-12);
  // in range: a metre towards it
  const Eigen::Vector2d near = dribble_destination({2, 1}, {5, 1});
  EXPECT_NEAR(near.x(), 3.0, 1e-12);
  // closer than a metre: the target itself
  const Eigen::Vector2d at = dribble_destination({4.5, 0}, {5, 0});
  EXPECT_NEAR(at.x(), 5.0, 1e-12);
}

}  // namespace
}  // namespace midsize::agents


// The asserted approach (agents/assertion.hpp): the shipped collision models
// load; an approach from beyond the ball is predicted to bump it and gets a
// subgoal, judged once and driven until the first leg has reached it.
namespace midsize::agents {
namespace {

TEST(AssertedApproach, TheShippedCollisionModelsLoadAndAnotherTypesAreRefused) {
  auto a = CollisionModels::shipped("agilo");
  ASSERT_TRUE(a.ok()) << a.error().message();
  auto again = CollisionModels::shipped("agilo");
  EXPECT_EQ(a->get(), again->get());
  auto sparrow = CollisionModels::shipped("sparrow");
  ASSERT_FALSE(sparrow.ok());
  EXPECT_NE(sparrow.error().message().find("sparrow_goToPose.json"), std::string::npos) << sparrow.error().message();
}

TEST(AssertedApproach, TheFirstLegsClearanceIsTheDistanceFromTheBallToTheLine) {
  const auto clear = clear_of({1, 0}, 0.45);
  EXPECT_FALSE(clear({0, 0, 0, 0}, {2, 0, 0, 0})) << "straight through the ball";
  EXPECT_FALSE(clear({0, 0.4, 0, 0}, {2, 0.4, 0, 0})) << "0.4 m past it";
  EXPECT_TRUE(clear({0, 0.5, 0, 0}, {2, 0.5, 0, 0})) << "0.5 m past it";
  EXPECT_TRUE(clear({-2, 0, 0, 0}, {0.5, 0, 0, 0})) << "stopping 0.5 m short of it";
}

TEST(AssertedApproach, AnApproachFromBeyondTheBallGetsASubgoalJudgedOnceAndDrivenToItsEnd) {
  auto models = CollisionModels::shipped("agilo");
  ASSERT_TRUE(models.ok()) << models.error().message();
  ApproachAsserter asserter(*models, 5);
  const planning::Pose goal{0, 0, 0, 0};  // facing +x, the ball ahead of it
  const Eigen::Vector2d ball{0.435, 0};
  const RobotMotion beyond{2.0, 0.2, std::numbers::pi, 0, 0};
  const auto via = asserter.subgoal(beyond, goal, ball);
  ASSERT_TRUE(via) << "predicted to bump the ball: a subgoal";
  EXPECT_TRUE(asserter.predicted_fail());
  EXPECT_EQ(asserter.counters().plans, 1u);
  EXPECT_EQ(asserter.counters().asserted, 1u);
  // a cycle later, the goal where it was: the same subgoal, not a new plan
  const auto next = asserter.subgoal({1.95, 0.2, std::numbers::pi, -0.5, 0}, goal, ball);
  ASSERT_TRUE(next);
  EXPECT_EQ(*next, *via);
  EXPECT_EQ(asserter.counters().plans, 1u);
  // at the subgoal: the first leg is done, drive for the goal
  const RobotMotion there{(*via)[0], (*via)[1], (*via)[2], 0, 0};
  EXPECT_FALSE(asserter.subgoal(there, goal, ball));
  // the goal moved: judged again
  asserter.subgoal(beyond, {0, 1, 0, 0}, {0.435, 1});
  EXPECT_EQ(asserter.counters().plans, 2u);
  // from behind, slowly: no bump predicted, no subgoal
  ApproachAsserter fresh(*models, 5);
  EXPECT_FALSE(fresh.subgoal({-2.0, 0, 0, 0, 0}, {0, 0, 0, 0}, ball));
  EXPECT_FALSE(fresh.predicted_fail());
  EXPECT_EQ(fresh.counters().asserted, 0u);
}

}  // namespace
}  // namespace midsize::agents
