#pragma once
/// Match series with statistics (docs/experiments.md, "Match series"):
/// what one recorded match says about its teams — the score, the
/// coordination figures of `midsize-replay eval` and the oracle, and the
/// intervals from a free ball to possession and to a shot — and what a
/// series of them says, pooled, with 95 % intervals; two series compared
/// with a named test (Mann–Whitney U, two-sided, normal approximation
/// with tie and continuity corrections).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "midsize/replay/eval.hpp"
#include "midsize/wire/log.hpp"

namespace midsize::experiments {

/// One match's figures, per team (0, 1).
struct MatchFigures {
  std::uint64_t seed = 0;
  std::string log_path;
  std::string teams[2];
  int goals[2] = {0, 0};
  double duration_s = 0;
  double single_interceptor_rate[2] = {0, 0};
  double agreement_rate[2] = {0, 0};
  double switches_per_min[2] = {0, 0};
  double quickest_rate[2] = {-1, -1};  // -1: no oracle report
  /// Free-ball stretches of running play (the ball free as eval has it)
  /// that ended in a possession: each one's length (s), by the team that won
  /// the ball; stretches a stoppage ended are not intervals (`stretches_stopped`).
  std::vector<double> to_possession_s[2];
  /// Of those, the ones the winning team turned into a shot before the next
  /// stoppage or loss of the ball: the time from the free ball to the shot (s).
  /// A shot: the ball sped up by at least 1 m/s in a cycle at a touch of the
  /// team's robot, rolling toward the opponents' goal mouth (±0.5 m).
  std::vector<double> to_shot_s[2];
  /// Balls the team's robots pushed away: a possession shorter than 0.5 s
  /// that ended with the ball free in running play, the ball never faster
  /// than 2.5 m/s meanwhile (a kick is faster) — an approach that bumped it.
  int pushed_away[2] = {0, 0};
  int stretches_stopped = 0;
};

/// The figures of a recording; `e` its evaluation (with the oracle's report joined, if any).
MatchFigures match_figures(wire::LogReader& log, const replay::MatchEvaluation& e, std::uint64_t seed);

/// A mean with its 95 % interval (Student's t), and the median.
struct Interval {
  std::size_t n = 0;
  double mean = 0, lo = 0, hi = 0, median = 0;
};
Interval interval95(const std::vector<double>& values);

/// Mann–Whitney U of two samples: U of `a`, z, the two-sided p (normal
/// approximation, tie-corrected variance, continuity correction).
struct MannWhitney {
  std::size_t n_a = 0, n_b = 0;
  double u = 0, z = 0, p = 1;
};
MannWhitney mann_whitney(const std::vector<double>& a, const std::vector<double>& b);

/// A series' report: per match and pooled (per team and both teams), and
/// with `b` a second series (the same seeds under other options) compared
/// measure by measure. `labels` names the series.
nlohmann::json series_json(const std::vector<std::string>& labels, const std::vector<std::vector<MatchFigures>>& series);
/// The same for people: a table per series, and the comparison.
std::string series_text(const nlohmann::json& report);

}  // namespace midsize::experiments
