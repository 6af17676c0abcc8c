#include "eval/bootstrap.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace fusionmap {

namespace {

void check_options(const BootstrapOptions& opt) {
  if (opt.resamples < 100) throw Error(fmt::format("bootstrap: resamples is {}; it needs at least 100", opt.resamples));
  if (!(opt.level > 0.0 && opt.level < 1.0)) throw Error(fmt::format("bootstrap: level is {}; it must lie in (0, 1)", opt.level));
}

void check_finite(const std::vector<double>& v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) throw Error(fmt::format("bootstrap: {} value {} is not finite ({})", what, i, v[i]));
  }
}

/// Linear-interpolated quantile of sorted values.
double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

/// Draws resamples of run indices and gives the statistic of each; the interval from their quantiles.
template <class Statistic>
Interval percentile_interval(std::size_t n, double estimate, const BootstrapOptions& opt, Statistic stat) {
  Interval out;
  out.estimate = estimate;
  out.lo = out.hi = estimate;
  out.n = static_cast<int>(n);
  if (n < 2) return out;
  Rng rng(opt.seed, "bootstrap");
  std::vector<std::size_t> idx(n);
  std::vector<double> values;
  values.reserve(static_cast<std::size_t>(opt.resamples));
  for (int r = 0; r < opt.resamples; ++r) {
    for (std::size_t& i : idx) i = std::min(n - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)));
    values.push_back(stat(idx));
  }
  std::sort(values.begin(), values.end());
  const double tail = 0.5 * (1.0 - opt.level);
  out.lo = quantile(values, tail);
  out.hi = quantile(values, 1.0 - tail);
  return out;
}

}  // namespace

Interval bootstrap_mean(const std::vector<double>& v, const BootstrapOptions& opt) {
  check_options(opt);
  if (v.empty()) throw Error("bootstrap: no values to take the mean of");
  check_finite(v, "a");
  double sum = 0.0;
  for (double x : v) sum += x;
  return percentile_interval(v.size(), sum / static_cast<double>(v.size()), opt, [&](const std::vector<std::size_t>& idx) {
    double s = 0.0;
    for (std::size_t i : idx) s += v[i];
    return s / static_cast<double>(idx.size());
  });
}

Interval bootstrap_ratio_of_means(const std::vector<double>& num, const std::vector<double>& den,
                                  const BootstrapOptions& opt) {
  check_options(opt);
  if (num.size() != den.size()) {
    throw Error(fmt::format("bootstrap: {} numerators against {} denominators; the runs must pair up", num.size(), den.size()));
  }
  if (num.empty()) throw Error("bootstrap: no runs to take a ratio over");
  check_finite(num, "numerator");
  check_finite(den, "denominator");
  for (std::size_t i = 0; i < den.size(); ++i) {
    if (den[i] <= 0.0) throw Error(fmt::format("bootstrap: denominator {} is {}; a ratio needs positive ones", i, den[i]));
  }
  double sn = 0.0, sd = 0.0;
  for (std::size_t i = 0; i < num.size(); ++i) {
    sn += num[i];
    sd += den[i];
  }
  return percentile_interval(num.size(), sn / sd, opt, [&](const std::vector<std::size_t>& idx) {
    double a = 0.0, b = 0.0;
    for (std::size_t i : idx) {
      a += num[i];
      b += den[i];
    }
    return a / b;
  });
}

std::string format_ratio(const Interval& i, int digits) {
  if (!i.has_interval()) return fmt::format("{:.{}f}x", i.estimate, digits);
  return fmt::format("{:.{}f}x [{:.{}f}, {:.{}f}]", i.estimate, digits, i.lo, digits, i.hi, digits);
}

}  // namespace fusionmap
