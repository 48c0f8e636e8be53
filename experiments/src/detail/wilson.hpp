#pragma once
// Wilson's score interval of a share at 95 %: the oracle's and Chapter 7's
// rates of decisions ("chose the quickest") carry it.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace midsize::experiments::detail {

/// [low, high] of the share hits / n; [0, 1] when there is nothing to count.
inline std::pair<double, double> wilson95(std::uint64_t hits, std::uint64_t n) {
  if (n == 0) return {0.0, 1.0};
  const double z = 1.959963984540054;  // the standard normal's 97.5 % quantile
  const double p = static_cast<double>(hits) / static_cast<double>(n);
  const double nn = static_cast<double>(n), d = 1 + z * z / nn;
  const double centre = (p + z * z / (2 * nn)) / d;
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / d;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace midsize::experiments::detail
