// The learners against the reference implementation the seed used: WEKA
// 3.6's M5P and J48 (Debian's weka package, run with Java) trained on the
// very ARFF files midsize exports, scored on the same held-out data. Fails,
// never skips, when Java or WEKA is missing: scripts/bootstrap installs them.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>

#include "midsize/models/dataset.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/models/model_tree.hpp"
#include "weka_crosscheck.hpp"

namespace midsize::models {
namespace {

// a time-like target: piecewise linear in distance and angle, with noise
Dataset piecewise(int n, unsigned seed) {
  Dataset d;
  d.relation = "piecewise";
  d.features = {"dist", "angle", "v"};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(0, 6), angle(-3.14, 3.14), v(0, 1.5);
  std::normal_distribution<double> noise(0, 0.15);
  for (int i = 0; i < n; ++i) {
    const double row[3] = {dist(rng), angle(rng), v(rng)};
    const double turn = std::abs(row[1]) * (row[1] > 1.0 ? 0.9 : 0.5);
    const double drive = row[0] < 1.5 ? 1.1 * row[0] : 0.8 + 0.6 * row[0] - 0.3 * row[2];
    d.add(row, turn + drive + noise(rng));
  }
  return d;
}

Dataset wedge(int n, unsigned seed) {
  Dataset d;
  d.relation = "wedge";
  d.features = {"x", "y", "z"};
  d.target = "outcome";
  d.classes = {"Fail", "Success"};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < n; ++i) {
    const double row[3] = {u(rng), u(rng), u(rng)};
    bool fail = row[0] > 0.4 && row[1] < 0.2 + 0.6 * row[0] * row[0];
    if (u(rng) < 0.08) fail = !fail;
    d.add(row, fail ? 0 : 1);
  }
  return d;
}

TEST(WekaCrossCheck, ModelTreeMaeWithinFivePercentOfM5P) {
  const Dataset train = piecewise(3000, 1), test = piecewise(1500, 2);
  const auto weka = test::run_weka("weka.classifiers.trees.M5P", train, test, "piecewise");
  ASSERT_TRUE(weka.ok) << weka.output;
  const double ours = ModelTree::train(train).mae(test);
  RecordProperty("weka_mae", std::to_string(weka.mae));
  RecordProperty("midsize_mae", std::to_string(ours));
  std::printf("piecewise: M5P MAE %.4f, midsize %.4f (%+.1f %%)\n", weka.mae, ours,
              100 * (ours / weka.mae - 1));
  EXPECT_LE(ours, weka.mae * 1.05) << weka.output;
}

TEST(WekaCrossCheck, DecisionTreeAccuracyWithinTwoPointsOfJ48) {
  const Dataset train = wedge(2000, 3), test = wedge(2000, 4);
  const auto weka = test::run_weka("weka.classifiers.trees.J48", train, test, "wedge");
  ASSERT_TRUE(weka.ok) << weka.output;
  const double ours = DecisionTree::train(train).accuracy(test);
  std::printf("wedge: J48 accuracy %.4f, midsize %.4f\n", weka.accuracy, ours);
  EXPECT_GE(ours, weka.accuracy - 0.02) << weka.output;
}

}  // namespace
}  // namespace midsize::models
