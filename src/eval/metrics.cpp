#include "eval/metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"

namespace fusionmap {

ErrorStats compute_stats(std::vector<double> e) {
  ErrorStats s;
  s.n = e.size();
  if (e.empty()) return s;
  double sum = 0.0, sse = 0.0;
  for (double x : e) {
    sum += x;
    sse += x * x;
  }
  s.mean = sum / static_cast<double>(s.n);
  s.sse = sse;
  s.rmse = std::sqrt(sse / static_cast<double>(s.n));
  double var = 0.0;
  for (double x : e) var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / static_cast<double>(s.n));
  std::sort(e.begin(), e.end());
  s.min = e.front();
  s.max = e.back();
  const std::size_t m = s.n / 2;
  s.median = (s.n % 2 == 1) ? e[m] : 0.5 * (e[m - 1] + e[m]);
  return s;
}

AteResult compute_ate(const Trajectory& gt, const Trajectory& est, const AteOptions& opt) {
  if (gt.empty() || est.empty()) throw Error("ATE: a trajectory is empty");
  if (est.back().t + opt.association.offset_s < gt.front().t - opt.association.max_diff_s ||
      est.front().t + opt.association.offset_s > gt.back().t + opt.association.max_diff_s) {
    throw Error(fmt::format("ATE: no overlap in time (ground truth {:.3f}..{:.3f} s, estimate {:.3f}..{:.3f} s)",
                            gt.front().t, gt.back().t, est.front().t, est.back().t));
  }
  const Association a = associate(gt, est, opt.association);
  if (a.size() < 3) {
    throw Error(fmt::format("ATE: only {} poses matched within {} s; at least 3 are needed", a.size(),
                            opt.association.max_diff_s));
  }
  const std::size_t n_align = opt.n_align > 0 ? std::min(opt.n_align, a.size()) : a.size();
  if (n_align < 3 && (opt.align == AlignMode::kSE3 || opt.align == AlignMode::kSim3)) {
    throw Error(fmt::format("ATE: {} alignment needs at least 3 poses, n_align is {}: the rotation is undetermined; "
                            "with 1 or 2 use origin, se2 or posyaw",
                            to_string(opt.align), n_align));
  }
  std::vector<Eigen::Vector3d> pe(n_align), pg(n_align);
  for (std::size_t i = 0; i < n_align; ++i) {
    pe[i] = est[a.est_index[i]].p;
    pg[i] = gt[a.gt_index[i]].p;
  }
  AteResult r;
  r.matched = a.size();
  r.alignment = align(opt.align, pe, pg, est[a.est_index[0]].q, gt[a.gt_index[0]].q);
  const Eigen::Quaterniond q_align(r.alignment.R);
  std::vector<double> rot(a.size());
  r.t.resize(a.size());
  r.translation_errors_m.resize(a.size());
  r.error_vectors_m.resize(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const StampedPose& g = gt[a.gt_index[i]];
    const StampedPose& e = est[a.est_index[i]];
    r.t[i] = g.t;
    r.error_vectors_m[i] = r.alignment.apply(e.p) - g.p;
    r.translation_errors_m[i] = r.error_vectors_m[i].norm();
    rot[i] = Eigen::AngleAxisd(g.q.conjugate() * q_align * e.q).angle() * 180.0 / kPi;
    r.gt_matched.push_back(g);
    r.est_aligned.push_back({e.t, r.alignment.apply(e.p), (q_align * e.q).normalized()});
  }
  r.translation_m = compute_stats(r.translation_errors_m);
  r.rotation_deg = compute_stats(rot);
  return r;
}

}  // namespace fusionmap
