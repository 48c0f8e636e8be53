#pragma once
/// Minimising a predicted time over free parameters (the seed's §5.4.3):
/// the genetic algorithm with the seed's settings, and random sampling as
/// the baseline. Both are deterministic from their seed (draws in a fixed
/// order, a generator of our own), so a refinement repeats bit for bit.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "midsize/sim/result.hpp"

namespace midsize::planning {

/// A free parameter's range. A periodic one (an angle in [−π, π)) wraps
/// round when mutated instead of stopping at its ends.
struct Range {
  double lo = 0, hi = 0;
  bool periodic = false;
};

/// The predicted time of a candidate (s), or nothing when the candidate is
/// invalid (an action the models say fails, a goal off the field).
using Objective = std::function<std::optional<double>(std::span<const double> candidate)>;

struct Optimum {
  bool found = false;             // some candidate was valid
  std::vector<double> x;          // the best candidate
  double value = 0;               // its predicted time (s)
  std::size_t evaluations = 0;    // calls of the objective
  int generations = 0;            // the GA's (0 for sampling)
};

/// §5.4.3: elitism 2 %, mutation on the other 98 %, two-point crossover on
/// 65 %, fitness-proportionate selection, 25 individuals per free parameter,
/// stop after 50 generations without a better best or at 500; fitness
/// t_max + t_min − t_c, an invalid candidate 0. The mutation operator is
/// ours (the seed does not give it): each gene of a mutated individual
/// moves with probability 1/(free parameters) — at least one gene always —
/// by a normal step of `mutation_sigma_share` of its range, clamped to the
/// range (wrapped for a periodic one).
struct GaOptions {
  double elite_share = 0.02;
  double crossover_share = 0.65;
  int population_per_parameter = 25;
  int stall_generations = 50;
  int max_generations = 500;
  double mutation_sigma_share = 0.1;
  std::uint64_t seed = 1;
  /// A warm start (not the seed's): these candidates open the first
  /// population (clamped into the ranges; at most its size), the rest drawn
  /// — a bot replanning puts its last plan here.
  std::vector<std::vector<double>> start;
};

/// Refused, naming it, for no free parameter, an empty or inverted range, a
/// non-finite bound or bad options.
Result<Optimum> genetic_minimize(const Objective& objective, const std::vector<Range>& ranges,
                                 const GaOptions& options = {});

/// The baseline: `samples` candidates drawn uniformly from the ranges, the best kept.
Result<Optimum> sample_minimize(const Objective& objective, const std::vector<Range>& ranges, int samples = 1000,
                                std::uint64_t seed = 1);

/// Why `ranges` cannot be searched, or nothing.
std::optional<std::string> range_problem(const std::vector<Range>& ranges);

}  // namespace midsize::planning
