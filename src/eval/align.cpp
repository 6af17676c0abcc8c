#include "eval/align.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>

#include "core/error.hpp"

namespace fusionmap {

AlignMode parse_align_mode(const std::string& name) {
  if (name == "none") return AlignMode::kNone;
  if (name == "origin") return AlignMode::kOrigin;
  if (name == "se2") return AlignMode::kSE2;
  if (name == "se3") return AlignMode::kSE3;
  if (name == "sim3") return AlignMode::kSim3;
  if (name == "posyaw") return AlignMode::kPosYaw;
  throw Error(fmt::format("unknown alignment mode '{}': expected none, origin, se2, se3, sim3 or posyaw", name));
}

std::string to_string(AlignMode m) {
  switch (m) {
    case AlignMode::kNone: return "none";
    case AlignMode::kOrigin: return "origin";
    case AlignMode::kSE2: return "se2";
    case AlignMode::kSE3: return "se3";
    case AlignMode::kSim3: return "sim3";
    case AlignMode::kPosYaw: return "posyaw";
  }
  return "?";
}

namespace {
void need_points(std::size_t n_est, std::size_t n_gt) {
  if (n_est != n_gt) throw Error("alignment: point sets differ in size");
  if (n_est < 3) throw Error(fmt::format("alignment needs at least 3 matched poses, got {}", n_est));
}

/// Checks the sets and returns their centroids.
void centroids(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt, Eigen::Vector3d& mu_e,
               Eigen::Vector3d& mu_g) {
  need_points(est.size(), gt.size());
  mu_e.setZero();
  mu_g.setZero();
  for (std::size_t i = 0; i < est.size(); ++i) {
    mu_e += est[i];
    mu_g += gt[i];
  }
  mu_e /= static_cast<double>(est.size());
  mu_g /= static_cast<double>(est.size());
}
}  // namespace

Alignment umeyama(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt, bool with_scale) {
  Eigen::Vector3d mu_e, mu_g;
  centroids(est, gt, mu_e, mu_g);
  const double n = static_cast<double>(est.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  double var_e = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const Eigen::Vector3d de = est[i] - mu_e;
    C += (gt[i] - mu_g) * de.transpose();
    var_e += de.squaredNorm();
  }
  C /= n;
  var_e /= n;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  // Rank < 2 means the points are collinear (or coincide): rotation about that line is undetermined.
  if (sv(1) <= 1e-12 * std::max(1.0, sv(0))) {
    throw Error("alignment: the matched positions are collinear or coincide; se3/sim3 rotation is undetermined");
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1.0;
  Alignment a;
  a.R = svd.matrixU() * S * svd.matrixV().transpose();
  a.scale = with_scale ? (sv.asDiagonal() * S).trace() / var_e : 1.0;
  a.t = mu_g - a.scale * a.R * mu_e;
  return a;
}

Alignment align_yaw(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt, bool translate_z) {
  Eigen::Vector3d mu_e, mu_g;
  centroids(est, gt, mu_e, mu_g);
  // The yaw maximising sum <g_i, Rz(yaw) e_i> over centred x-y coordinates.
  double sin_sum = 0.0, cos_sum = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const Eigen::Vector3d e = est[i] - mu_e, g = gt[i] - mu_g;
    cos_sum += e.x() * g.x() + e.y() * g.y();
    sin_sum += e.x() * g.y() - e.y() * g.x();
  }
  if (std::hypot(sin_sum, cos_sum) < 1e-15) throw Error("alignment: the matched positions do not span the x-y plane; yaw is undetermined");
  const double yaw = std::atan2(sin_sum, cos_sum);
  Alignment a;
  a.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  a.t = mu_g - a.R * mu_e;
  if (!translate_z) a.t.z() = 0.0;
  return a;
}

Alignment align(AlignMode mode, const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt,
                const Eigen::Quaterniond& est_q0, const Eigen::Quaterniond& gt_q0) {
  switch (mode) {
    case AlignMode::kNone:
      need_points(est.size(), gt.size());
      return {};
    case AlignMode::kOrigin: {
      need_points(est.size(), gt.size());
      Alignment a;
      a.R = (gt_q0 * est_q0.conjugate()).toRotationMatrix();
      a.t = gt.front() - a.R * est.front();
      return a;
    }
    case AlignMode::kSE2: return align_yaw(est, gt, false);
    case AlignMode::kPosYaw: return align_yaw(est, gt, true);
    case AlignMode::kSE3: return umeyama(est, gt, false);
    case AlignMode::kSim3: return umeyama(est, gt, true);
  }
  return {};
}

}  // namespace fusionmap
