#pragma once
// Deterministic random numbers. xoshiro256** seeded through splitmix64, with our own normal
// sampler, so the same seed gives the same numbers on every platform and standard library
// (std::normal_distribution is implementation-defined).
#include <cstdint>
#include <string_view>

namespace fusionmap {

class Rng {
 public:
  /// A generator for one named stream of a run: each simulated sensor gets its own stream, so
  /// changing one sensor's settings does not change another's noise.
  Rng(uint64_t seed, std::string_view stream);
  explicit Rng(uint64_t seed);

  uint64_t next_u64();
  /// Uniform in [0, 1).
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Marsaglia polar method).
  double normal();
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  bool bernoulli(double p) { return uniform() < p; }

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace fusionmap
