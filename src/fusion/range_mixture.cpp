#include "fusion/range_mixture.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fusionmap::fusion {

void RangeMixtureConfig::check(const std::string& source) const {
  auto key = [](const char* k) { return fmt::format("ips.mixture.{}", k); };
  if (window < 20 || window > 100000) throw ConfigError(source, key("window"), "must be in [20, 100000]");
  if (refit_every < 1) throw ConfigError(source, key("refit_every"), "must be >= 1");
  if (min_samples < 10 || min_samples > window) throw ConfigError(source, key("min_samples"), "must be in [10, window]");
  if (!(std::abs(nlos_mean_m) < 10)) throw ConfigError(source, key("nlos_mean_m"), "must be in (-10, 10) m");
  if (!(nlos_std_m > 0 && nlos_std_m < 10)) throw ConfigError(source, key("nlos_std_m"), "must be in (0, 10) m");
  if (!(nlos_weight > 0 && nlos_weight < 1)) throw ConfigError(source, key("nlos_weight"), "must be in (0, 1)");
}

namespace {
double log_normal(double y, double mean, double var) {
  const double d = y - mean;
  return -0.5 * (d * d / var + std::log(2.0 * M_PI * var));
}
}  // namespace

RangeMixture::RangeMixture(const RangeMixtureConfig& cfg, double los_std_m)
    : cfg_(cfg), var_floor_(0.25 * los_std_m * los_std_m) {
  c_[0] = {1.0 - cfg.nlos_weight, 0.0, los_std_m * los_std_m};
  c_[1] = {cfg.nlos_weight, cfg.nlos_mean_m, cfg.nlos_std_m * cfg.nlos_std_m};
}

int RangeMixture::choose(double y, double s0) const {
  if (refits_ == 0) return 0;  // Before the first fit the start values are a guess: every range is line of sight.
  const double l0 = std::log(c_[0].weight) + log_normal(y, c_[0].mean, c_[0].var + s0);
  const double l1 = std::log(c_[1].weight) + log_normal(y, c_[1].mean, c_[1].var + s0);
  return l1 > l0 ? 1 : 0;
}

void RangeMixture::observe(double y, double s0) {
  if (!std::isfinite(y) || !std::isfinite(s0)) return;
  window_.emplace_back(y, s0);
  if (static_cast<int>(window_.size()) > cfg_.window) window_.pop_front();
  if (++since_refit_ >= cfg_.refit_every && static_cast<int>(window_.size()) >= cfg_.min_samples) refit();
}

void RangeMixture::refit() {
  since_refit_ = 0;
  ++refits_;
  constexpr int kIterations = 10;
  const double n = static_cast<double>(window_.size());
  for (int it = 0; it < kIterations; ++it) {
    std::array<double, 2> sw{}, swy{}, swd2{};
    for (const auto& [y, s0] : window_) {
      std::array<double, 2> l;
      for (int k = 0; k < 2; ++k) l[k] = std::log(c_[k].weight) + log_normal(y, c_[k].mean, c_[k].var + s0);
      const double m = std::max(l[0], l[1]);
      const double p0 = std::exp(l[0] - m), p1 = std::exp(l[1] - m);
      const std::array<double, 2> r{p0 / (p0 + p1), p1 / (p0 + p1)};
      for (int k = 0; k < 2; ++k) {
        sw[k] += r[k];
        swy[k] += r[k] * y;
        const double d = y - c_[k].mean;
        swd2[k] += r[k] * (d * d - s0);  // The prior's share of the innovation's spread is not the sensor's.
      }
    }
    for (int k = 0; k < 2; ++k) {
      if (sw[k] < 1e-9) continue;
      c_[k].weight = std::clamp(sw[k] / n, 0.01, 0.99);
      c_[k].mean = swy[k] / sw[k];
      c_[k].var = std::max(swd2[k] / sw[k], var_floor_);
    }
    const double total = c_[0].weight + c_[1].weight;
    c_[0].weight /= total;
    c_[1].weight /= total;
  }
  // Component 0 stays the line-of-sight one: the narrower.
  if (c_[1].var < c_[0].var) std::swap(c_[0], c_[1]);
}

}  // namespace fusionmap::fusion
