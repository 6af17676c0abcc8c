#include "core/multilateration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

namespace fusionmap {

MultilaterationResult multilaterate(const std::vector<Eigen::Vector3d>& beacons, const std::vector<double>& ranges,
                                    const Eigen::Vector3d& guess, int max_iterations) {
  MultilaterationResult r;
  r.p = guess;
  const std::size_t n = beacons.size();
  if (n < 3 || ranges.size() != n) return r;
  for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    double sse = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d d = r.p - beacons[i];
      const double dist = std::max(d.norm(), 1e-9);
      const Eigen::Vector3d J = d / dist;
      const double res = dist - ranges[i];
      JtJ += J * J.transpose();
      Jtr += J * res;
      sse += res * res;
    }
    // With 3 beacons the problem is square; a small damping keeps z finite when beacons are coplanar.
    JtJ.diagonal().array() += 1e-9;
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    r.p += step;
    r.rms_residual_m = std::sqrt(sse / static_cast<double>(n));
    if (step.norm() < 1e-7) {
      r.converged = true;
      break;
    }
  }
  return r;
}

Eigen::Matrix3d multilateration_covariance(const std::vector<Eigen::Vector3d>& beacons, const Eigen::Vector3d& p,
                                           double sigma_m) {
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  for (const auto& b : beacons) {
    const Eigen::Vector3d u = (p - b).normalized();
    JtJ += u * u.transpose();
  }
  return sigma_m * sigma_m * JtJ.inverse();
}

}  // namespace fusionmap
