#pragma once
// Deterministic random numbers. xoshiro256** seeded through splitmix64, with our own normal
// sampler, so the same seed gives the same numbers on every platform and standard library
// (std::normal_distribution is implementation-defined).
#include <array>
#include <cstdint>
#include <string_view>

namespace fusionmap {

/// The standard normal quantile at (i + 0.5) / 65536 (|value| <= 4.33): a normal draw from 16
/// uniform random bits, by table. A 64-bit draw gives four, for the camera's per-pixel noise
/// (10^6 draws per frame), where the polar method's logarithm would dominate the frame's cost.
/// Index the table with the bits; fetch it once for a loop of many draws.
const std::array<float, 65536>& normal_table_u16();
inline float normal_from_u16(uint16_t bits) { return normal_table_u16()[bits]; }

class Rng {
 public:
  /// A generator for one named stream of a run: each simulated sensor gets its own stream, so
  /// changing one sensor's settings does not change another's noise.
  Rng(uint64_t seed, std::string_view stream);
  explicit Rng(uint64_t seed);

  // Inline: the camera simulator draws several per pixel.
  uint64_t next_u64() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Marsaglia polar method).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    return normal_pair();
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  bool bernoulli(double p) { return uniform() < p; }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  /// Draws two normals: returns one, keeps the other as the spare.
  double normal_pair();

  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace fusionmap
