#include "eval/stationary.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace fusionmap {

StationaryStats analyse_stationary(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& e,
                                   const std::vector<Eigen::Vector3d>& p) {
  if (t.size() < 3 || e.size() != t.size() || p.size() != t.size()) {
    throw Error("stationary analysis needs at least 3 matched poses");
  }
  StationaryStats s;
  const double n = static_cast<double>(t.size());
  Eigen::Vector3d lo = e[0], hi = e[0];
  double t_mean = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    s.mean_m += e[i] / n;
    t_mean += t[i] / n;
    lo = lo.cwiseMin(e[i]);
    hi = hi.cwiseMax(e[i]);
  }
  Eigen::Vector3d var = Eigen::Vector3d::Zero(), cov_te = Eigen::Vector3d::Zero();
  double var_t = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d d = e[i] - s.mean_m;
    var += d.cwiseProduct(d) / n;
    cov_te += (t[i] - t_mean) * d / n;
    var_t += (t[i] - t_mean) * (t[i] - t_mean) / n;
    if (i > 0) {
      const double jump = (p[i] - p[i - 1]).norm();
      if (jump > s.max_jump_m) {
        s.max_jump_m = jump;
        s.max_jump_t = t[i];
      }
    }
  }
  s.std_m = var.cwiseSqrt();
  s.peak_to_peak_m = hi - lo;
  s.drift_mps = var_t > 0 ? Eigen::Vector3d(cov_te / var_t) : Eigen::Vector3d::Zero();
  s.duration_s = t.back() - t.front();
  return s;
}

}  // namespace fusionmap
