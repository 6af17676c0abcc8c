#include "eval/associate.hpp"

#include "core/stamps.hpp"

#include <algorithm>
#include <cmath>

namespace fusionmap {

namespace {
/// Index of the stamp in `stamps` (sorted, equal stamps allowed) nearest to t; on a tie the first
/// such row, as numpy's argmin over |stamps - t| in evo.
std::size_t nearest(const std::vector<double>& stamps, double t) {
  auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  std::size_t k = static_cast<std::size_t>(it - stamps.begin());
  if (k == stamps.size() || (k > 0 && std::abs(stamps[k - 1] - t) <= std::abs(stamps[k] - t))) --k;
  while (k > 0 && std::abs(stamps[k - 1] - t) == std::abs(stamps[k] - t)) --k;
  return k;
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
  // As evo's associate_trajectories(ref, est): it iterates the estimate unless the estimate is
  // strictly longer, and applies the offset to the stamps it searches (+ to the estimate's, - to
  // the ground truth's).
  const bool est_longer = est.size() > gt.size();
  std::vector<double> t_gt, t_est;
  for (const auto& g : gt) t_gt.push_back(est_longer ? g.t : g.t - opt.offset_s);
  for (const auto& e : est) t_est.push_back(est_longer ? e.t + opt.offset_s : e.t);
  const std::vector<double>& shorter = est_longer ? t_gt : t_est;
  const std::vector<double>& longer = est_longer ? t_est : t_gt;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    const std::size_t j = nearest(longer, shorter[i]);
    if (std::abs(longer[j] - shorter[i]) <= opt.max_diff_s) {
      a.gt_index.push_back(est_longer ? i : j);
      a.est_index.push_back(est_longer ? j : i);
    }
  }
  return a;
}

}  // namespace fusionmap
