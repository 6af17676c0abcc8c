#pragma once
// Simulate-then-fuse helpers for the fusion tests.
#include <cmath>

#include "core/angles.hpp"
#include "eval/metrics.hpp"
#include "fusion/runner.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::test {

inline Scenario builtin(const std::string& name) { return load_scenario(resolve_scenario(name)); }

struct FusedResult {
  SimulationResult sim;
  fusion::FusionRun run;
  AteResult ate;
};

inline AteResult ate_of(const Trajectory& gt, const Trajectory& est, AlignMode mode = AlignMode::kNone) {
  AteOptions o;
  o.align = mode;
  return compute_ate(gt, est, o);
}

inline FusedResult simulate_and_fuse(const Scenario& sc, uint64_t seed,
                                     const fusion::FusionConfig& cfg = fusion::default_fusion_config(),
                                     fusion::RunOptions ro = {}) {
  FusedResult r;
  r.sim = simulate(sc, seed);
  fusion::FusionConfig c = cfg;
  c.finalize();
  r.run = fusion::run_fusion(r.sim.dataset, c, ro);
  r.ate = ate_of(r.sim.dataset.groundtruth, fusion::to_trajectory(r.run.filtered));
  return r;
}

/// base_link positions implied by the raw IPS fixes (lever arm removed with the true yaw), stamped
/// at their emission time: the "raw IPS" trajectory the paper's fused result is compared with.
inline Trajectory raw_ips_trajectory(const SimulationResult& sim) {
  Trajectory t;
  const auto& gt = sim.dataset.groundtruth;
  for (const IpsFix& f : sim.dataset.ips) {
    if (!f.valid()) continue;
    const double tm = f.t_measured();
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(std::lround(tm * 100.0)), gt.size() - 1);
    const double yaw = yaw_from_quat(gt[k].q);
    const Eigen::Vector2d lever = rotate2(yaw, sim.dataset.calibration.p_hedge_in_base.head<2>());
    StampedPose p;
    p.t = std::round(tm * 100.0) / 100.0;  // On the ground truth's 100 Hz grid.
    if (!t.empty() && p.t <= t.back().t) continue;
    p.p = {f.p_hedge_in_map.x() - lever.x(), f.p_hedge_in_map.y() - lever.y(), 0.0};
    p.q = gt[k].q;
    t.push_back(p);
  }
  return t;
}

}  // namespace fusionmap::test
