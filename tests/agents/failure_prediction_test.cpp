// The seed's Q5: a C4.5 tree over a robot's predicted times says when
// implicit coordination may fail, and the robot then falls back on the
// locker-room agreement (the higher number of the two best goes).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "agent_fixtures.hpp"
#include "midsize/agents/failure_prediction.hpp"
#include "midsize/agents/team.hpp"
#include "midsize/models/decision_tree.hpp"

namespace ag = midsize::agents;
namespace mm = midsize::models;
namespace v1 = midsize::v1;

namespace {

// A tree learned (by the real C4.5 learner) from examples in which a gap
// under 0.4 s between the two best times failed and a wider one succeeded.
mm::DecisionTree gap_tree() {
  mm::Dataset d;
  d.features = ag::FailurePredictor::feature_names();
  d.target = "outcome";
  d.classes = ag::FailurePredictor::class_names();
  for (int i = 0; i < 200; ++i) {
    const double gap = 0.01 * i, best = 1.0 + 0.013 * (i % 17);
    const double row[] = {gap, best, gap + 0.5, static_cast<double>(i % 3)};
    d.add(row, gap < 0.4 ? 0.0 : 1.0);
  }
  return mm::DecisionTree::train(d);
}

}  // namespace

TEST(FailurePrediction, TheFeaturesAreTheGapsTheBestTimeAndTheObserversRank) {
  const std::vector<ag::Candidate> times = {{2, 3.0}, {3, 1.0}, {4, 1.25}};
  const std::vector<double> x = ag::FailurePredictor::features(times, 2);
  ASSERT_EQ(x.size(), 4u);
  EXPECT_DOUBLE_EQ(x[0], 0.25);  // 1.25 - 1.0
  EXPECT_DOUBLE_EQ(x[1], 1.0);
  EXPECT_DOUBLE_EQ(x[2], 2.0);   // 3.0 - 1.0
  EXPECT_DOUBLE_EQ(x[3], 2.0);   // robot 2 is third
  // alone: the gaps read as wide, capped
  const std::vector<double> alone = ag::FailurePredictor::features({{3, 2.0}}, 3);
  EXPECT_DOUBLE_EQ(alone[0], ag::FailurePredictor::kCapS);
  EXPECT_DOUBLE_EQ(alone[3], 0.0);
  EXPECT_EQ(ag::FailurePredictor::locker_room_choice(times), 4u);
  EXPECT_EQ(ag::FailurePredictor::locker_room_choice({{4, 1.0}, {2, 1.1}, {3, 5.0}}), 4u);
  EXPECT_EQ(ag::FailurePredictor::locker_room_choice({}), 0u);
}

TEST(FailurePrediction, ASmallGapIsPredictedToFailAndTheHigherNumberOfTheTwoBestGoes) {
  auto predictor = ag::FailurePredictor::of(gap_tree());
  ASSERT_TRUE(predictor) << predictor.error().message();
  EXPECT_TRUE(predictor->predicts_failure({{2, 1.0}, {3, 1.1}, {4, 4.0}}, 2));
  EXPECT_FALSE(predictor->predicts_failure({{2, 1.0}, {3, 2.0}, {4, 4.0}}, 2));
  EXPECT_FALSE(predictor->predicts_failure({{2, 1.0}}, 2));  // nobody to be confused with

  const v1::Welcome w2 = midsize::test::four_agilo_welcome(2);
  const ag::Roster r2 = ag::Roster::of(w2);
  ag::Coordinator coordinator(r2);
  coordinator.set_strategy(ag::Strategy::kImplicitSharedBelief);  // Q5 is about implicit coordination
  coordinator.set_failure_prediction(std::make_shared<const ag::FailurePredictor>(std::move(*predictor)));
  ag::Coordination c;
  c.ball_known = true;
  c.times = {{2, 1.0}, {3, 1.3}, {4, 4.0}};  // within 0.4 s: 3 goes, although 2 believes itself quicker
  coordinator.choose(c);
  EXPECT_TRUE(c.failure_predicted);
  EXPECT_EQ(c.interceptor, 3u);
  c.times = {{2, 1.0}, {3, 2.0}, {4, 4.0}};  // a clear gap: the quickest goes
  coordinator.choose(c);
  EXPECT_FALSE(c.failure_predicted);
  EXPECT_EQ(c.interceptor, 2u);
  c.times = {{2, 1.0}, {3, 1.1}, {4, 1.2}};
  coordinator.choose(c, {3});  // an excluded player is not among the two best
  EXPECT_TRUE(c.failure_predicted);
  EXPECT_EQ(c.interceptor, 4u);
}

TEST(FailurePrediction, ATreeOverOtherFeaturesOrAFileThatIsNoTreeIsRefusedNamingWhy) {
  mm::Dataset d;
  d.features = {"distance_m"};
  d.target = "outcome";
  d.classes = {"Fail", "Success"};
  for (int i = 0; i < 20; ++i) {
    const double row[] = {0.1 * i};
    d.add(row, i < 10 ? 0.0 : 1.0);
  }
  auto other = ag::FailurePredictor::of(mm::DecisionTree::train(d), "collision.json");
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().message().find("distance_m"), std::string::npos) << other.error().message();
  EXPECT_NE(other.error().message().find("gap_s"), std::string::npos);

  d.classes = {"Success", "Fail"};
  auto swapped = ag::FailurePredictor::of(mm::DecisionTree::train(d));
  ASSERT_FALSE(swapped);

  auto missing = ag::FailurePredictor::from_file("/nonexistent/fig_7_10_homogeneous.json");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("/nonexistent/fig_7_10_homogeneous.json"), std::string::npos)
      << missing.error().message();

  const std::filesystem::path file = std::filesystem::temp_directory_path() / "midsize_failure_tree_garbage.json";
  std::ofstream(file) << "{\"format\": \"midsize-model-tree\"";
  auto garbage = ag::FailurePredictor::from_file(file.string());
  EXPECT_FALSE(garbage);
  std::filesystem::remove(file);

  // and one that is a tree of ours round-trips through its file
  const std::filesystem::path good = std::filesystem::temp_directory_path() / "midsize_failure_tree_good.json";
  std::ofstream(good) << gap_tree().to_json();
  auto loaded = ag::FailurePredictor::from_file(good.string());
  ASSERT_TRUE(loaded) << loaded.error().message();
  EXPECT_TRUE(loaded->predicts_failure({{2, 1.0}, {3, 1.1}}, 3));
  std::filesystem::remove(good);
}
