// C4.5 decision trees and the datasets' file formats.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "midsize/models/dataset.hpp"
#include "midsize/models/decision_tree.hpp"

namespace midsize::models {
namespace {

// Fail inside a wedge (x > 0.5 and y < 0.3 + 0.4 x), with a share of labels flipped
Dataset wedge(int n, unsigned seed, double flipped = 0.05) {
  Dataset d;
  d.features = {"x", "y"};
  d.target = "outcome";
  d.classes = {"Fail", "Success"};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < n; ++i) {
    const double row[2] = {u(rng), u(rng)};
    bool fail = row[0] > 0.5 && row[1] < 0.3 + 0.4 * row[0];
    if (u(rng) < flipped) fail = !fail;
    d.add(row, fail ? 0 : 1);
  }
  return d;
}

TEST(DecisionTree, PessimisticErrorsAreC45s) {
  // C4.5's upper bound at CF 0.25: 0 errors of 6 → 1.24 added (Quinlan's example)
  EXPECT_NEAR(added_errors(6, 0, 0.25), 6 * (1 - std::pow(0.25, 1.0 / 6)), 1e-12);
  EXPECT_NEAR(added_errors(6, 0, 0.25), 1.2378, 1e-4);
  // the normal approximation: 1 of 16 → U ≈ 0.157 (2.51 errors)
  EXPECT_NEAR(1 + added_errors(16, 1, 0.25), 2.51, 0.1);
  EXPECT_EQ(added_errors(10, 9.8, 0.25), 10 - 9.8);
}

TEST(DecisionTree, LearnsARegionAndPrunesTheNoise) {
  const DecisionTree tree = DecisionTree::train(wedge(2000, 1));
  const Dataset test = wedge(2000, 2);
  EXPECT_GT(tree.accuracy(test), 0.91);
  // Fail with probability x: every split on x gains a little; collapsing and
  // pruning cut the grown tree back to what the data supports
  Dataset gradient;
  gradient.features = {"x", "y"};
  gradient.classes = {"Fail", "Success"};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 3000; ++i) {
    const double row[2] = {u(rng), u(rng)};
    gradient.add(row, u(rng) < row[0] ? 0 : 1);
  }
  DecisionTreeOptions grown;
  grown.prune = false;
  grown.collapse = false;
  const DecisionTree unpruned = DecisionTree::train(gradient, grown);
  const DecisionTree pruned = DecisionTree::train(gradient);
  EXPECT_GT(unpruned.leaves(), pruned.leaves() + 2) << unpruned.to_weka_string();
  EXPECT_EQ(pruned.leaves(), 2u) << pruned.to_weka_string();  // WEKA 3.6's J48 gives 2 here too
  EXPECT_NE(tree.to_weka_string().find("Number of Leaves"), std::string::npos);
}

TEST(DecisionTree, ACostlierMissedFailPredictsFailMoreOften) {
  const Dataset train = wedge(2000, 3), test = wedge(2000, 4);
  const DecisionTree plain = DecisionTree::train(train);
  DecisionTreeOptions costly_miss;
  costly_miss.costs = {{0, 10}, {1, 0}};  // [actual][predicted]: a missed Fail costs 10
  const DecisionTree careful = DecisionTree::train(train, costly_miss);
  const auto c0 = plain.confusion(test), c1 = careful.confusion(test);
  // predicted Success but observed Fail: [actual Fail][predicted Success]
  EXPECT_LT(c1[0][1], c0[0][1]);
  EXPECT_GT(c1[1][0], c0[1][0]);
}

TEST(DecisionTree, JsonRoundTripAndBadFiles) {
  const DecisionTree tree = DecisionTree::train(wedge(500, 5));
  auto back = DecisionTree::from_json(tree.to_json(), "c.json");
  ASSERT_TRUE(back.ok()) << back.error().message();
  const Dataset test = wedge(500, 6);
  for (std::size_t i = 0; i < test.size(); ++i) EXPECT_EQ(back->predict(test.row(i)), tree.predict(test.row(i)));
  const std::string text = tree.to_json();
  auto truncated = DecisionTree::from_json(text.substr(0, text.size() / 2), "c.json");
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.error().message().find("c.json"), std::string::npos);
  std::string wrong = text;
  const std::string zero = "\"predicted\":0";
  ASSERT_NE(wrong.find(zero), std::string::npos) << wrong;
  wrong.replace(wrong.find(zero), zero.size(), "\"predicted\":5");
  auto bad = DecisionTree::from_json(wrong, "c.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("not a class index"), std::string::npos) << bad.error().message();
}

TEST(Dataset, ArffAndCsvRoundTripExactly) {
  const Dataset d = wedge(50, 7);
  auto arff = dataset_from_arff(to_arff(d), "", "d.arff");
  ASSERT_TRUE(arff.ok()) << arff.error().message();
  EXPECT_EQ(arff->x, d.x);
  EXPECT_EQ(arff->y, d.y);
  EXPECT_EQ(arff->classes, d.classes);
  auto csv = dataset_from_csv(to_csv(d), "", "d.csv");
  ASSERT_TRUE(csv.ok()) << csv.error().message();
  EXPECT_EQ(csv->x, d.x);
  // a CSV names the classes in the order they first appear
  for (std::size_t i = 0; i < d.size(); ++i)
    EXPECT_EQ(csv->classes[static_cast<std::size_t>(csv->y[i])], d.classes[static_cast<std::size_t>(d.y[i])]);
  auto json = dataset_from_json(to_json(d), "d.json");
  ASSERT_TRUE(json.ok()) << json.error().message();
  EXPECT_EQ(json->x, d.x);
}

struct BadData {
  std::string name, format, text, expected;
};
class DatasetBadFile : public ::testing::TestWithParam<BadData> {};

TEST_P(DatasetBadFile, IsRefusedWithThePlaceAndTheReason) {
  const BadData& c = GetParam();
  auto r = c.format == "arff"  ? dataset_from_arff(c.text, "", "bad." + c.format)
           : c.format == "csv" ? dataset_from_csv(c.text, "", "bad." + c.format)
                               : dataset_from_json(c.text, "bad." + c.format);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("bad." + c.format), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().message().find(c.expected), std::string::npos) << r.error().message();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, DatasetBadFile,
    ::testing::Values(
        BadData{"CsvNaN", "csv", "a,b,t\n1,2,3\n1,nan,3\n", "bad.csv:3: column 'b': 'nan' is not a finite number"},
        BadData{"CsvInfinite", "csv", "a,t\ninf,3\n", "'inf' is not a finite number"},
        BadData{"CsvRagged", "csv", "a,b,t\n1,2\n", "bad.csv:2: expected 3 columns, found 2"},
        BadData{"CsvEmpty", "csv", "a,b,t\n", "empty"},
        BadData{"ArffMissingValue", "arff", "@relation r\n@attribute a numeric\n@attribute t numeric\n@data\n?,1\n", "bad.arff:5:"},
        BadData{"ArffStringAttribute", "arff", "@relation r\n@attribute a string\n@attribute t numeric\n@data\n", "bad.arff:2: attribute 'a' is of type 'string'"},
        BadData{"ArffUnknownClass", "arff", "@relation r\n@attribute a numeric\n@attribute t {F,S}\n@data\n1,X\n", "'X' is not a value of 't'"},
        BadData{"ArffNoData", "arff", "@relation r\n@attribute a numeric\n", "no @data"},
        BadData{"JsonOtherVersion", "json", R"({"format":"midsize-dataset","version":9,"relation":"r","features":["a"],"target":"t","classes":[],"rows":[[1,2]]})", "version 9"},
        BadData{"JsonShortRow", "json", R"({"format":"midsize-dataset","version":1,"relation":"r","features":["a","b"],"target":"t","classes":[],"rows":[[1,2]]})", "rows[0]: expected 3 numbers"},
        BadData{"JsonEmpty", "json", R"({"format":"midsize-dataset","version":1,"relation":"r","features":["a"],"target":"t","classes":[],"rows":[]})", "empty"},
        BadData{"JsonTruncated", "json", R"({"format":"midsize-dataset","version":1,"rel)", "truncated"}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace midsize::models
