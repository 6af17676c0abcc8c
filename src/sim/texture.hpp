#pragma once
// Procedural, seeded surface patterns for the renderer. A pattern is a function of the face's
// metric coordinates, so it is identical from any viewpoint and on every run. Detail finer than a
// pixel's footprint on the surface is faded to its mean (a cheap pre-filter against aliasing,
// which would otherwise create features that flicker from frame to frame).
#include <Eigen/Core>
#include <array>
#include <climits>
#include <cstdint>

#include "sim/world.hpp"

namespace fusionmap {

class TextureSampler {
 public:
  explicit TextureSampler(const Texture& t);

  /// The lattice values of the cells last sampled, one per octave: neighbouring pixels mostly
  /// fall in the same cells, whose four hashed corners are then not hashed again. The result is
  /// the same with or without it. One per thread (a renderer's row loop).
  struct LatticeCache {
    struct Entry {
      int64_t i = INT64_MIN, j = 0;
      uint64_t salt = 0;
      float v00 = 0, v10 = 0, v01 = 0, v11 = 0;
    };
    std::array<Entry, 16> entries;
  };

  /// Albedo (RGB, 0..1) at face coordinates (u, v) in metres, for a pixel footprint of
  /// `footprint_m` on the surface.
  Eigen::Vector3f albedo(double u, double v, double footprint_m, LatticeCache* cache = nullptr) const;

 private:
  enum class Kind { kNoise, kChecker, kStripes, kPlain };
  /// Fractal value noise in [0, 1], mean 0.5, with octaves from `scale` downwards; octave k uses
  /// the cache's entry first_entry + k.
  float fractal_noise(double u, double v, double scale, int octaves, double footprint_m, uint64_t salt,
                      LatticeCache* cache, int first_entry) const;
  float value_noise(double u, double v, uint64_t salt, LatticeCache::Entry* cache) const;

  Kind kind_;
  uint64_t seed_;
  double scale_m_;
  Eigen::Vector3f rgb_;
};

}  // namespace fusionmap
