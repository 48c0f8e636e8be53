#pragma once
/// M5′ model trees (the seed's App. C.2), grown, pruned and smoothed as
/// WEKA 3.6's M5P does, which is what the seed ran:
///  - split on the attribute and midpoint that most reduce the class's
///    deviation (WEKA's measure: the 5th root of the variance, weighted by
///    the sides' shares), each side keeping at least a fifth of the node;
///    no split below 4 examples or under 5 % of the root's deviation;
///  - a linear model at every inner node on the attributes tested below
///    it (fit_linear: colinear and Akaike attribute elimination); leaves
///    start as constants;
///  - bottom-up pruning: a subtree becomes a leaf with its node's linear
///    model when that model's adjusted error rms·(n + 2v)/(n − v) (v its
///    parameters with the constant) is no worse than the subtree's;
///  - smoothing p′ = (n·p + k·q)/(n + k), k = 15, folded into the leaves'
///    coefficients, so each leaf stays one linear model (one rule, App. C.3).
/// The seed's App. C.2 describes the split measure as Σ(y − g(x))²; WEKA
/// grows with the deviation reduction above, and so does midsize.

#include <cstddef>
#include <span>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/models/dataset.hpp"
#include "midsize/models/linear.hpp"

namespace midsize::models {

struct ModelTreeOptions {
  int min_examples = 4;                 // WEKA -M: no split below this many
  double min_deviation_fraction = 0.05; // no split under this share of the root's deviation
  bool prune = true;
  bool smooth = true;
  double smoothing_k = 15;              // M5's smoothing constant
  double pruning_multiplier = 2;        // v's weight in the adjusted error (WEKA's value)
  bool constant_leaves = false;         // a regression tree (WEKA -R): every model a constant
};

/// One condition of a rule: `feature <= threshold` or `feature > threshold`.
struct Condition {
  int feature = 0;
  bool greater = false;
  double threshold = 0;
};

/// A leaf as a rule (App. C.3): the conjunction of the tests on its path and its linear model.
struct Rule {
  std::vector<Condition> conditions;
  LinearModel model;
  std::size_t examples = 0;  // training examples that reached the leaf
};

class ModelTree {
 public:
  struct Node {
    int feature = -1;          // -1: a leaf
    double threshold = 0;      // go left when x[feature] <= threshold
    int left = -1, right = -1; // node indices
    LinearModel model;         // a leaf's (smoothed) model; an inner node's own
    std::size_t examples = 0;
    double rms = 0;            // training rms of this node's chosen model (WEKA's LM (n/x%))
  };

  static ModelTree train(const Dataset& data, const ModelTreeOptions& options = {});

  double predict(std::span<const double> x) const;
  /// Mean absolute and root mean squared error on a dataset of the same features.
  double mae(const Dataset& data) const;
  double rmse(const Dataset& data) const;

  std::size_t leaves() const;
  const std::vector<std::string>& features() const { return features_; }
  const std::string& target() const { return target_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  std::vector<Rule> rules() const;
  /// The leaf (as a rule index into rules()) that predicts for `x`.
  std::size_t rule_for(std::span<const double> x) const;

  /// WEKA's printout: the tree with LM1… at its leaves, then each LM's formula.
  std::string to_weka_string() const;
  /// The rule list of App. C.3: "R1: (dist <= 1.52) & (dist <= 0.59) : 1.39*dist + … + 0.09".
  std::string to_rules_string(int decimals = 2) const;

  std::string to_json() const;
  /// What the tree was learned for, in words the learner does not read
  /// (e.g. robot and action): kept in the JSON as "about", checked by
  /// whoever loads it. Empty for a tree that says nothing.
  const std::map<std::string, std::string>& about() const { return about_; }
  void set_about(std::map<std::string, std::string> about) { about_ = std::move(about); }
  /// Strict: a missing or wrong field, another version, a node that
  /// references a missing or earlier node, a feature index out of range, a
  /// non-finite number — refused with the file and the place.
  static Result<ModelTree> from_json(std::string_view text, const std::string& file = {});

 private:
  std::vector<std::string> features_;
  std::string target_;
  std::map<std::string, std::string> about_;
  std::vector<Node> nodes_;  // nodes_[0] is the root; children after their parent
};

std::string format_linear_model(const LinearModel& model, const std::vector<std::string>& features,
                                int decimals);

}  // namespace midsize::models
