#include "sim/texture.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fusionmap {

namespace {

uint64_t mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// A repeatable value in [0, 1) for a lattice point (a 32-bit integer hash: fast, and plenty for texture).
float lattice(int64_t i, int64_t j, uint64_t salt) {
  uint32_t h = static_cast<uint32_t>(i) * 0x27d4eb2dU ^ static_cast<uint32_t>(j) * 0x165667b1U ^ static_cast<uint32_t>(salt);
  h ^= h >> 15;
  h *= 0x2c1b3c6dU;
  h ^= h >> 12;
  h *= 0x297a2d39U;
  h ^= h >> 15;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

/// floor() without a library call on baseline x86-64 (no SSE4.1 round instruction).
int64_t fast_floor(double x) {
  const auto i = static_cast<int64_t>(x);
  return x < static_cast<double>(i) ? i - 1 : i;
}

float smooth(float x) { return x * x * (3.0f - 2.0f * x); }

/// Contrast stretch of a noise value around its mean 0.5, kept in [0, 1]: blotches with edges.
float detail(float n) { return std::clamp(0.5f + 2.0f * (n - 0.5f), 0.0f, 1.0f); }

/// 1 while `footprint` is well below the wavelength, fading to 0 as they meet (`inv_wavelength`:
/// its reciprocal, as the callers have it).
float detail_weight_inv(double inv_wavelength, double footprint) {
  const double r = footprint * inv_wavelength;
  if (r <= 0.25) return 1.0f;
  if (r >= 0.5) return 0.0f;
  return smooth(static_cast<float>((0.5 - r) * 4.0));
}
float detail_weight(double wavelength, double footprint) { return detail_weight_inv(1.0 / wavelength, footprint); }

}  // namespace

TextureSampler::TextureSampler(const Texture& t) : seed_(mix(t.seed)), scale_m_(t.scale_m), rgb_(t.rgb.cast<float>()) {
  if (t.kind == "noise") kind_ = Kind::kNoise;
  else if (t.kind == "checker") kind_ = Kind::kChecker;
  else if (t.kind == "stripes") kind_ = Kind::kStripes;
  else if (t.kind == "plain") kind_ = Kind::kPlain;
  else throw Error("texture kind '" + t.kind + "' is not one of noise, checker, stripes, plain");
  if (!(t.scale_m > 0)) throw Error("texture scale_m must be > 0");
}

float TextureSampler::value_noise(double u, double v, uint64_t salt, LatticeCache::Entry* c) const {
  const int64_t i = fast_floor(u), j = fast_floor(v);
  const auto fu = static_cast<double>(i), fv = static_cast<double>(j);
  const float a = smooth(static_cast<float>(u - fu)), b = smooth(static_cast<float>(v - fv));
  if (c && !(c->i == i && c->j == j && c->salt == salt)) {
    *c = {i, j, salt, lattice(i, j, salt), lattice(i + 1, j, salt), lattice(i, j + 1, salt), lattice(i + 1, j + 1, salt)};
  }
  const float v00 = c ? c->v00 : lattice(i, j, salt), v10 = c ? c->v10 : lattice(i + 1, j, salt);
  const float v01 = c ? c->v01 : lattice(i, j + 1, salt), v11 = c ? c->v11 : lattice(i + 1, j + 1, salt);
  return (v00 + a * (v10 - v00)) + b * ((v01 + a * (v11 - v01)) - (v00 + a * (v10 - v00)));
}

float TextureSampler::fractal_noise(double u, double v, double scale, int octaves, double footprint, uint64_t salt,
                                    LatticeCache* cache, int first_entry) const {
  float sum = 0.0f, norm = 0.0f, amp = 1.0f;
  // The octaves' wavelengths halve: their reciprocals double (exactly), one division in all.
  double inv_scale = 1.0 / scale;
  for (int k = 0; k < octaves; ++k, inv_scale *= 2.0, amp *= 0.7f) {
    const float w = detail_weight_inv(inv_scale, footprint);
    norm += amp;
    if (w == 0.0f) {
      sum += amp * 0.5f;
      continue;
    }
    const float n = value_noise(u * inv_scale, v * inv_scale, salt + 0x1000 * static_cast<uint64_t>(k),
                                cache ? &cache->entries[first_entry + k] : nullptr);
    sum += amp * (0.5f + w * (n - 0.5f));
  }
  return sum / norm;
}

Eigen::Vector3f TextureSampler::albedo(double u, double v, double footprint, LatticeCache* cache) const {
  float shade = 1.0f;
  Eigen::Vector3f tint = Eigen::Vector3f::Ones();
  switch (kind_) {
    case Kind::kPlain:
      break;
    case Kind::kNoise: {
      const float n = fractal_noise(u, v, scale_m_, 5, footprint, seed_, cache, 0);
      // Strong contrast, stretched around the mean so blobs have corners ORB can find.
      shade = std::clamp(0.5f + 2.2f * (n - 0.5f), 0.05f, 1.0f) * 1.3f;
      const float h = fractal_noise(u, v, 2.0 * scale_m_, 2, footprint, seed_ ^ 0xabcdefULL, cache, 8);
      tint = Eigen::Vector3f(0.8f + 0.4f * h, 1.0f, 1.2f - 0.4f * h);
      break;
    }
    case Kind::kChecker: {
      const bool odd = (fast_floor(u / scale_m_) + fast_floor(v / scale_m_)) & 1;
      const float w = detail_weight(2.0 * scale_m_, footprint);
      shade = 0.75f + w * (odd ? 0.3f : -0.3f);
      shade *= 0.45f + 1.1f * detail(fractal_noise(u, v, scale_m_ / 3.0, 4, footprint, seed_, cache, 0));
      break;
    }
    case Kind::kStripes: {
      const bool band = fast_floor(u / scale_m_) & 1;
      const float w = detail_weight(2.0 * scale_m_, footprint);
      shade = 0.8f + w * (band ? 0.25f : -0.25f);
      shade *= 0.5f + 1.0f * detail(fractal_noise(u, v, scale_m_ / 3.0, 4, footprint, seed_, cache, 0));
      break;
    }
  }
  return (rgb_.cwiseProduct(tint) * shade).cwiseMin(1.0f).cwiseMax(0.0f);
}

}  // namespace fusionmap
