#pragma once
/// C4.5 decision trees (the seed's App. C.1) as WEKA 3.6's J48 grows and
/// prunes them, which is what the seed ran for its collision model:
///  - binary splits of numeric attributes by gain ratio, among the
///    attributes whose information gain is at least the average, the gain
///    corrected by log2(candidates)/n (the MDL correction of C4.5 release 8);
///    each side at least max(2, min(25, 0.1·n/classes)) examples (by weight);
///  - the threshold moved down to the largest training value below it;
///  - subtrees collapsed that do not lower the training error, then
///    error-based pruning with confidence 0.25 and subtree raising;
///  - a cost matrix by re-weighting: each class's examples weighted in
///    proportion to the sum of its row (actual class) of costs.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/models/dataset.hpp"

namespace midsize::models {

struct DecisionTreeOptions {
  double confidence = 0.25;   // J48 -C
  double min_per_leaf = 2;    // J48 -M (examples' weight)
  bool prune = true;
  bool subtree_raising = true;
  bool collapse = true;
  bool mdl_correction = true;
  /// costs[actual][predicted]; empty: all errors cost 1 (no re-weighting)
  std::vector<std::vector<double>> costs;
};

class DecisionTree {
 public:
  struct Node {
    int feature = -1;            // -1: a leaf
    double threshold = 0;        // left when x[feature] <= threshold
    int left = -1, right = -1;
    std::vector<double> weights; // training weight per class that reached it
    int predicted = 0;           // the class with the most weight
  };

  static DecisionTree train(const Dataset& data, const DecisionTreeOptions& options = {});

  int predict(std::span<const double> x) const;
  /// Share of correctly classified examples.
  double accuracy(const Dataset& data) const;
  /// counts[actual][predicted]
  std::vector<std::vector<std::size_t>> confusion(const Dataset& data) const;

  std::size_t leaves() const;
  std::size_t size() const { return nodes_.size(); }
  const std::vector<std::string>& features() const { return features_; }
  const std::vector<std::string>& classes() const { return classes_; }
  const std::vector<Node>& nodes() const { return nodes_; }

  /// J48's printout: "dist <= 1.2: Fail (34.0/3.0)".
  std::string to_weka_string() const;
  std::string to_json() const;
  static Result<DecisionTree> from_json(std::string_view text, const std::string& file = {});

 private:
  std::vector<std::string> features_, classes_;
  std::string target_;
  std::vector<Node> nodes_;
};

/// C4.5's pessimistic error estimate: the errors to add to `errors` of `n`
/// (weights) at confidence `cf` (WEKA's Stats.addErrs).
double added_errors(double n, double errors, double cf);

}  // namespace midsize::models
