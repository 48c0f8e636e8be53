#include "midsize/planning/assertion.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "detail/draws.hpp"

namespace midsize::planning {
namespace {

bool finite(const Pose& p) {
  return std::all_of(p.begin(), p.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

bool subgoal_valid(const LegModels& models, const Pose& start, const Pose& via, const Pose& goal,
                   const std::array<double, 4>& margin) {
  if (models.first_leg_clear && !models.first_leg_clear(start, via)) return false;
  if (!models.succeeds(via, goal)) return false;
  if (std::all_of(margin.begin(), margin.end(), [](double m) { return m == 0; })) return true;
  for (int corner = 0; corner < 16; ++corner) {
    Pose at = via;
    for (int k = 0; k < 4; ++k) at[k] += (corner >> k & 1 ? 1 : -1) * margin[k];
    if (!models.succeeds(at, goal)) return false;
  }
  return true;
}

Result<Assertion> assert_subgoal(const LegModels& models, const Pose& start, const Pose& goal,
                                 const AssertionOptions& o) {
  if (!models.duration || !models.succeeds)
    return Result<Assertion>::failure("subgoal assertion needs the action's duration and failure models");
  if (!finite(start)) return Result<Assertion>::failure("subgoal assertion: the start pose is not finite");
  if (!finite(goal)) return Result<Assertion>::failure("subgoal assertion: the goal pose is not finite");
  const std::vector<Range> ranges(o.ranges.begin(), o.ranges.end());
  if (auto why = range_problem(ranges)) return Result<Assertion>::failure("subgoal assertion: " + *why);
  if (o.optimizer == Optimizer::kAnalytic)
    return Result<Assertion>::failure(
        "subgoal assertion: the analytic minimiser is not exact with the subgoal's x and y free (dist and the "
        "angles are not affine in them, App. C.3.4); use sampling or the genetic algorithm");
  if (!std::all_of(o.margin.begin(), o.margin.end(), [](double m) { return std::isfinite(m) && m >= 0; }))
    return Result<Assertion>::failure("subgoal assertion: the margin must be finite and not negative");
  if (o.optimizer == Optimizer::kSampling && (o.samples < 1 || o.max_draws < o.samples))
    return Result<Assertion>::failure("subgoal assertion: sampling needs 1 <= samples <= max_draws");

  Assertion out;
  out.used = o.optimizer;
  const std::optional<double> direct = models.duration(start, goal);
  ++out.evaluations;
  out.direct_predicted_s = direct.value_or(0.0);
  out.needed = !models.succeeds(start, goal);
  if (!out.needed) {
    out.predicted_s = out.direct_predicted_s;
    return out;
  }
  // Alg. 6: a subgoal is valid only where the second leg is predicted to succeed
  auto succeeds = [&](const Pose& via) { return subgoal_valid(models, start, via, goal, o.margin); };
  auto legs = [&](const Pose& via) -> std::optional<double> {
    if (!succeeds(via)) return std::nullopt;
    const auto first = models.duration(start, via);
    const auto second = models.duration(via, goal);
    out.evaluations += 2;
    if (!first || !second || !std::isfinite(*first + *second)) return std::nullopt;
    return *first + *second;
  };
  auto take = [&](const Pose& via, double t) {
    if (out.found && t >= out.predicted_s) return;
    out.found = true;
    out.subgoal = via;
    out.predicted_s = t;
  };
  if (o.optimizer == Optimizer::kSampling) {
    // the seed's: states drawn until `samples` lie in the region predicted to succeed
    detail::Draws draws(o.seed);
    while (out.valid < static_cast<std::size_t>(o.samples) && out.draws < static_cast<std::size_t>(o.max_draws)) {
      Pose via;
      for (std::size_t k = 0; k < 4; ++k) via[k] = draws.between(o.ranges[k].lo, o.ranges[k].hi);
      ++out.draws;
      if (!succeeds(via)) continue;
      ++out.valid;
      if (const auto t = legs(via)) take(via, *t);
    }
    return out;
  }
  const Objective objective = [&](std::span<const double> x) {
    return legs({x[0], x[1], x[2], x[3]});
  };
  const Result<Optimum> best = genetic_minimize(objective, ranges, o.ga);
  if (!best) return Result<Assertion>::failure(best.error().message());
  if (best->found) take({best->x[0], best->x[1], best->x[2], best->x[3]}, best->value);
  return out;
}

}  // namespace midsize::planning
