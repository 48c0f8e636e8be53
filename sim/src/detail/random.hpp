#pragma once
// The generators of the random streams (midsize/sim/random_streams.hpp names
// every stream and its derivation); ours, not <random>'s distributions, so
// that results do not depend on the standard library.

#include <cmath>
#include <cstdint>
#include <numbers>

#include "midsize/sim/random_streams.hpp"

namespace midsize::sim::detail {

/// xoshiro256** with a Box-Muller normal transform.
class Rng {
 public:
  Rng() : Rng(0, Stream::kBenchmark) {}
  /// The generator of stream `s` (+ index) of the master seed (random_streams.hpp).
  Rng(std::uint64_t master_seed, Stream s, std::uint64_t index = 0) {
    std::uint64_t x = stream_state(master_seed, s, index);
    for (auto& w : s_) w = splitmix64(x);
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Standard normal, by the ziggurat method (Marsaglia and Tsang, 2000):
  /// about ten times cheaper than Box-Muller, which matters at a few
  /// hundred draws per control cycle.
  double normal();

  /// Exponential with the given mean.
  double exponential(double mean) { return -mean * std::log(1.0 - uniform()); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

/// Ziggurat tables for the half-normal density exp(-x^2/2), 128 layers.
struct ZigguratTables {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;       // start of the tail
  static constexpr double kV = 9.91256303526217e-3;  // area of each layer
  double x[kLayers + 1];  // layer edges, x[0] the base strip's pseudo-width, x[1] = kR, x[128] = 0
  double f[kLayers + 1];  // density at each edge
  ZigguratTables() {
    f[0] = 0.0;
    x[0] = kV / std::exp(-0.5 * kR * kR);
    x[1] = kR;
    f[1] = std::exp(-0.5 * kR * kR);
    for (int i = 1; i < kLayers; ++i) {
      const double next = kV / x[i] + f[i];
      x[i + 1] = next >= 1.0 ? 0.0 : std::sqrt(-2.0 * std::log(next));
      f[i + 1] = std::exp(-0.5 * x[i + 1] * x[i + 1]);
    }
    x[kLayers] = 0.0;
    f[kLayers] = 1.0;
  }
};

inline const ZigguratTables& ziggurat_tables() {
  static const ZigguratTables tables;
  return tables;
}

inline double Rng::normal() {
  const ZigguratTables& z = ziggurat_tables();
  for (;;) {
    const std::uint64_t bits = next();
    const int layer = static_cast<int>(bits & 127u);
    const double sign = (bits & 128u) != 0 ? -1.0 : 1.0;
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;  // [0, 1)
    const double x = u * z.x[layer];
    if (x < z.x[layer + 1]) return sign * x;  // wholly under the curve
    if (layer == 0) {
      // the tail beyond R
      double a, b;
      do {
        a = -std::log(1.0 - uniform()) / ZigguratTables::kR;
        b = -std::log(1.0 - uniform());
      } while (2.0 * b < a * a);
      return sign * (ZigguratTables::kR + a);
    }
    const double y = z.f[layer] + uniform() * (z.f[layer + 1] - z.f[layer]);
    if (y < std::exp(-0.5 * x * x)) return sign * x;
  }
}

/// A first-order Gauss-Markov (Ornstein-Uhlenbeck) error with stationary sigma
/// and correlation time tau, advanced exactly over any time step, so it can be
/// updated lazily (only when the error is read) without changing its law.
class GaussMarkov {
 public:
  /// rho = exp(-dt / tau) and sqrt(1 - rho^2), memoised: nearly every
  /// update spans exactly one control cycle.
  struct Decay {
    double rho;
    double innovation;
  };
  static Decay decay(double tau, double dt) {
    thread_local double last_tau = -1.0, last_dt = -1.0;
    thread_local Decay last{0.0, 1.0};
    if (tau != last_tau || dt != last_dt) {
      const double rho = tau > 0.0 ? std::exp(-dt / tau) : 0.0;
      last = {rho, std::sqrt(1.0 - rho * rho)};
      last_tau = tau;
      last_dt = dt;
    }
    return last;
  }

  void reset(Rng& rng, double sigma) {
    value_ = sigma * rng.normal();
    initialised_ = true;
  }
  bool initialised() const { return initialised_; }
  double value() const { return value_; }
  /// Advances by dt >= 0 seconds and returns the new error.
  double advance(Rng& rng, double sigma, double tau, double dt) {
    if (!initialised_) {
      reset(rng, sigma);
      return value_;
    }
    const Decay d = decay(tau, dt);
    value_ = d.rho * value_ + sigma * d.innovation * rng.normal();
    return value_;
  }

 private:
  double value_ = 0.0;
  bool initialised_ = false;
};

}  // namespace midsize::sim::detail
