#include "fusion/rep105.hpp"

#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/bag_measurements.hpp"

namespace fusionmap::fusion {

bool has_absolute_sources(const BagFusionConfig& cfg) { return !cfg.ips.empty() || !cfg.range.empty(); }

bool splits_rep105(const BagFusionConfig& cfg) { return has_absolute_sources(cfg) && cfg.world_frame != cfg.map_frame; }

Rep105Configs split_rep105(const BagFusionConfig& cfg) {
  Rep105Configs out{cfg, cfg};
  out.local.ips.clear();
  out.local.range.clear();
  out.global.world_frame = cfg.map_frame;
  out.global.place_at_first_fix = true;
  return out;
}

StepStats largest_step(const Trajectory& tr) {
  StepStats s;
  for (std::size_t k = 1; k < tr.size(); ++k) {
    const double d = (tr[k].p - tr[k - 1].p).norm();
    if (d > s.largest_m) {
      s.largest_m = d;
      s.at_t = tr[k].t;
    }
    s.largest_rad = std::max(s.largest_rad, std::abs(wrap_angle(yaw_from_quat(tr[k].q) - yaw_from_quat(tr[k - 1].q))));
    if (k < 2) continue;
    const double jump = (tr[k].p - 2.0 * tr[k - 1].p + tr[k - 2].p).norm();
    if (jump > s.largest_jump_m) {
      s.largest_jump_m = jump;
      s.jump_at_t = tr[k].t;
    }
  }
  return s;
}

Trajectory map_to_odom(const Trajectory& map_base, const Trajectory& odom_base) {
  Trajectory out;
  std::size_t j = 0;
  for (const auto& g : map_base) {
    while (j < odom_base.size() && odom_base[j].t < g.t) ++j;
    if (j == odom_base.size()) break;
    if (odom_base[j].t != g.t) continue;
    const Eigen::Isometry3d T_map_base = Eigen::Translation3d(g.p) * g.q;
    const Eigen::Isometry3d T_odom_base = Eigen::Translation3d(odom_base[j].p) * odom_base[j].q;
    const Eigen::Isometry3d T = T_map_base * T_odom_base.inverse();
    out.push_back({g.t, T.translation(), Eigen::Quaterniond(T.linear()).normalized()});
  }
  return out;
}

Rep105Run fuse_bag_rep105(const Bag& bag, const BagFusionConfig& cfg) {
  if (!has_absolute_sources(cfg)) {
    throw Error("REP-105 fusion: the config has no absolute source (ips, range): odom -> base_link is the only frame");
  }
  if (cfg.world_frame == cfg.map_frame) {
    throw Error("REP-105 fusion: the world frame is the map already: one estimate");
  }
  const Rep105Configs c = split_rep105(cfg);
  if (configured_sources(c.local).empty()) {
    throw Error("REP-105 fusion: every source is absolute (ips, range): nothing gives a continuous odom -> base_link");
  }
  Rep105Run run;
  run.local = fuse_bag(bag, c.local);
  run.global = fuse_bag(bag, c.global);
  run.map_to_odom = map_to_odom(run.global.filtered, run.local.filtered);
  run.odom_steps = largest_step(run.local.filtered);
  return run;
}

}  // namespace fusionmap::fusion
