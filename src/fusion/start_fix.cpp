#include "fusion/start_fix.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "fusion/state.hpp"

namespace fusionmap::fusion {

namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

/// Gauss-Newton with Huber weights from one start; returns the final weighted cost.
bool solve_from(const std::vector<Eigen::Vector3d>& anchors, const std::vector<double>& ranges, double h,
                double huber_m, Eigen::Vector2d& p, double& cost, double& rms) {
  constexpr int kIterations = 30;
  for (int it = 0; it < kIterations; ++it) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    cost = 0.0;
    double wsum = 0.0;
    for (std::size_t i = 0; i < anchors.size(); ++i) {
      const Eigen::Vector3d d(p.x() - anchors[i].x(), p.y() - anchors[i].y(), h - anchors[i].z());
      const double r = std::max(d.norm(), 1e-9);
      const double e = r - ranges[i];
      const double w = std::abs(e) <= huber_m ? 1.0 : huber_m / std::abs(e);
      const Eigen::Vector2d J = d.head<2>() / r;
      A += w * J * J.transpose();
      b -= w * J * e;
      cost += w * e * e;
      wsum += w;
    }
    rms = std::sqrt(cost / std::max(wsum, 1e-12));
    A += 1e-9 * Eigen::Matrix2d::Identity();
    if (std::abs(A.determinant()) < 1e-12) return false;  // Degenerate geometry (all anchors on a line through p).
    const Eigen::Vector2d step = A.ldlt().solve(b);
    if (!step.allFinite()) return false;
    p += step;
    if (step.norm() < 1e-6) return true;
  }
  return true;  // Not a strict convergence, but the Huber iterations settle close enough.
}

double wheel_travel(const std::vector<Measurement>& ms, std::size_t from, double t0, double t1, int wheels) {
  double travel = 0.0, t_prev = t0;
  for (std::size_t i = from; i < ms.size(); ++i) {
    const Measurement& m = ms[i];
    if (m.t > t1) break;
    if (m.sensor != wheels || m.kind != MeasKind::kWheelTwist || m.t < t0) continue;
    for (int j = 0; j < static_cast<int>(m.z.size()); ++j) {
      if (m.index[j] == PlanarState::kVx) travel += std::abs(m.z[j]) * (m.t - t_prev);
    }
    t_prev = m.t;
  }
  return travel;
}

}  // namespace

bool multilaterate_planar(const std::vector<Eigen::Vector3d>& anchors, const std::vector<double>& ranges, double h,
                          double huber_m, Eigen::Vector2d& p, double& rms_m) {
  if (anchors.size() < 3 || anchors.size() != ranges.size()) return false;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& a : anchors) centroid += a.head<2>() / static_cast<double>(anchors.size());
  // The centroid, and points between it and each distinct anchor: the range cost can have a local
  // minimum on the far side of a line of anchors, so the lowest of a few starts is kept.
  std::vector<Eigen::Vector2d> starts{centroid};
  std::set<std::pair<double, double>> seen;
  for (const Eigen::Vector3d& a : anchors) {
    if (seen.insert({a.x(), a.y()}).second) starts.push_back(centroid + 0.5 * (a.head<2>() - centroid));
  }
  bool any = false;
  double best_cost = 0.0;
  for (const Eigen::Vector2d& s : starts) {
    Eigen::Vector2d q = s;
    double cost = 0.0, rms = 0.0;
    if (!solve_from(anchors, ranges, h, huber_m, q, cost, rms)) continue;
    if (!any || cost < best_cost) {
      any = true;
      best_cost = cost;
      p = q;
      rms_m = rms;
    }
  }
  return any;
}

IpsLocation locate_from_fixes(const std::vector<Measurement>& ms, std::size_t from, double noise_m, int ips) {
  constexpr std::size_t kFixes = 5;
  constexpr double kSpan = 1.0;
  std::vector<const Measurement*> fixes;
  bool closed = false;
  for (std::size_t i = from; i < ms.size(); ++i) {
    const Measurement& m = ms[i];
    if (m.sensor != ips || m.kind != MeasKind::kIpsPosition) continue;
    if (!fixes.empty() && m.t > fixes.front()->t + kSpan) {
      closed = true;
      break;
    }
    fixes.push_back(&m);
    if (fixes.size() == kFixes) {
      closed = true;
      break;
    }
  }
  IpsLocation loc;
  loc.complete = closed;
  if (fixes.empty()) return loc;
  std::vector<double> xs, ys;
  for (const Measurement* f : fixes) {
    xs.push_back(f->z[0]);
    ys.push_back(f->z[1]);
  }
  loc.found = true;
  loc.p_hedge = {median(xs), median(ys)};
  loc.lever = fixes.front()->lever;
  loc.t = fixes.back()->t;
  loc.variance_m2 = noise_m * noise_m;
  loc.how = fmt::format("median of {} IPS fixes over {:.2f} s", fixes.size(), fixes.back()->t - fixes.front()->t);
  return loc;
}

IpsLocation locate_from_ranges(const std::vector<Measurement>& ms, std::size_t from, const RangeWindowOptions& opt,
                               int ips, int wheels) {
  IpsLocation loc;
  std::vector<Eigen::Vector3d> anchors;
  std::vector<double> ranges;
  std::set<std::tuple<double, double, double>> distinct;
  double t_first = 0.0, t_last = 0.0;
  std::size_t first = ms.size();
  for (std::size_t i = from; i < ms.size(); ++i) {
    const Measurement& m = ms[i];
    if (m.sensor != ips || m.kind != MeasKind::kRange) continue;
    if (anchors.empty()) {
      t_first = m.t;
      first = i;
      loc.lever = m.lever;
    }
    const double span = m.t - t_first;
    const bool enough = distinct.size() >= 3 && static_cast<int>(anchors.size()) >= opt.min_ranges;
    if (span > opt.max_window_s || (span > opt.window_s && enough)) {
      loc.complete = true;
      break;
    }
    anchors.push_back(m.anchor);
    ranges.push_back(m.z[0]);
    distinct.insert({m.anchor.x(), m.anchor.y(), m.anchor.z()});
    t_last = m.t;
  }
  if (distinct.size() < 3 || static_cast<int>(anchors.size()) < opt.min_ranges) return loc;
  Eigen::Vector2d p;
  double rms = 0.0;
  if (!multilaterate_planar(anchors, ranges, loc.lever.z(), 2.0 * opt.range_noise_m, p, rms)) return loc;
  const double travel = wheel_travel(ms, first, t_first, t_last, wheels);
  loc.found = true;
  loc.p_hedge = p;
  loc.t = t_last;
  // The residual says how well one point explains the window; the travel how far the robot may
  // be from the point that explains it best (half the distance, either way).
  loc.variance_m2 = std::max(4.0 * opt.range_noise_m * opt.range_noise_m, rms * rms) + 0.25 * travel * travel;
  loc.how = fmt::format("{} ranges to {} anchors over {:.2f} s, rms residual {:.3f} m, wheels moved {:.3f} m",
                        anchors.size(), distinct.size(), t_last - t_first, rms, travel);
  return loc;
}

}  // namespace fusionmap::fusion
