#include "eval/align.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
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
void need_points(std::size_t n_est, std::size_t n_gt, std::size_t min_points, const char* why) {
  if (n_est != n_gt) throw Error("alignment: point sets differ in size");
  if (n_est < min_points) throw Error(fmt::format("alignment needs at least {} matched poses, got {}{}", min_points, n_est, why));
}

/// The centroids of the two sets.
void centroids(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt, Eigen::Vector3d& mu_e,
               Eigen::Vector3d& mu_g) {
  mu_e.setZero();
  mu_g.setZero();
  for (std::size_t i = 0; i < est.size(); ++i) {
    mu_e += est[i];
    mu_g += gt[i];
  }
  mu_e /= static_cast<double>(est.size());
  mu_g /= static_cast<double>(est.size());
}

/// The rotation by `yaw` about z, and the translation that then takes mu_e onto mu_g (in x-y only
/// when !translate_z).
Alignment yaw_and_translation(double yaw, const Eigen::Vector3d& mu_e, const Eigen::Vector3d& mu_g, bool translate_z) {
  Alignment a;
  a.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  a.t = mu_g - a.R * mu_e;
  if (!translate_z) a.t.z() = 0.0;
  return a;
}
}  // namespace

Alignment umeyama(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt, bool with_scale) {
  need_points(est.size(), gt.size(), 3,
              ": with 1 or 2 the se3/sim3 rotation is undetermined (origin aligns on the first pose, posyaw and se2 from 1)");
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
  need_points(est.size(), gt.size(), 2, "; from 1 pose the yaw comes from its orientation (align_yaw_first_pose)");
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
  return yaw_and_translation(std::atan2(sin_sum, cos_sum), mu_e, mu_g, translate_z);
}

Alignment align_yaw_first_pose(const Eigen::Vector3d& est_p0, const Eigen::Vector3d& gt_p0,
                               const Eigen::Quaterniond& est_q0, const Eigen::Quaterniond& gt_q0, bool translate_z) {
  // rpg's get_best_yaw: the yaw maximising trace(Rz(yaw) C), C = R_est0 R_gt0^T.
  const Eigen::Matrix3d C = est_q0.toRotationMatrix() * gt_q0.toRotationMatrix().transpose();
  const double yaw = std::atan2(C(0, 1) - C(1, 0), C(0, 0) + C(1, 1));
  return yaw_and_translation(yaw, est_p0, gt_p0, translate_z);
}

Alignment align(AlignMode mode, const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt,
                const Eigen::Quaterniond& est_q0, const Eigen::Quaterniond& gt_q0) {
  need_points(est.size(), gt.size(), 1, "");
  const bool translate_z = mode == AlignMode::kPosYaw;
  switch (mode) {
    case AlignMode::kNone: return {};
    case AlignMode::kOrigin: {
      Alignment a;
      a.R = (gt_q0 * est_q0.conjugate()).toRotationMatrix();
      a.t = gt.front() - a.R * est.front();
      return a;
    }
    case AlignMode::kSE2:
    case AlignMode::kPosYaw:
      return est.size() == 1 ? align_yaw_first_pose(est[0], gt[0], est_q0, gt_q0, translate_z)
                             : align_yaw(est, gt, translate_z);
    case AlignMode::kSE3: return umeyama(est, gt, false);
    case AlignMode::kSim3: return umeyama(est, gt, true);
  }
  return {};
}

Trajectory started_at_truth(const Trajectory& est, const Trajectory& gt) {
  if (est.empty() || gt.empty()) throw Error("started_at_truth: an empty trajectory");
  const double t0 = est.front().t;
  auto it = std::lower_bound(gt.begin(), gt.end(), t0, [](const StampedPose& p, double t) { return p.t < t; });
  if (it == gt.end()) it = gt.end() - 1;
  if (it != gt.begin() && t0 - (it - 1)->t < it->t - t0) --it;
  const Eigen::Isometry3d T_gt_est = it->T() * est.front().T().inverse();
  Trajectory out = est;
  for (StampedPose& p : out) {
    const Eigen::Isometry3d T = T_gt_est * p.T();
    p.p = T.translation();
    p.q = Eigen::Quaterniond(T.linear());
  }
  return out;
}

}  // namespace fusionmap
