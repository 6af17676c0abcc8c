#include "fusion/range_scale.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"

namespace fusionmap::fusion {

void RangeScaleConfig::check(const std::string& source) const {
  auto key = [](const char* k) { return fmt::format("ips.online_scale.{}", k); };
  if (window < 20 || window > 1000000) throw ConfigError(source, key("window"), "must be in [20, 1000000]");
  if (refit_every < 1) throw ConfigError(source, key("refit_every"), "must be >= 1");
  if (min_samples < 10 || min_samples > window) throw ConfigError(source, key("min_samples"), "must be in [10, window]");
  if (!(prior_std > 0 && prior_std < 1)) throw ConfigError(source, key("prior_std"), "must be in (0, 1)");
  if (!(cut_sigmas > 0 && std::isfinite(cut_sigmas))) throw ConfigError(source, key("cut_sigmas"), "must be positive");
}

RangeScaleEstimator::RangeScaleEstimator(const RangeScaleConfig& cfg, double range_noise_m)
    : cfg_(cfg), noise_var_(range_noise_m * range_noise_m) {}

void RangeScaleEstimator::observe(double r, double d, double s0) {
  if (!std::isfinite(r) || !std::isfinite(d) || !std::isfinite(s0) || !(d > 0)) return;
  window_.push_back({r, d, s0});
  if (static_cast<int>(window_.size()) > cfg_.window) window_.pop_front();
  if (++since_refit_ >= cfg_.refit_every && static_cast<int>(window_.size()) >= cfg_.min_samples) refit();
}

void RangeScaleEstimator::refit() {
  since_refit_ = 0;
  ++refits_;
  // Weighted least squares for r = s d, a few reweighting rounds so that the cut is applied about
  // the new scale; the prior (1 / prior_std^2 about 1) keeps an unobservable stretch at 1.
  const double w_prior = 1.0 / (cfg_.prior_std * cfg_.prior_std);
  double s = scale_;
  constexpr int kRounds = 3;
  for (int it = 0; it < kRounds; ++it) {
    double a = w_prior, b = w_prior;
    long used = 0;
    for (const Pair& p : window_) {
      const double var = noise_var_ + p.s0;
      const double e = p.r - s * p.d;
      if (e * e > cfg_.cut_sigmas * cfg_.cut_sigmas * var) continue;
      a += p.d * p.d / var;
      b += p.r * p.d / var;
      ++used;
    }
    s = b / a;
    used_ = used;
  }
  scale_ = s;
}

}  // namespace fusionmap::fusion
