#pragma once
/// Model trees as rule sets, and their analytic minimisation (the seed's
/// App. C.3): each rule is a linear model over a box of the variables (the
/// conjunction of its tree path's tests), so its minimum lies at a corner of
/// that box cut by the search ranges — the low end of a variable with a
/// positive coefficient, the high end of one with a negative one. The
/// minimum of a sum of two trees is that of their merged rule set: each
/// rule of one with each of the other, conditions appended (boxes
/// intersected), linear models summed, contradictory rules dropped.
/// Exact wherever the variables are the trees' own features; over direct
/// variables it is exact only where each feature is affine in them within
/// a rule's box (App. C.3.4) — the caller's to know.

#include <cstddef>
#include <functional>
#include <limits>
#include <span>
#include <optional>
#include <string>
#include <vector>

#include "midsize/models/model_tree.hpp"

namespace midsize::planning {

/// One variable's part of a rule's box: lo < x <= hi (lo open, as a tree's
/// `x > t` test; hi closed, as its `x <= t`); the whole line by default.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_closed = false;  // lo itself belongs (a search range's own end)
  bool hi_open = false;    // hi itself does not (a test on a falling feature, x < t)
  bool empty() const { return lo > hi || (lo == hi && (!lo_closed || hi_open)); }
  bool holds(double x) const { return (x > lo || (lo_closed && x == lo)) && (x < hi || (!hi_open && x == hi)); }
};

struct AffineRule {
  std::vector<Interval> box;        // one per variable
  std::vector<double> coefficients; // one per variable
  double intercept = 0;
  double at(const std::vector<double>& x) const;
};

/// Where a rule set is lowest inside the search ranges.
struct RuleMinimum {
  std::vector<double> x;
  double value = 0;
  std::size_t rule = 0;  // the rule that has it
};

class RuleSet {
 public:
  RuleSet() = default;
  RuleSet(std::vector<std::string> variables, std::vector<AffineRule> rules);
  /// A model tree's leaves as rules over its features.
  static RuleSet from_model_tree(const models::ModelTree& tree);

  const std::vector<std::string>& variables() const { return variables_; }
  const std::vector<AffineRule>& rules() const { return rules_; }

  /// The sum of two rule sets over the same variables; refused when they differ.
  static Result<RuleSet> merge(const RuleSet& a, const RuleSet& b);

  /// The lowest value over `ranges` (closed, one per variable; a bound
  /// variable has lo == hi), at a corner of the rule that has it; nothing
  /// when no rule's box meets the ranges. Where the minimum lies on a box's
  /// open end it is the infimum, and `x` a hair inside that end (1e-9 of
  /// the box's width), so the rule that has it holds there.
  std::optional<RuleMinimum> minimize(const std::vector<std::pair<double, double>>& ranges) const;

  /// The rule whose box holds `x` (the first), or nothing.
  std::optional<std::size_t> rule_for(const std::vector<double>& x) const;
  std::optional<double> value(const std::vector<double>& x) const;

  /// Rule sets over the same variables side by side (pieces of a range that
  /// do not overlap, each rule boxed to its piece); refused when they differ.
  static Result<RuleSet> join(const std::vector<RuleSet>& pieces);

 private:
  std::vector<std::string> variables_;
  std::vector<AffineRule> rules_;
};

/// A feature as an affine function of at most one free variable:
/// constant + slope · x[variable]; variable −1: a constant.
struct AffineFeature {
  int variable = -1;
  double constant = 0, slope = 0;
};

/// Computes an action's features from the free variables' values.
using FeatureFunction = std::function<std::vector<double>(std::span<const double>)>;

/// The features' affine forms over a box of the free variables (closed
/// ranges, one per variable), read off `features` at the box's centre and a
/// step along each variable and checked at every corner; nothing when some
/// feature is not affine there or moves with more than one variable — then
/// a tree's tests are not tests on single variables and the corners are not
/// the minimum (App. C.3.4).
std::optional<std::vector<AffineFeature>> affine_features(const FeatureFunction& features,
                                                          const std::vector<std::pair<double, double>>& box);

/// A rule set over features as one over the free variables where each
/// feature is `features[i]` (App. C.3.2): each test on a feature becomes a
/// test on its variable, or is decided when the feature is a constant; each
/// linear model is re-expressed in the variables; every box is cut to
/// `box`. Rules that cannot hold there are dropped.
RuleSet over_free_variables(const RuleSet& over_features, const std::vector<AffineFeature>& features,
                            std::vector<std::string> variables, const std::vector<std::pair<double, double>>& box);

/// A model tree as exact rules over the free variables: their ranges split
/// at `breakpoints` (per variable: where a feature's formula changes — an
/// angle's wrap-around, the sign under an absolute value), the features
/// made affine on each piece and the pieces joined. Nothing, with the
/// reason, when some piece is still not affine (a breakpoint missing, or a
/// feature of two variables): then only the GA or sampling apply.
Result<RuleSet> exact_rules(const RuleSet& over_features, const FeatureFunction& features,
                            std::vector<std::string> variables, const std::vector<std::pair<double, double>>& ranges,
                            const std::vector<std::vector<double>>& breakpoints);

}  // namespace midsize::planning
