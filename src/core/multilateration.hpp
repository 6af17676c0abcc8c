#pragma once
// Position from ranges to known beacons by Gauss-Newton least squares, as an IPS device computes
// its fix. Also the fix covariance that the range noise and the geometry predict.
#include <Eigen/Core>
#include <vector>

namespace fusionmap {

struct MultilaterationResult {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< Solved position, m.
  int iterations = 0;
  double rms_residual_m = 0.0;
  bool converged = false;
};

/// Solves for the point whose distances to `beacons` best match `ranges` (at least 3 pairs).
/// `guess` must lie on the intended side of the beacons' plane (below them, for ceiling or wall beacons).
MultilaterationResult multilaterate(const std::vector<Eigen::Vector3d>& beacons, const std::vector<double>& ranges,
                                    const Eigen::Vector3d& guess, int max_iterations = 20);

/// Covariance of the least-squares fix at `p` for independent range noise of std `sigma_m`:
/// sigma^2 (J^T J)^-1, where J holds the unit vectors from the beacons to p.
Eigen::Matrix3d multilateration_covariance(const std::vector<Eigen::Vector3d>& beacons, const Eigen::Vector3d& p,
                                           double sigma_m);

}  // namespace fusionmap
