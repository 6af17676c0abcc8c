#include "mapping/pose_graph.hpp"

#include <ceres/ceres.h>

#include <cmath>

#include "core/angles.hpp"

namespace fusionmap::mapping {

const char* link_type_name(LinkType t) {
  switch (t) {
    case LinkType::kOdometry: return "odometry";
    case LinkType::kLoop: return "loop";
    case LinkType::kProximity: return "proximity";
  }
  return "?";
}

Pose2 between(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw), dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(b.yaw - a.yaw)};
}

Pose2 compose(const Pose2& a, const Pose2& d) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * d.x - s * d.y, a.y + s * d.x + c * d.y, wrap_angle(a.yaw + d.yaw)};
}

namespace {

/// Wraps to (-pi, pi] for autodiff Jets as for doubles.
template <typename T>
T wrap(const T& a) {
  const T two_pi = T(2.0 * M_PI);
  return a - two_pi * ceres::floor((a + T(M_PI)) / two_pi);
}

struct LinkResidual {
  LinkResidual(const Pose2& m, const Eigen::Matrix3d& sqrt_info) : m_(m), sqrt_info_(sqrt_info) {}

  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const T c = ceres::cos(a[2]), s = ceres::sin(a[2]);
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    Eigen::Matrix<T, 3, 1> e;
    e << c * dx + s * dy - T(m_.x), -s * dx + c * dy - T(m_.y), wrap(b[2] - a[2] - T(m_.yaw));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
    out = sqrt_info_.cast<T>() * e;
    return true;
  }

  Pose2 m_;
  Eigen::Matrix3d sqrt_info_;
};

struct PriorResidual {
  PriorResidual(const Pose2& m, const Eigen::Matrix3d& sqrt_info) : m_(m), sqrt_info_(sqrt_info) {}

  template <typename T>
  bool operator()(const T* a, T* r) const {
    Eigen::Matrix<T, 3, 1> e;
    e << a[0] - T(m_.x), a[1] - T(m_.y), wrap(a[2] - T(m_.yaw));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
    out = sqrt_info_.cast<T>() * e;
    return true;
  }

  Pose2 m_;
  Eigen::Matrix3d sqrt_info_;
};

Eigen::Matrix3d sqrt_information(const Eigen::Matrix3d& info) {
  // info = L L^T; the residual weight is L^T, so |L^T e|^2 = e^T info e.
  return Eigen::LLT<Eigen::Matrix3d>(info).matrixL().transpose();
}

GraphResult solve(std::vector<Pose2> poses, const std::vector<Link>& links, const std::vector<bool>& active,
                  const GraphOptions& opt, const std::vector<Prior>& priors) {
  GraphResult out;
  std::vector<std::array<double, 3>> x(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) x[i] = {poses[i].x, poses[i].y, poses[i].yaw};
  ceres::Problem problem;
  for (std::size_t k = 0; k < links.size(); ++k) {
    if (!active[k]) continue;
    const Link& l = links[k];
    auto* cost = new ceres::AutoDiffCostFunction<LinkResidual, 3, 3, 3>(new LinkResidual(l.measured, sqrt_information(l.information)));
    ceres::LossFunction* loss = l.type == LinkType::kOdometry ? nullptr : new ceres::CauchyLoss(opt.loop_loss_scale);
    problem.AddResidualBlock(cost, loss, x[l.from].data(), x[l.to].data());
  }
  for (const Prior& p : priors) {
    auto* cost = new ceres::AutoDiffCostFunction<PriorResidual, 3, 3>(new PriorResidual(p.pose, sqrt_information(p.information)));
    problem.AddResidualBlock(cost, nullptr, x[p.node].data());
  }
  if (priors.empty() && !x.empty() && problem.HasParameterBlock(x[0].data())) problem.SetParameterBlockConstant(x[0].data());
  if (priors.empty()) {
    for (int k : opt.fixed_nodes) {
      if (k >= 0 && k < static_cast<int>(x.size()) && problem.HasParameterBlock(x[k].data())) {
        problem.SetParameterBlockConstant(x[k].data());
      }
    }
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = opt.max_iterations;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.poses.resize(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) out.poses[i] = {x[i][0], x[i][1], wrap_angle(x[i][2])};
  return out;
}

}  // namespace

double link_error_sigmas(const std::vector<Pose2>& poses, const Link& l) {
  const Pose2 d = between(poses[l.from], poses[l.to]);
  const Eigen::Vector3d e(d.x - l.measured.x, d.y - l.measured.y, wrap_angle(d.yaw - l.measured.yaw));
  return std::sqrt(e.dot(l.information * e));
}

GraphResult optimize_graph(std::vector<Pose2> initial, const std::vector<Link>& links, const GraphOptions& opt,
                           const std::vector<Prior>& priors) {
  std::vector<bool> active(links.size(), true);
  std::vector<int> rejected;
  for (;;) {
    GraphResult r = solve(initial, links, active, opt, priors);
    // The worst loop link beyond the bound goes; then the rest are judged again without it.
    int worst = -1;
    double worst_err = opt.max_error_sigmas;
    for (std::size_t k = 0; k < links.size(); ++k) {
      if (!active[k] || links[k].type == LinkType::kOdometry) continue;
      const double e = link_error_sigmas(r.poses, links[k]);
      if (e > worst_err) {
        worst_err = e;
        worst = static_cast<int>(k);
      }
    }
    if (worst < 0) {
      r.rejected = rejected;
      r.rejected_links = static_cast<int>(rejected.size());
      return r;
    }
    active[worst] = false;
    rejected.push_back(worst);
  }
}

}  // namespace fusionmap::mapping
