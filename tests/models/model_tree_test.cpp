// M5′ model trees and the linear models at their nodes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>

#include "midsize/models/dataset.hpp"
#include "midsize/models/linear.hpp"
#include "midsize/models/model_tree.hpp"

namespace midsize::models {
namespace {

// continuous, piecewise linear in a, kinked at a = 1: 2a + b + 1 left of it, 4 - a + b right of it
double kinked(double a, double b) { return a <= 1.0 ? 2 * a + b + 1 : 4 - a + b; }

Dataset grid() {
  Dataset d;
  d.features = {"a", "b"};
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 20; ++j) {
      const double a = i * 0.05, b = j * 0.05;
      const double row[2] = {a, b};
      d.add(row, kinked(a, b));
    }
  return d;
}

TEST(LinearModel, FitsAnExactPlaneExactly) {
  Dataset d;
  d.features = {"u", "v", "w"};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < 200; ++i) {
    const double row[3] = {u(rng), u(rng), u(rng)};
    d.add(row, 1.5 * row[0] - 0.25 * row[1] + 0.1 * row[2] + 3.0);
    rows.push_back(i);
  }
  const int features[3] = {0, 1, 2};
  const LinearModel m = fit_linear(d, rows, features);
  EXPECT_NEAR(m.coefficients[0], 1.5, 1e-7);
  EXPECT_NEAR(m.coefficients[1], -0.25, 1e-7);
  EXPECT_NEAR(m.coefficients[2], 0.1, 1e-7);
  EXPECT_NEAR(m.intercept, 3.0, 1e-7);
}

TEST(LinearModel, DropsAnAttributeThatDoesNotPayForItself) {
  // y depends on u only; v is noise: the Akaike elimination removes v
  Dataset d;
  d.features = {"u", "v"};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.05);
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < 300; ++i) {
    const double row[2] = {u(rng), u(rng)};
    d.add(row, 2 * row[0] + noise(rng));
    rows.push_back(i);
  }
  const int features[2] = {0, 1};
  const LinearModel m = fit_linear(d, rows, features);
  EXPECT_NEAR(m.coefficients[0], 2.0, 0.05);
  EXPECT_EQ(m.coefficients[1], 0.0);
  const LinearModel all = fit_linear(d, rows, features, {.select_attributes = false});
  EXPECT_NE(all.coefficients[1], 0.0) << "the control: without selection v stays";
}

TEST(ModelTree, RecoversAPiecewiseLinearFunctionAwayFromTheKink) {
  // WEKA's M5P grows leaves as constants and gives them linear models only
  // when pruning replaces a subtree by its node's model; with smoothing off
  // every leaf that lies within one linear piece must then be exact
  const Dataset d = grid();
  const ModelTree tree = ModelTree::train(d, {.smooth = false});
  // a node's model uses only the attributes tested below it (M5), so the
  // leaves next to the kink may lack b; away from it every leaf is exact
  std::size_t away = 0;
  double error = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (std::abs(d.at(i, 0) - 1.0) <= 0.2) continue;
    ++away;
    error += std::abs(tree.predict(d.row(i)) - d.y[i]);
  }
  ASSERT_GT(away, d.size() * 8 / 10) << tree.to_weka_string();
  EXPECT_LT(error / static_cast<double>(away), 1e-6) << tree.to_rules_string(4);
  EXPECT_GE(tree.leaves(), 2u);
}

TEST(ModelTree, UnprunedLeavesAreConstantsAsInWeka) {
  const ModelTree tree = ModelTree::train(grid(), {.prune = false, .smooth = false});
  for (const Rule& r : tree.rules()) EXPECT_EQ(r.model.parameters(), 0);
  EXPECT_GT(tree.leaves(), 10u);
}

TEST(ModelTree, SmoothingFoldsIntoLinearLeavesAndPrintsAsRules) {
  Dataset d;
  d.features = {"dist", "angle"};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> dist(0, 3), angle(0, 3.14159);
  std::normal_distribution<double> noise(0, 0.05);
  for (int i = 0; i < 2000; ++i) {
    const double row[2] = {dist(rng), angle(rng)};
    const double t = row[0] <= 1.5 ? 1.4 * row[0] + 0.7 * row[1] : 0.8 + row[0] + 0.5 * row[1];
    d.add(row, t + noise(rng));
  }
  const ModelTree smooth = ModelTree::train(d);
  const ModelTree raw = ModelTree::train(d, {.smooth = false});
  EXPECT_EQ(smooth.leaves(), raw.leaves());
  EXPECT_LT(smooth.mae(d), 0.08);
  const std::string rules = smooth.to_rules_string();
  EXPECT_TRUE(std::regex_search(rules, std::regex(R"(^R1: \(\w+ <= [0-9.]+\)( & \(\w+ [<=>]+ [0-9.]+\))* : -?[0-9.]+\*\w+)")))
      << rules;
  EXPECT_NE(smooth.to_weka_string().find("LM num: 1"), std::string::npos);
}

TEST(ModelTree, JsonRoundTripPredictsTheSame) {
  const Dataset d = grid();
  const ModelTree tree = ModelTree::train(d);
  auto back = ModelTree::from_json(tree.to_json(), "tree.json");
  ASSERT_TRUE(back.ok()) << back.error().message();
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_EQ(back->predict(d.row(i)), tree.predict(d.row(i)));
  EXPECT_EQ(back->to_rules_string(), tree.to_rules_string());
  EXPECT_TRUE(back->about().empty());
  // what it was learned for travels with it, and a tree that says nothing writes nothing
  EXPECT_EQ(tree.to_json().find("about"), std::string::npos);
  ModelTree said = tree;
  said.set_about({{"robot", "agilo"}, {"action", "goToPose"}});
  auto again = ModelTree::from_json(said.to_json(), "tree.json");
  ASSERT_TRUE(again.ok()) << again.error().message();
  EXPECT_EQ(again->about().at("robot"), "agilo");
  EXPECT_EQ(again->about().at("action"), "goToPose");
}

struct BadTree {
  std::string name, text, expected;
};

class ModelTreeBadFile : public ::testing::TestWithParam<BadTree> {};

TEST_P(ModelTreeBadFile, IsRefusedWithThePlaceAndTheReason) {
  auto r = ModelTree::from_json(GetParam().text, "m.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("m.json"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().message().find(GetParam().expected), std::string::npos) << r.error().message();
}

std::string good_tree() {
  return R"({"format":"midsize-model-tree","version":1,"features":["a","b"],"target":"t","nodes":[)"
         R"({"examples":10,"rms":0.1,"coefficients":[0,0],"intercept":1,"feature":0,"threshold":0.5,"left":1,"right":2},)"
         R"({"examples":5,"rms":0,"coefficients":[1,0],"intercept":0},)"
         R"({"examples":5,"rms":0,"coefficients":[0,1],"intercept":2}]})";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ModelTreeBadFile,
    ::testing::Values(
        BadTree{"Truncated", good_tree().substr(0, 120), "truncated"},
        BadTree{"OtherVersion", replaced(good_tree(), "\"version\":1", "\"version\":2"), "version 2"},
        BadTree{"OtherFormat", replaced(good_tree(), "midsize-model-tree", "midsize-dataset"), "not a midsize-model-tree"},
        BadTree{"MissingNode", replaced(good_tree(), "\"right\":2", "\"right\":7"), "references node 7"},
        BadTree{"BackReference", replaced(good_tree(), "\"left\":1", "\"left\":0"), "references node 0"},
        BadTree{"FeatureOutOfRange", replaced(good_tree(), "\"feature\":0", "\"feature\":2"), "not a feature index"},
        BadTree{"CoefficientCount", replaced(good_tree(), "[1,0]", "[1,0,3]"), "3 coefficients for 2 features"},
        BadTree{"NotANumber", replaced(good_tree(), "\"intercept\":2", "\"intercept\":\"x\""), "intercept"},
        BadTree{"NumberBeyondDouble", replaced(good_tree(), "\"intercept\":2", "\"intercept\":8e888"), "out of the range of a double"},
        BadTree{"AboutNotAnObject", replaced(good_tree(), "\"target\":\"t\"", "\"target\":\"t\",\"about\":3"), "\"about\": not an object"},
        BadTree{"AboutNotWords", replaced(good_tree(), "\"target\":\"t\"", "\"target\":\"t\",\"about\":{\"robot\":1}"), "\"about\".robot: not a string"},
        BadTree{"NoNodes", R"({"format":"midsize-model-tree","version":1,"features":["a"],"target":"t","nodes":[]})", "no nodes"},
        BadTree{"Orphan", replaced(good_tree(), "\"intercept\":2}]", "\"intercept\":2},{\"examples\":1,\"rms\":0,\"coefficients\":[0,0],\"intercept\":0}]"), "no node references it"}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace midsize::models
