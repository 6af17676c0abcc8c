#include "eval/associate.hpp"

#include "core/stamps.hpp"

#include <algorithm>
#include <cmath>

namespace fusionmap {

namespace {
/// Index of the stamp in `stamps` (sorted) nearest to t (ties: the earlier one, as numpy argmin).
std::size_t nearest(const std::vector<double>& stamps, double t) {
  auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (it == stamps.begin()) return 0;
  if (it == stamps.end()) return stamps.size() - 1;
  const std::size_t hi = static_cast<std::size_t>(it - stamps.begin());
  return (std::abs(stamps[hi] - t) < std::abs(stamps[hi - 1] - t)) ? hi : hi - 1;
}
}  // namespace

namespace {
Association associate_greedy_tum(const Trajectory& gt, const Trajectory& est, const AssociationOptions& opt) {
  std::vector<double> tg(gt.size()), te(est.size());
  for (std::size_t i = 0; i < gt.size(); ++i) tg[i] = gt[i].t;
  for (std::size_t j = 0; j < est.size(); ++j) te[j] = est[j].t;
  Association a;
  for (const auto& [i, j] : associate_greedy(tg, te, opt.max_diff_s, opt.offset_s)) {
    a.gt_index.push_back(i);
    a.est_index.push_back(j);
  }
  return a;
}
}  // namespace

Association associate(const Trajectory& gt, const Trajectory& est, const AssociationOptions& opt) {
  Association a;
  if (gt.empty() || est.empty()) return a;
  if (opt.greedy) return associate_greedy_tum(gt, est, opt);
  std::vector<double> t_gt(gt.size()), t_est(est.size());
  for (std::size_t i = 0; i < gt.size(); ++i) t_gt[i] = gt[i].t;
  for (std::size_t i = 0; i < est.size(); ++i) t_est[i] = est[i].t + opt.offset_s;
  const bool gt_longer = gt.size() > est.size();
  const std::vector<double>& shorter = gt_longer ? t_est : t_gt;
  const std::vector<double>& longer = gt_longer ? t_gt : t_est;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    const std::size_t j = nearest(longer, shorter[i]);
    if (std::abs(longer[j] - shorter[i]) <= opt.max_diff_s) {
      a.gt_index.push_back(gt_longer ? j : i);
      a.est_index.push_back(gt_longer ? i : j);
    }
  }
  return a;
}

}  // namespace fusionmap
