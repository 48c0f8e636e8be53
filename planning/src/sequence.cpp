#include "midsize/planning/sequence.hpp"

#include <algorithm>
#include <set>

namespace midsize::planning {

const char* name(Optimizer optimizer) {
  switch (optimizer) {
    case Optimizer::kAnalytic: return "analytic";
    case Optimizer::kGenetic: return "genetic";
    case Optimizer::kSampling: return "sampling";
  }
  return "?";
}

std::optional<std::string> sequence_problem(const Sequence& s) {
  if (s.steps.empty()) return std::string("the sequence has no action");
  for (const auto& [id, range] : s.free) {
    if (s.bound.count(id)) return "parameter " + std::to_string(id) + " is both bound and free";
    if (auto why = range_problem({range})) return "parameter " + std::to_string(id) + ": " + why->substr(why->find(':') + 2);
  }
  std::vector<std::string> free_names;
  for (const auto& entry : s.free) free_names.push_back(std::to_string(entry.first));
  for (std::size_t k = 0; k < s.steps.size(); ++k) {
    const Step& step = s.steps[k];
    const std::string who = "action " + std::to_string(k + 1) + " (" + step.action + ")";
    if (!step.predict) return who + " has no model to predict its time";
    for (int id : step.parameters) {
      if (!s.bound.count(id) && !s.free.count(id))
        return who + ": parameter " + std::to_string(id) + " is neither bound nor free";
    }
    if (step.rules && step.rules->variables() != free_names)
      return who + ": its rule set is not over the sequence's free parameters";
  }
  return std::nullopt;
}

namespace {

/// The free ids the first `horizon` actions take, ascending.
std::vector<int> free_ids_of(const Sequence& s, int horizon) {
  std::set<int> ids;
  for (int k = 0; k < horizon; ++k)
    for (int id : s.steps[static_cast<std::size_t>(k)].parameters)
      if (s.free.count(id)) ids.insert(id);
  return {ids.begin(), ids.end()};
}

std::optional<double> step_time(const Sequence& s, const Step& step, const std::map<int, double>& values) {
  std::vector<double> args;
  args.reserve(step.parameters.size());
  for (int id : step.parameters) {
    if (const auto b = s.bound.find(id); b != s.bound.end()) {
      args.push_back(b->second);
    } else if (const auto v = values.find(id); v != values.end()) {
      args.push_back(v->second);
    } else {
      return std::nullopt;
    }
  }
  return step.predict(args);
}

}  // namespace

std::optional<double> predicted_time(const Sequence& s, int horizon, const std::map<int, double>& values) {
  double sum = 0;
  for (int k = 0; k < horizon; ++k) {
    const auto t = step_time(s, s.steps[static_cast<std::size_t>(k)], values);
    if (!t) return std::nullopt;
    sum += *t;
  }
  return sum;
}

Result<Refinement> refine(const Sequence& s, int horizon, const RefineOptions& o) {
  if (auto why = sequence_problem(s)) return Result<Refinement>::failure(*why);
  if (horizon < 1) return Result<Refinement>::failure("the horizon must be at least 1, not " + std::to_string(horizon));
  horizon = std::min<int>(horizon, static_cast<int>(s.steps.size()));
  const std::vector<int> ids = free_ids_of(s, horizon);
  Refinement out;
  auto finish = [&](const std::vector<double>& x) {
    for (std::size_t k = 0; k < ids.size(); ++k) out.values[ids[k]] = x[k];
    for (int k = 0; k < horizon; ++k) {
      const auto t = step_time(s, s.steps[static_cast<std::size_t>(k)], out.values);
      out.step_predicted_s.push_back(t.value_or(0.0));
    }
    const auto total = predicted_time(s, horizon, out.values);
    out.found = total.has_value();
    out.predicted_s = total.value_or(0.0);
  };
  if (ids.empty()) {  // nothing to choose: the horizon's time as it stands
    out.used = o.optimizer;
    finish({});
    return out;
  }
  std::vector<Range> ranges;
  for (int id : ids) ranges.push_back(s.free.at(id));

  // analytic: exact where every action of the horizon has its rule set
  bool exact = o.optimizer == Optimizer::kAnalytic;
  for (int k = 0; k < horizon && exact; ++k) exact = s.steps[static_cast<std::size_t>(k)].rules.has_value();
  if (exact) {
    // the rule sets are over all free ids; ids outside the horizon are held anywhere in range
    RuleSet sum = *s.steps[0].rules;
    for (int k = 1; k < horizon; ++k) {
      auto merged = RuleSet::merge(sum, *s.steps[static_cast<std::size_t>(k)].rules);
      if (!merged) return Result<Refinement>::failure(merged.error().message());
      sum = std::move(*merged);
    }
    std::vector<std::pair<double, double>> all;
    for (const auto& [id, r] : s.free) all.emplace_back(r.lo, r.hi);
    out.used = Optimizer::kAnalytic;
    out.merged_rules = sum.rules().size();
    const auto m = sum.minimize(all);
    if (!m) return out;  // no rule meets the ranges: nothing valid
    std::vector<double> x;
    std::size_t at = 0;
    for (const auto& [id, r] : s.free) {
      if (std::find(ids.begin(), ids.end(), id) != ids.end()) x.push_back(m->x[at]);
      ++at;
    }
    finish(x);
    return out;
  }
  // each action's arguments, gathered once: a bound value, or where in the
  // candidate its free id lies — the optimisers call this thousands of times
  struct Argument {
    double bound = 0;
    int from_candidate = -1;
  };
  std::vector<std::vector<Argument>> arguments(static_cast<std::size_t>(horizon));
  for (int k = 0; k < horizon; ++k)
    for (int id : s.steps[static_cast<std::size_t>(k)].parameters) {
      Argument a;
      if (const auto b = s.bound.find(id); b != s.bound.end()) a.bound = b->second;
      else a.from_candidate = static_cast<int>(std::find(ids.begin(), ids.end(), id) - ids.begin());
      arguments[static_cast<std::size_t>(k)].push_back(a);
    }
  std::vector<double> args;
  const Objective objective = [&](std::span<const double> x) -> std::optional<double> {
    double sum = 0;
    for (int k = 0; k < horizon; ++k) {
      args.clear();
      for (const Argument& a : arguments[static_cast<std::size_t>(k)])
        args.push_back(a.from_candidate < 0 ? a.bound : x[static_cast<std::size_t>(a.from_candidate)]);
      const auto t = s.steps[static_cast<std::size_t>(k)].predict(args);
      if (!t) return std::nullopt;
      sum += *t;
    }
    return sum;
  };
  const Result<Optimum> best = o.optimizer == Optimizer::kSampling
                                   ? sample_minimize(objective, ranges, o.samples, o.sampling_seed)
                                   : genetic_minimize(objective, ranges, o.ga);
  if (!best) return Result<Refinement>::failure(best.error().message());
  out.used = o.optimizer == Optimizer::kSampling ? Optimizer::kSampling : Optimizer::kGenetic;
  out.evaluations = best->evaluations;
  if (!best->found) return out;
  finish(best->x);
  return out;
}

}  // namespace midsize::planning
