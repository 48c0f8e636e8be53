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
#include <limits>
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
  bool empty() const { return lo > hi || (lo == hi && !lo_closed); }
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
  /// open end it is the infimum, and `x` that end.
  std::optional<RuleMinimum> minimize(const std::vector<std::pair<double, double>>& ranges) const;

  /// The rule whose box holds `x` (the first), or nothing.
  std::optional<std::size_t> rule_for(const std::vector<double>& x) const;
  std::optional<double> value(const std::vector<double>& x) const;

 private:
  std::vector<std::string> variables_;
  std::vector<AffineRule> rules_;
};

}  // namespace midsize::planning
