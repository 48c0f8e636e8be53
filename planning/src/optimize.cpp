#include "midsize/planning/optimize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "detail/draws.hpp"

namespace midsize::planning {
namespace {

using detail::Draws;

double into_range(double v, const Range& r) {
  if (r.hi <= r.lo) return r.lo;
  if (!r.periodic) return std::clamp(v, r.lo, r.hi);
  const double span = r.hi - r.lo;
  double w = std::fmod(v - r.lo, span);
  if (w < 0) w += span;
  return r.lo + w;
}

struct Scored {
  std::vector<double> genes;
  std::optional<double> time;
};

}  // namespace

std::optional<std::string> range_problem(const std::vector<Range>& ranges) {
  if (ranges.empty()) return std::string("no free parameter to optimise");
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const Range& r = ranges[k];
    if (!std::isfinite(r.lo) || !std::isfinite(r.hi))
      return "free parameter " + std::to_string(k) + ": its range must be finite";
    if (r.hi < r.lo)
      return "free parameter " + std::to_string(k) + ": its range is inverted (" + std::to_string(r.lo) + " > " +
             std::to_string(r.hi) + ")";
    if (r.periodic && !(r.hi > r.lo)) return "free parameter " + std::to_string(k) + ": a periodic range is empty";
  }
  return std::nullopt;
}

Result<Optimum> sample_minimize(const Objective& objective, const std::vector<Range>& ranges, int samples,
                                std::uint64_t seed) {
  if (auto why = range_problem(ranges)) return Result<Optimum>::failure(*why);
  if (samples < 1) return Result<Optimum>::failure("sampling needs at least one sample");
  Draws draws(seed);
  Optimum best;
  std::vector<double> x(ranges.size());
  for (int s = 0; s < samples; ++s) {
    for (std::size_t k = 0; k < ranges.size(); ++k) x[k] = draws.between(ranges[k].lo, ranges[k].hi);
    const std::optional<double> t = objective(x);
    ++best.evaluations;
    if (t && std::isfinite(*t) && (!best.found || *t < best.value)) {
      best.found = true;
      best.x = x;
      best.value = *t;
    }
  }
  return best;
}

Result<Optimum> genetic_minimize(const Objective& objective, const std::vector<Range>& ranges,
                                 const GaOptions& o) {
  if (auto why = range_problem(ranges)) return Result<Optimum>::failure(*why);
  if (!(o.elite_share >= 0 && o.elite_share < 1) || !(o.crossover_share >= 0 && o.crossover_share <= 1) ||
      o.population_per_parameter < 2 || o.stall_generations < 1 || o.max_generations < 1 ||
      !(o.mutation_sigma_share > 0))
    return Result<Optimum>::failure("genetic algorithm: an option is out of its range");
  for (const std::vector<double>& x : o.start)
    if (x.size() != ranges.size() || !std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); }))
      return Result<Optimum>::failure("genetic algorithm: a start candidate needs " + std::to_string(ranges.size()) +
                                      " finite values");
  const std::size_t genes = ranges.size();
  const std::size_t size = genes * static_cast<std::size_t>(o.population_per_parameter);
  const std::size_t elites =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(o.elite_share * static_cast<double>(size))));
  Draws draws(o.seed);
  Optimum best;

  auto evaluate = [&](Scored& s) {
    s.time = objective(s.genes);
    ++best.evaluations;
    if (s.time && !std::isfinite(*s.time)) s.time.reset();
    if (s.time && (!best.found || *s.time < best.value)) {
      best.found = true;
      best.x = s.genes;
      best.value = *s.time;
      return true;
    }
    return false;
  };
  std::vector<Scored> population(size);
  for (std::size_t i = 0; i < size; ++i) {
    Scored& s = population[i];
    s.genes.resize(genes);
    if (i < o.start.size()) {  // a warm start: a known candidate, into the ranges
      for (std::size_t k = 0; k < genes; ++k) s.genes[k] = into_range(o.start[i][k], ranges[k]);
    } else {
      for (std::size_t k = 0; k < genes; ++k) s.genes[k] = draws.between(ranges[k].lo, ranges[k].hi);
    }
    evaluate(s);
  }
  int stalled = 0;
  for (best.generations = 1; best.generations < o.max_generations && stalled < o.stall_generations;
       ++best.generations) {
    // fitness t_max + t_min − t_c: the fastest fittest, never negative; invalid 0
    double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
    for (const Scored& s : population) {
      if (!s.time) continue;
      t_min = std::min(t_min, *s.time);
      t_max = std::max(t_max, *s.time);
    }
    std::vector<double> fitness(size, 0.0);
    double total = 0;
    for (std::size_t i = 0; i < size; ++i) {
      if (population[i].time) fitness[i] = t_max + t_min - *population[i].time;
      total += fitness[i];
    }
    auto select = [&]() -> const Scored& {  // fitness-proportionate (uniform when all are equal or invalid)
      if (!(total > 0)) return population[draws.below(size)];
      double at = draws.unit() * total;
      for (std::size_t i = 0; i < size; ++i) {
        at -= fitness[i];
        if (at < 0) return population[i];
      }
      return population.back();
    };
    // the elite passes unchanged, in order of time (ties by index: deterministic)
    std::vector<std::size_t> order(size);
    for (std::size_t i = 0; i < size; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const Scored &x = population[a], &y = population[b];
      if (x.time.has_value() != y.time.has_value()) return x.time.has_value();
      return x.time && *x.time < *y.time;
    });
    std::vector<Scored> next;
    next.reserve(size);
    for (std::size_t e = 0; e < elites; ++e) next.push_back(population[order[e]]);
    while (next.size() < size) {
      Scored a = select(), b = select();
      if (draws.unit() < o.crossover_share && genes > 1) {
        // two-point crossover: the genes between two cuts change places
        std::size_t c1 = draws.below(genes + 1), c2 = draws.below(genes + 1);
        if (c1 > c2) std::swap(c1, c2);
        for (std::size_t k = c1; k < c2; ++k) std::swap(a.genes[k], b.genes[k]);
      }
      for (Scored* child : {&a, &b}) {
        if (next.size() >= size) break;
        // every non-elite individual is mutated (the seed's 98 %)
        const std::size_t always = draws.below(genes);
        for (std::size_t k = 0; k < genes; ++k) {
          const bool moves = k == always || draws.unit() < 1.0 / static_cast<double>(genes);
          if (!moves) continue;
          const double sigma = o.mutation_sigma_share * (ranges[k].hi - ranges[k].lo);
          child->genes[k] = into_range(child->genes[k] + sigma * draws.normal(), ranges[k]);
        }
        next.push_back(std::move(*child));
      }
    }
    bool improved = false;
    for (std::size_t i = elites; i < size; ++i) improved = evaluate(next[i]) || improved;
    stalled = improved ? 0 : stalled + 1;
    population = std::move(next);
  }
  return best;
}

}  // namespace midsize::planning
