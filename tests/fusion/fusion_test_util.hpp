#pragma once
// Simulate-then-fuse helpers for the fusion tests.
#include <cmath>

#include "core/angles.hpp"
#include "eval/metrics.hpp"
#include "fusion/runner.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::test {

inline Scenario builtin(const std::string& name) { return load_scenario(resolve_scenario(name)); }

/// The scenario without the imperfections no filter of these sensors can remove or is told
/// about: the IPS's systematic errors (temperature scale, per-beacon scale, beacon survey), the
/// unreported host delays and stamp jitter of every sensor, the IMU's scale and axis errors, and
/// the unknown start heading. Random noise, multipath, dropouts, slip and wheel calibration stay.
inline Scenario without_systematic_errors(Scenario sc) {
  sc.start_yaw_spread_deg = 0.0;
  sc.ips.temperature_offset_c = 0.0;
  sc.ips.beacon_scale_error_min = sc.ips.beacon_scale_error_max = 0.0;
  sc.ips.beacon_survey_std_m = 0.0;
  sc.ips.host_delay_mean_s = sc.ips.host_delay_std_s = sc.ips.host_delay_min_s = sc.ips.host_delay_max_s = 0.0;
  sc.wheels.stamp_delay_min_s = sc.wheels.stamp_delay_max_s = 0.0;
  sc.imu.stamp_delay_min_s = sc.imu.stamp_delay_max_s = 0.0;
  sc.imu.gyro_scale_error_std = sc.imu.accel_scale_error_std = 0.0;
  sc.imu.gyro_misalignment_std_deg = sc.imu.accel_misalignment_std_deg = 0.0;
  return sc;
}

/// The true start heading of this seed's run (the scenario's plus its start_yaw_offset).
inline double true_start_yaw(const Scenario& sc, uint64_t seed) { return sc.start.z() + start_yaw_offset(sc, seed); }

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

/// How the heading was acquired: yaw error against the ground truth over the run, and the first
/// output time at which the filter's yaw std is below 2 degrees.
struct HeadingFigures {
  double yaw_rmse_deg = 0.0, yaw_max_deg = 0.0;
  double t_std_below_2deg = -1.0;  ///< -1: never.
};
inline HeadingFigures heading_figures(const FusedResult& r) {
  HeadingFigures h;
  const auto& gt = r.sim.dataset.groundtruth;
  double sum2 = 0.0;
  int n = 0;
  for (const fusion::FusedSample& f : r.run.filtered) {
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(std::lround(f.t * 100.0)), gt.size() - 1);
    const double e = std::abs(wrap_angle(f.x[fusion::PlanarState::kYaw] - yaw_from_quat(gt[k].q))) * 180.0 / kPi;
    sum2 += e * e;
    ++n;
    h.yaw_max_deg = std::max(h.yaw_max_deg, e);
    const double std_deg = std::sqrt(f.P(fusion::PlanarState::kYaw, fusion::PlanarState::kYaw)) * 180.0 / kPi;
    if (h.t_std_below_2deg < 0 && std_deg < 2.0) h.t_std_below_2deg = f.t;
  }
  h.yaw_rmse_deg = std::sqrt(sum2 / std::max(n, 1));
  return h;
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
