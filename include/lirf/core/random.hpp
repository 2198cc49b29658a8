#pragma once
// One explicit random source. The engine is the standard mt19937_64; the transforms to uniform
// and normal variates are written here because std::*_distribution results differ between
// standard libraries, and a seed must give the same numbers everywhere.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string_view>

#include "lirf/core/error.hpp"

namespace lirf {

class Rng {
 public:
  using result_type = std::uint64_t;
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t bits() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), without modulo bias.
  std::uint64_t index(std::uint64_t n) {
    require(n > 0, "Rng::index", "range must be non-empty", n);
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t r;
    do r = engine_(); while (r >= limit);
    return r % n;
  }
  // Standard normal by Box-Muller; both variates of a pair are used.
  double normal() {
    if (has_spare_) { has_spare_ = false; return spare_; }
    double u1;
    do u1 = uniform(); while (u1 <= 0.0);
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }
  bool bernoulli(double p) { return uniform() < p; }
  // An independent stream derived from this one (e.g. one per evaluation episode).
  Rng split() { return Rng(engine_() ^ 0x9E3779B97F4A7C15ull); }

  static constexpr std::uint64_t min() { return 0; }
  static constexpr std::uint64_t max() { return UINT64_MAX; }
  std::uint64_t operator()() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// The seed of the stream called `name` in a run seeded with `seed` (e.g. "gaifo", "eval"): a
// programme draws each of its parts from its own stream, so adding a part or drawing more in one
// changes no other part's numbers. FNV-1a of the name, then SplitMix64's finaliser of the sum.
inline std::uint64_t derive_seed(std::uint64_t seed, std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (h | 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace lirf
