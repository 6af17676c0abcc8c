#include "eval/rpe.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"

namespace fusionmap {

DeltaUnit parse_delta_unit(const std::string& s) {
  if (s == "f") return DeltaUnit::kFrames;
  if (s == "m") return DeltaUnit::kMetres;
  if (s == "s") return DeltaUnit::kSeconds;
  throw Error(fmt::format("unknown delta unit '{}': expected f (frames), m (metres) or s (seconds)", s));
}

std::vector<double> distances_travelled(const Trajectory& t) {
  std::vector<double> d(t.size(), 0.0);
  for (std::size_t i = 1; i < t.size(); ++i) d[i] = d[i - 1] + (t[i].p - t[i - 1].p).norm();
  return d;
}

namespace {

/// Index of the first pose j > i whose `key` reaches key[i] + delta, or npos.
std::size_t first_reaching(const std::vector<double>& key, std::size_t i, double delta) {
  auto it = std::lower_bound(key.begin() + static_cast<long>(i) + 1, key.end(), key[i] + delta - 1e-12);
  return it == key.end() ? std::string::npos : static_cast<std::size_t>(it - key.begin());
}

}  // namespace

RpeResult compute_rpe(const Trajectory& gt, const Trajectory& est, const RpeOptions& opt) {
  if (gt.size() != est.size()) throw Error("RPE: the trajectories must be matched pose for pose");
  if (!(opt.delta > 0)) throw Error("RPE: delta must be > 0");
  std::vector<double> key(gt.size());
  if (opt.unit == DeltaUnit::kMetres) key = distances_travelled(gt);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    if (opt.unit == DeltaUnit::kFrames) key[i] = static_cast<double>(i);
    if (opt.unit == DeltaUnit::kSeconds) key[i] = gt[i].t;
  }
  std::vector<double> te, re;
  std::size_t i = 0;
  while (i < gt.size()) {
    const std::size_t j = first_reaching(key, i, opt.delta);
    if (j == std::string::npos) break;
    const Eigen::Isometry3d dg = gt[i].T().inverse() * gt[j].T();
    const Eigen::Isometry3d de = est[i].T().inverse() * est[j].T();
    const Eigen::Isometry3d E = dg.inverse() * de;
    te.push_back(E.translation().norm());
    re.push_back(Eigen::AngleAxisd(E.linear()).angle() * 180.0 / kPi);
    i = opt.all_pairs ? i + 1 : j;
  }
  if (te.empty()) throw Error(fmt::format("RPE: no pose pair is {} apart", opt.delta));
  RpeResult r;
  r.pairs = te.size();
  r.translation_m = compute_stats(te);
  r.rotation_deg = compute_stats(re);
  return r;
}

std::vector<SegmentError> compute_segment_errors(const Trajectory& gt, const Trajectory& est,
                                                 std::vector<double> lengths_m) {
  if (gt.size() != est.size()) throw Error("relative error: the trajectories must be matched pose for pose");
  const std::vector<double> dist = distances_travelled(gt);
  const double total = dist.empty() ? 0.0 : dist.back();
  if (!(total > 0)) throw Error("relative error: the ground truth does not move");
  if (lengths_m.empty()) {
    for (double f : {0.1, 0.2, 0.3, 0.4, 0.5}) lengths_m.push_back(f * total);
  }
  std::vector<SegmentError> out;
  for (double L : lengths_m) {
    SegmentError s;
    s.length_m = L;
    std::vector<double> pct, yaw;
    for (std::size_t i = 0; i < gt.size(); ++i) {
      const std::size_t j = first_reaching(dist, i, L);
      if (j == std::string::npos) break;
      // Align the estimate's sub-trajectory at its first pose, then compare the end points.
      const Eigen::Isometry3d T_align = gt[i].T() * est[i].T().inverse();
      const Eigen::Isometry3d end = T_align * est[j].T();
      const double e = (end.translation() - gt[j].p).norm();
      s.translation_errors_m.push_back(e);
      pct.push_back(100.0 * e / L);
      yaw.push_back(std::abs(wrap_angle(yaw_from_quat(Eigen::Quaterniond(end.linear())) - yaw_from_quat(gt[j].q))) * 180.0 / kPi);
    }
    if (s.translation_errors_m.empty()) continue;
    s.translation_m = compute_stats(s.translation_errors_m);
    s.translation_percent = compute_stats(pct);
    s.yaw_deg = compute_stats(yaw);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace fusionmap
