#include "midsize/planning/rule_set.hpp"

#include <algorithm>
#include <cmath>

namespace midsize::planning {

double AffineRule::at(const std::vector<double>& x) const {
  double sum = intercept;
  for (std::size_t k = 0; k < coefficients.size(); ++k) sum += coefficients[k] * x[k];
  return sum;
}

RuleSet::RuleSet(std::vector<std::string> variables, std::vector<AffineRule> rules)
    : variables_(std::move(variables)), rules_(std::move(rules)) {}

RuleSet RuleSet::from_model_tree(const models::ModelTree& tree) {
  const std::size_t n = tree.features().size();
  std::vector<AffineRule> rules;
  for (const models::Rule& r : tree.rules()) {
    AffineRule a;
    a.box.assign(n, Interval{});
    for (const models::Condition& c : r.conditions) {
      Interval& i = a.box[static_cast<std::size_t>(c.feature)];
      if (c.greater) {
        i.lo = std::max(i.lo, c.threshold);  // x > t
      } else {
        i.hi = std::min(i.hi, c.threshold);  // x <= t
      }
    }
    a.coefficients = r.model.coefficients;
    a.coefficients.resize(n, 0.0);
    a.intercept = r.model.intercept;
    rules.push_back(std::move(a));
  }
  return RuleSet(tree.features(), std::move(rules));
}

Result<RuleSet> RuleSet::merge(const RuleSet& a, const RuleSet& b) {
  if (a.variables_ != b.variables_)
    return Result<RuleSet>::failure("rule sets over different variables cannot be merged");
  std::vector<AffineRule> merged;
  for (const AffineRule& x : a.rules_) {
    for (const AffineRule& y : b.rules_) {
      AffineRule m;
      m.box.resize(x.box.size());
      bool contradictory = false;
      for (std::size_t k = 0; k < x.box.size() && !contradictory; ++k) {
        m.box[k].lo = std::max(x.box[k].lo, y.box[k].lo);
        m.box[k].hi = std::min(x.box[k].hi, y.box[k].hi);
        contradictory = m.box[k].empty();
      }
      if (contradictory) continue;  // no point satisfies both rules' conditions
      m.coefficients.resize(x.coefficients.size());
      for (std::size_t k = 0; k < m.coefficients.size(); ++k) m.coefficients[k] = x.coefficients[k] + y.coefficients[k];
      m.intercept = x.intercept + y.intercept;
      merged.push_back(std::move(m));
    }
  }
  return RuleSet(a.variables_, std::move(merged));
}

std::optional<RuleMinimum> RuleSet::minimize(const std::vector<std::pair<double, double>>& ranges) const {
  std::optional<RuleMinimum> best;
  std::vector<double> corner(variables_.size());
  for (std::size_t r = 0; r < rules_.size(); ++r) {
    const AffineRule& rule = rules_[r];
    bool meets = true;
    for (std::size_t k = 0; k < variables_.size() && meets; ++k) {
      // the rule's box cut by the search range (closed at the range's own ends)
      Interval cut = rule.box[k];
      if (ranges[k].first > cut.lo) {
        cut.lo = ranges[k].first;
        cut.lo_closed = true;
      }
      cut.hi = std::min(cut.hi, ranges[k].second);
      meets = !cut.empty();
      // the low end for a rising model, the high end (closed, inside) for a falling or flat one
      corner[k] = rule.coefficients[k] > 0 ? cut.lo : cut.hi;
    }
    if (!meets) continue;
    const double v = rule.at(corner);
    if (!best || v < best->value) best = RuleMinimum{corner, v, r};
  }
  return best;
}

std::optional<std::size_t> RuleSet::rule_for(const std::vector<double>& x) const {
  for (std::size_t r = 0; r < rules_.size(); ++r) {
    bool inside = true;
    for (std::size_t k = 0; k < x.size() && inside; ++k) {
      const Interval& i = rules_[r].box[k];
      inside = (x[k] > i.lo || (i.lo_closed && x[k] == i.lo)) && x[k] <= i.hi;
    }
    if (inside) return r;
  }
  return std::nullopt;
}

std::optional<double> RuleSet::value(const std::vector<double>& x) const {
  const auto r = rule_for(x);
  if (!r) return std::nullopt;
  return rules_[*r].at(x);
}

}  // namespace midsize::planning
