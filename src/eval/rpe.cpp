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

/// (ids[0], ids[1]), (ids[1], ids[2]), ...
PosePairs consecutive(const std::vector<std::size_t>& ids) {
  PosePairs pairs;
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

PosePairs pairs_by_index(std::size_t n, std::size_t delta, bool all_pairs) {
  if (all_pairs) {
    PosePairs pairs;
    for (std::size_t i = 0; i + delta < n; ++i) pairs.emplace_back(i, i + delta);
    return pairs;
  }
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < n; i += delta) ids.push_back(i);
  return consecutive(ids);
}

/// evo's consecutive rule: the indices where the path length since the last recorded index first
/// reaches delta (the sum restarts at 0 there; pose 0 is not recorded).
PosePairs pairs_by_path_consecutive(const Trajectory& poses, double delta) {
  std::vector<std::size_t> ids;
  double path = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    path += (poses[i].p - poses[i - 1].p).norm();
    if (path >= delta) {
      ids.push_back(i);
      path = 0.0;
    }
  }
  return consecutive(ids);
}

/// The j > i minimising |(d[j] - d[i]) - delta|, the first on a tie (numpy's argmin); d is sorted.
std::size_t nearest_after(const std::vector<double>& d, std::size_t i, double delta) {
  const auto off = [&](std::size_t j) { return std::abs((d[j] - d[i]) - delta); };
  const auto it = std::partition_point(d.begin() + static_cast<long>(i) + 1, d.end(),
                                       [&](double x) { return x - d[i] < delta; });
  std::size_t k = static_cast<std::size_t>(it - d.begin());
  if (k == d.size() || (k > i + 1 && off(k - 1) <= off(k))) --k;
  while (k > i + 1 && off(k - 1) == off(k)) --k;
  return k;
}

PosePairs pairs_by_path_all(const Trajectory& poses, double delta, double tol) {
  const std::vector<double> d = distances_travelled(poses);
  PosePairs pairs;
  for (std::size_t i = 0; i + 1 < d.size(); ++i) {
    const std::size_t j = nearest_after(d, i, delta);
    if (std::abs((d[j] - d[i]) - delta) <= tol) pairs.emplace_back(i, j);
  }
  return pairs;
}

PosePairs pairs_by_time(const Trajectory& poses, double delta, bool all_pairs) {
  std::vector<double> t(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) t[i] = poses[i].t;
  PosePairs pairs;
  for (std::size_t i = 0; i < t.size();) {
    const std::size_t j = first_reaching(t, i, delta);
    if (j == std::string::npos) break;
    pairs.emplace_back(i, j);
    i = all_pairs ? i + 1 : j;
  }
  return pairs;
}

const char* unit_name(DeltaUnit u) {
  switch (u) {
    case DeltaUnit::kFrames: return "frames";
    case DeltaUnit::kMetres: return "m";
    case DeltaUnit::kSeconds: return "s";
  }
  return "?";
}

}  // namespace

PosePairs rpe_pairs(const Trajectory& poses, const RpeOptions& opt) {
  if (!(opt.delta > 0)) throw Error("RPE: delta must be > 0");
  switch (opt.unit) {
    case DeltaUnit::kFrames:
      if (opt.delta != std::floor(opt.delta)) {
        throw Error(fmt::format("RPE: delta in frames must be a whole number, got {}", opt.delta));
      }
      return pairs_by_index(poses.size(), static_cast<std::size_t>(opt.delta), opt.all_pairs);
    case DeltaUnit::kMetres:
      return opt.all_pairs ? pairs_by_path_all(poses, opt.delta, opt.rel_delta_tol * opt.delta)
                           : pairs_by_path_consecutive(poses, opt.delta);
    case DeltaUnit::kSeconds: return pairs_by_time(poses, opt.delta, opt.all_pairs);
  }
  return {};
}

RpeResult compute_rpe(const Trajectory& gt, const Trajectory& est, const RpeOptions& opt) {
  if (gt.size() != est.size()) throw Error("RPE: the trajectories must be matched pose for pose");
  const PosePairs pairs = rpe_pairs(opt.pairs_from_reference ? gt : est, opt);
  if (pairs.empty()) {
    throw Error(fmt::format("RPE: no pose pair is {} {} apart on the {}", opt.delta, unit_name(opt.unit),
                            opt.pairs_from_reference ? "ground truth" : "estimate"));
  }
  std::vector<double> te, re;
  for (const auto& [i, j] : pairs) {
    const Eigen::Isometry3d dg = gt[i].T().inverse() * gt[j].T();
    const Eigen::Isometry3d de = est[i].T().inverse() * est[j].T();
    const Eigen::Isometry3d E = dg.inverse() * de;
    te.push_back(E.translation().norm());
    re.push_back(Eigen::AngleAxisd(E.linear()).angle() * 180.0 / kPi);
  }
  RpeResult r;
  r.pairs = pairs.size();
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
