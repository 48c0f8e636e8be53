#pragma once
/// Action sequences with free parameters (the seed's Fig. 5.10) and their
/// refinement: the values of the free parameters that minimise the summed
/// predicted time of the first `horizon` actions.
///
/// Each action names the parameters its model is called with by id; an id
/// shared by two actions is one value (the approach's goal heading φ_g is
/// the dribble's start heading φ: one id). An id is bound (a value) or free
/// (a range) — never both, never neither. An action's time comes from its
/// `predict` over its parameters' values (any model, e.g. a learned tree
/// through the action's features), and optionally from a rule set over the
/// sequence's free ids, when its time is affine in them within each rule's
/// box (App. C.3.4): then the analytic minimiser is exact for the horizon
/// and used; otherwise the genetic algorithm is.

#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "midsize/planning/optimize.hpp"
#include "midsize/planning/rule_set.hpp"

namespace midsize::planning {

struct Step {
  std::string action;         // its name, for people ("goToPose", "dribbleBall")
  std::vector<int> parameters;  // the ids its model takes, in its order
  /// Its predicted time (s) for its parameters' values, in `parameters`'
  /// order; nothing: the action would fail there (an invalid candidate).
  std::function<std::optional<double>(std::span<const double>)> predict;
  /// Its time as rules over the sequence's free ids (variables named by the
  /// ids, in ascending order of id), where that is exact; else empty.
  std::optional<RuleSet> rules;
};

struct Sequence {
  std::map<int, double> bound;  // id → value
  std::map<int, Range> free;    // id → range
  std::vector<Step> steps;
};

enum class Optimizer { kAnalytic, kGenetic, kSampling };
const char* name(Optimizer optimizer);

struct RefineOptions {
  /// The optimiser asked for; kAnalytic falls back to kGenetic where a step
  /// in the horizon has no exact rule set (the result says which ran).
  Optimizer optimizer = Optimizer::kAnalytic;
  GaOptions ga;
  int samples = 1000;
  std::uint64_t sampling_seed = 1;
};

struct Refinement {
  Optimizer used = Optimizer::kGenetic;
  bool found = false;                 // some valid choice exists
  std::map<int, double> values;       // the free ids the horizon's actions take, chosen
  double predicted_s = 0;             // the horizon's summed predicted time with them
  std::vector<double> step_predicted_s;  // each action's, in the horizon
  std::size_t evaluations = 0;
  std::size_t merged_rules = 0;       // analytic: the merged rule set's size
};

/// Why a sequence cannot be refined (an id neither bound nor free, or both;
/// an empty or inverted range; an action without a model; a rule set over
/// other variables), or nothing.
std::optional<std::string> sequence_problem(const Sequence& sequence);

/// Chooses the free ids of the first `horizon` actions (h = 1: greedy, the
/// first alone) to minimise their summed predicted time. Refused, with the
/// reason, for a bad sequence or a horizon < 1.
Result<Refinement> refine(const Sequence& sequence, int horizon, const RefineOptions& options = {});

/// The summed predicted time of the first `horizon` actions with the free
/// ids at `values` (missing ones: nothing); nothing when an action fails.
std::optional<double> predicted_time(const Sequence& sequence, int horizon, const std::map<int, double>& values);

}  // namespace midsize::planning
