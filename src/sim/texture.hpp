#pragma once
// Procedural, seeded surface patterns for the renderer. A pattern is a function of the face's
// metric coordinates, so it is identical from any viewpoint and on every run. Detail finer than a
// pixel's footprint on the surface is faded to its mean (a cheap pre-filter against aliasing,
// which would otherwise create features that flicker from frame to frame).
#include <Eigen/Core>

#include "sim/world.hpp"

namespace fusionmap {

class TextureSampler {
 public:
  explicit TextureSampler(const Texture& t);

  /// Albedo (RGB, 0..1) at face coordinates (u, v) in metres, for a pixel footprint of
  /// `footprint_m` on the surface.
  Eigen::Vector3f albedo(double u, double v, double footprint_m) const;

 private:
  enum class Kind { kNoise, kChecker, kStripes, kPlain };
  /// Fractal value noise in [0, 1], mean 0.5, with octaves from `scale` downwards.
  float fractal_noise(double u, double v, double scale, int octaves, double footprint_m, uint64_t salt) const;
  float value_noise(double u, double v, uint64_t salt) const;

  Kind kind_;
  uint64_t seed_;
  double scale_m_;
  Eigen::Vector3f rgb_;
};

}  // namespace fusionmap
