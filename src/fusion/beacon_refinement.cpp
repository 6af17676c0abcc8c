#include "fusion/beacon_refinement.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/angles.hpp"
#include "core/error.hpp"

namespace fusionmap::fusion {

namespace {

using S = PlanarState;

struct RangeObs {
  int segment = 0;
  SmoothedRange range;
};

}  // namespace

std::vector<SmoothedRange> smoothed_ranges(const Dataset& d, const std::vector<Measurement>& ms, const FusionRun& run) {
  std::map<int, int> index_of;
  for (std::size_t i = 0; i < d.calibration.beacons.size(); ++i) index_of[d.calibration.beacons[i].address] = static_cast<int>(i);
  std::vector<double> times;
  times.reserve(run.smoothed.size());
  for (const FusedSample& s : run.smoothed) times.push_back(s.t);
  std::vector<SmoothedRange> out;
  for (const Measurement& m : ms) {
    if (m.kind != MeasKind::kRange) continue;
    const auto b = index_of.find(m.channel);
    if (b == index_of.end() || d.calibration.beacons[b->second].p_in_map != m.anchor) continue;  // Its own anchor.
    const auto it = std::lower_bound(times.begin(), times.end(), m.t);
    if (it == times.end() || *it != m.t) continue;  // Before the start: the filter skipped it.
    const PlanarVec& x = run.smoothed[static_cast<std::size_t>(it - times.begin())].x;
    const Eigen::Vector2d lever = rotate2(x[S::kYaw], m.lever.head<2>());
    out.push_back({m.t, b->second, m.z[0], Eigen::Vector3d(x[S::kX] + lever.x(), x[S::kY] + lever.y(), m.lever.z())});
  }
  return out;
}

BeaconRefinement refine_beacons(const Dataset& d, const std::vector<Measurement>& ms, const FusionRun& run,
                                double range_noise_m, const std::vector<Beacon>& survey,
                                const BeaconRefinementOptions& opt) {
  std::vector<RangeObs> obs;
  for (const SmoothedRange& r : smoothed_ranges(d, ms, run)) {
    obs.push_back({static_cast<int>((r.t - run.t_init) / opt.segment_s), r});
  }
  const int nb = static_cast<int>(d.calibration.beacons.size());
  if (survey.size() != d.calibration.beacons.size()) throw Error("beacon refinement: the survey and calibration.yaml list different beacons");
  if (obs.size() < 50 || nb == 0) throw Error("beacon refinement: fewer than 50 ranges to calibration.yaml's beacons");
  int nseg = 0;
  for (const RangeObs& o : obs) nseg = std::max(nseg, o.segment + 1);
  // Each segment turns about the centroid of its mobile-beacon positions.
  std::vector<Eigen::Vector2d> centroid(nseg, Eigen::Vector2d::Zero());
  std::vector<int> count(nseg, 0);
  for (const RangeObs& o : obs) {
    centroid[o.segment] += o.range.p_hedge.head<2>();
    ++count[o.segment];
  }
  for (int k = 0; k < nseg; ++k)
    if (count[k] > 0) centroid[k] /= count[k];

  // Parameters: [dx, dy, dyaw] per segment, then [x, y, z] per beacon.
  const int n = 3 * nseg + 3 * nb;
  Eigen::VectorXd th = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < nb; ++i) th.segment<3>(3 * nseg + 3 * i) = d.calibration.beacons[i].p_in_map;
  const double huber = opt.huber_sigmas * range_noise_m, cut = opt.cut_sigmas * range_noise_m;
  BeaconRefinement res;
  auto residual = [&](const RangeObs& o, Eigen::Vector3d& u, Eigen::Vector2d& q, Eigen::Vector3d& dk) {
    dk = th.segment<3>(3 * o.segment);
    q = o.range.p_hedge.head<2>() - centroid[o.segment];
    const Eigen::Vector2d p = centroid[o.segment] + rotate2(dk.z(), q) + dk.head<2>();
    const Eigen::Vector3d v = Eigen::Vector3d(p.x(), p.y(), o.range.p_hedge.z()) - th.segment<3>(3 * nseg + 3 * o.range.beacon);
    const double dist = std::max(v.norm(), 1e-9);
    u = v / dist;
    return dist - o.range.r;
  };
  auto rms = [&] {
    double sum = 0.0;
    long used = 0;
    Eigen::Vector3d u, dk;
    Eigen::Vector2d q;
    for (const RangeObs& o : obs) {
      const double e = residual(o, u, q, dk);
      if (std::abs(e) > cut) continue;
      sum += e * e;
      ++used;
    }
    res.ranges = used;
    return used ? std::sqrt(sum / static_cast<double>(used)) : 0.0;
  };
  res.rms_before_m = rms();
  for (int it = 0; it < opt.iterations; ++it) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (const RangeObs& o : obs) {
      Eigen::Vector3d u, dk;
      Eigen::Vector2d q;
      const double e = residual(o, u, q, dk);
      if (std::abs(e) > cut) continue;  // Multipath: only ever long.
      const double w = (std::abs(e) <= huber ? 1.0 : huber / std::abs(e)) / (range_noise_m * range_noise_m);
      const Eigen::Vector2d dq = rotate2(dk.z() + kPi / 2, q);  // d(R(yaw) q)/dyaw.
      Eigen::Matrix<double, 6, 1> J;
      J << u.x(), u.y(), u.head<2>().dot(dq), -u;
      const int s = 3 * o.segment, b = 3 * nseg + 3 * o.range.beacon;
      const int idx[6] = {s, s + 1, s + 2, b, b + 1, b + 2};
      for (int a = 0; a < 6; ++a) {
        g[idx[a]] += w * J[a] * e;
        for (int c = 0; c < 6; ++c) A(idx[a], idx[c]) += w * J[a] * J[c];
      }
    }
    for (int k = 0; k < nseg; ++k) {
      for (int a = 0; a < 3; ++a) {
        const double sd = a < 2 ? opt.segment_prior_m : opt.segment_prior_rad;
        A(3 * k + a, 3 * k + a) += 1.0 / (sd * sd);
        g[3 * k + a] += th[3 * k + a] / (sd * sd);
      }
    }
    const double wb = 1.0 / (opt.survey_std_m * opt.survey_std_m);
    for (int i = 0; i < nb; ++i) {
      for (int a = 0; a < 3; ++a) {
        const int k = 3 * nseg + 3 * i + a;
        A(k, k) += wb;
        g[k] += wb * (th[k] - survey[i].p_in_map[a]);
      }
    }
    const Eigen::VectorXd step = A.ldlt().solve(-g);
    if (!step.allFinite()) throw Error("beacon refinement: the normal equations are singular");
    th += step;
    if (step.norm() < 1e-9) break;
  }
  res.rms_after_m = rms();
  res.segments = nseg;
  res.beacons = d.calibration.beacons;
  for (int i = 0; i < nb; ++i) res.beacons[i].p_in_map = th.segment<3>(3 * nseg + 3 * i);
  return res;
}

}  // namespace fusionmap::fusion
