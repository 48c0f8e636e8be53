#pragma once
// The experiments' random draws: a chain's generator derives from (master
// seed, chain index) alone, so an episode never depends on which thread,
// job or shard ran its chain. Our own generator (splitmix64), not <random>'s
// distributions, so results do not depend on the standard library.

#include <cstdint>

namespace midsize::experiments::detail {

inline std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The seed of chain `chain` of master seed `seed`: a hash of both.
inline std::uint64_t chain_seed(std::uint64_t seed, std::uint64_t chain) {
  std::uint64_t x = seed ^ (0x6a09e667f3bcc909ULL * (chain + 1));
  splitmix64(x);
  return splitmix64(x);
}

class Draws {
 public:
  Draws(std::uint64_t seed, std::uint64_t chain) : state_(chain_seed(seed, chain) ^ 0xc0ffeeULL) {}
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

}  // namespace midsize::experiments::detail
