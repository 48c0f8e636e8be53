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
        const Interval &p = x.box[k], &q = y.box[k];
        m.box[k].lo = std::max(p.lo, q.lo);
        // closed at lo only where each box that ends there is
        m.box[k].lo_closed = (p.lo < m.box[k].lo || p.lo_closed) && (q.lo < m.box[k].lo || q.lo_closed);
        m.box[k].hi = std::min(p.hi, q.hi);
        m.box[k].hi_open = (p.hi == m.box[k].hi && p.hi_open) || (q.hi == m.box[k].hi && q.hi_open);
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
      if (ranges[k].second < cut.hi) {
        cut.hi = ranges[k].second;
        cut.hi_open = false;
      }
      meets = !cut.empty();
      // the low end for a rising model, the high end for a falling or flat one
      corner[k] = rule.coefficients[k] > 0 ? cut.lo : cut.hi;
      // at an end the rule's own test makes (not the range's), a hair inside:
      // an open end's infimum is not attained, and at a closed one the
      // model's own test, on features rounded otherwise, may go either way
      const double hair = 1e-9 * std::max(1.0, cut.hi - cut.lo);
      if (meets && rule.coefficients[k] > 0 && rule.box[k].lo > ranges[k].first)
        corner[k] = std::min(cut.lo + hair, cut.hi);
      if (meets && rule.coefficients[k] <= 0 && rule.box[k].hi < ranges[k].second)
        corner[k] = std::max(cut.hi - hair, cut.lo);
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
      inside = rules_[r].box[k].holds(x[k]);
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

Result<RuleSet> RuleSet::join(const std::vector<RuleSet>& pieces) {
  if (pieces.empty()) return RuleSet();
  std::vector<AffineRule> all;
  for (const RuleSet& p : pieces) {
    if (p.variables_ != pieces.front().variables_)
      return Result<RuleSet>::failure("rule sets over different variables cannot be joined");
    all.insert(all.end(), p.rules_.begin(), p.rules_.end());
  }
  return RuleSet(pieces.front().variables_, std::move(all));
}

std::optional<std::vector<AffineFeature>> affine_features(const FeatureFunction& features,
                                                          const std::vector<std::pair<double, double>>& box) {
  const std::size_t n = box.size();
  std::vector<double> centre(n);
  for (std::size_t k = 0; k < n; ++k) centre[k] = 0.5 * (box[k].first + box[k].second);
  const std::vector<double> at_centre = features(centre);
  std::vector<AffineFeature> out(at_centre.size());
  for (std::size_t f = 0; f < out.size(); ++f) out[f].constant = at_centre[f];
  for (std::size_t k = 0; k < n; ++k) {
    const double step = 0.25 * (box[k].second - box[k].first);
    if (step <= 0) continue;  // a bound variable: nothing moves with it
    std::vector<double> x = centre;
    x[k] += step;
    const std::vector<double> moved = features(x);
    for (std::size_t f = 0; f < out.size(); ++f) {
      const double slope = (moved[f] - at_centre[f]) / step;
      if (std::abs(slope) < 1e-12) continue;
      if (out[f].variable >= 0) return std::nullopt;  // a feature of two variables
      out[f].variable = static_cast<int>(k);
      out[f].slope = slope;
    }
  }
  // as constant + slope · (x − centre): the constant at x = 0
  for (AffineFeature& a : out)
    if (a.variable >= 0) a.constant -= a.slope * centre[static_cast<std::size_t>(a.variable)];
  // affine on the whole box: every corner as predicted (a millionth of the
  // width inside, so a formula that jumps exactly at a piece's end, as an
  // angle wrapped at ±π does, is judged by the piece's side of it)
  for (std::size_t corner = 0; corner < (std::size_t{1} << n); ++corner) {
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double inset = 1e-6 * (box[k].second - box[k].first);
      x[k] = (corner >> k) & 1 ? box[k].second - inset : box[k].first + inset;
    }
    const std::vector<double> actual = features(x);
    for (std::size_t f = 0; f < out.size(); ++f) {
      const AffineFeature& a = out[f];
      const double predicted = a.constant + (a.variable >= 0 ? a.slope * x[static_cast<std::size_t>(a.variable)] : 0.0);
      if (std::abs(predicted - actual[f]) > 1e-9 * std::max(1.0, std::abs(actual[f]))) return std::nullopt;
    }
  }
  return out;
}

RuleSet over_free_variables(const RuleSet& over_features, const std::vector<AffineFeature>& features,
                            std::vector<std::string> variables, const std::vector<std::pair<double, double>>& box) {
  const std::size_t n = variables.size();
  std::vector<AffineRule> out;
  for (const AffineRule& rule : over_features.rules()) {
    AffineRule r;
    r.box.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      r.box[k].lo = box[k].first;
      r.box[k].lo_closed = true;
      r.box[k].hi = box[k].second;
    }
    r.coefficients.assign(n, 0.0);
    r.intercept = rule.intercept;
    bool holds = true;
    for (std::size_t f = 0; f < features.size() && holds; ++f) {
      const AffineFeature& a = features[f];
      const Interval& test = rule.box[f];
      if (a.variable < 0) {
        // a constant feature: the test is decided
        holds = a.constant > test.lo && a.constant <= test.hi;
      } else {
        // lo < c + s·x <= hi as an interval of x: lo open, hi closed for s > 0;
        // turned round for s < 0 (lo closed, hi open)
        Interval& x = r.box[static_cast<std::size_t>(a.variable)];
        const double from = (test.lo - a.constant) / a.slope, to = (test.hi - a.constant) / a.slope;
        if (a.slope > 0) {
          if (std::isfinite(test.lo) && from >= x.lo) {
            x.lo = from;
            x.lo_closed = false;
          }
          if (std::isfinite(test.hi) && to < x.hi) {
            x.hi = to;
            x.hi_open = false;
          }
        } else {
          if (std::isfinite(test.hi) && to > x.lo) {
            x.lo = to;
            x.lo_closed = true;
          }
          if (std::isfinite(test.lo) && from <= x.hi) {
            x.hi = from;
            x.hi_open = true;
          }
        }
        holds = !x.empty();
        r.coefficients[static_cast<std::size_t>(a.variable)] += rule.coefficients[f] * a.slope;
      }
      r.intercept += rule.coefficients[f] * a.constant;
    }
    if (holds) out.push_back(std::move(r));
  }
  return RuleSet(std::move(variables), std::move(out));
}

Result<RuleSet> exact_rules(const RuleSet& over_features, const FeatureFunction& features,
                            std::vector<std::string> variables, const std::vector<std::pair<double, double>>& ranges,
                            const std::vector<std::vector<double>>& breakpoints) {
  const std::size_t n = ranges.size();
  if (variables.size() != n || breakpoints.size() != n)
    return Result<RuleSet>::failure("exact rules: one name, range and list of breakpoints per variable");
  // each variable's pieces: its range cut at the breakpoints inside it
  std::vector<std::vector<std::pair<double, double>>> pieces(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::vector<double> cuts{ranges[k].first};
    for (double b : breakpoints[k])
      if (b > ranges[k].first && b < ranges[k].second) cuts.push_back(b);
    cuts.push_back(ranges[k].second);
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    if (cuts.size() == 1) cuts.push_back(cuts.front());  // a bound variable: one point
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) pieces[k].emplace_back(cuts[c], cuts[c + 1]);
  }
  std::vector<RuleSet> sets;
  std::vector<std::size_t> at(n, 0);
  for (;;) {
    std::vector<std::pair<double, double>> box(n);
    for (std::size_t k = 0; k < n; ++k) box[k] = pieces[k][at[k]];
    const auto affine = affine_features(features, box);
    if (!affine) {
      std::string where;
      for (std::size_t k = 0; k < n; ++k)
        where += (k ? ", " : "") + variables[k] + " in [" + std::to_string(box[k].first) + ", " +
                 std::to_string(box[k].second) + "]";
      return Result<RuleSet>::failure("not exact: a feature is not affine in one variable for " + where);
    }
    RuleSet piece = over_free_variables(over_features, *affine, variables, box);
    // pieces are half-open, [lo, hi), but for the last along each variable:
    // at a breakpoint where a formula jumps (an angle's wrap), the rules of
    // both sides would hold, and a merge of one side's action with the other
    // side's would claim a value the models never give
    std::vector<AffineRule> rules = piece.rules();
    for (AffineRule& r : rules)
      for (std::size_t k = 0; k < n; ++k)
        if (at[k] + 1 < pieces[k].size() && r.box[k].hi >= box[k].second) {
          r.box[k].hi = box[k].second;
          r.box[k].hi_open = true;
        }
    sets.emplace_back(variables, std::move(rules));
    std::size_t k = 0;
    while (k < n && ++at[k] == pieces[k].size()) at[k++] = 0;
    if (k == n) break;
  }
  return RuleSet::join(sets);
}

}  // namespace midsize::planning
