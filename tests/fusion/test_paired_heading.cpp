// Paired mobile beacons: the heading of the axis between two hedgehogs, fused as yaw. On the scan
// and the paper scenarios (every imperfection on, the paper runs' start heading unknown), each
// seed's dataset is fused with and without the heading; it must settle the yaw sooner and leave a
// smaller yaw error, and its NIS must match its noise.
#include <gtest/gtest.h>

#include <cstdio>

#include "fusion_test_util.hpp"

namespace fusionmap::fusion {

using namespace fusionmap::test;

namespace {

struct YawFigures {
  double rmse_deg = 0.0;     ///< Over the whole run, acquisition included.
  double settled_at_s = 0.0; ///< From then on the yaw error stays under 2 deg (the run's end: never).
};

YawFigures yaw_figures(const FusionRun& run, const Trajectory& gt) {
  YawFigures y;
  double sum2 = 0.0;
  int n = 0;
  std::size_t j = 0;
  y.settled_at_s = run.filtered.empty() ? 0.0 : run.filtered.back().t;
  bool settled = false;
  for (const FusedSample& f : run.filtered) {
    while (j + 1 < gt.size() && gt[j + 1].t <= f.t) ++j;
    const double e = std::abs(wrap_angle(f.x[PlanarState::kYaw] - yaw_from_quat(gt[j].q))) * 180.0 / kPi;
    sum2 += e * e;
    ++n;
    if (e >= 2.0) {
      settled = false;
    } else if (!settled) {
      settled = true;
      y.settled_at_s = f.t;
    }
  }
  if (!settled) y.settled_at_s = run.filtered.back().t;
  y.rmse_deg = std::sqrt(sum2 / std::max(n, 1));
  return y;
}

struct Summary {
  double rmse_without = 0, rmse_with = 0, settle_without = 0, settle_with = 0, ate_without = 0, ate_with = 0;
  double nis_sum = 0;
  long nis_dof = 0, accepted = 0, rejected = 0;
};

Summary run_scenario(const std::string& name, int seeds) {
  Scenario sc = builtin(name);
  sc.ips.paired_heading = true;
  sc.robot.paired_axis_yaw_in_base_rad = kPi / 2;  // The hedgehogs side by side, the second on the left.
  Summary s;
  for (int seed = 1; seed <= seeds; ++seed) {
    const SimulationResult sim = simulate(sc, static_cast<uint64_t>(seed));
    EXPECT_GT(sim.dataset.ips_heading.size(), sim.dataset.ips.size() * 9 / 10);
    FusionConfig with = default_fusion_config(), without = default_fusion_config();
    without.ips_heading.enabled = false;
    with.finalize();
    without.finalize();
    const FusionRun rw = run_fusion(sim.dataset, with), ro = run_fusion(sim.dataset, without);
    const YawFigures yw = yaw_figures(rw, sim.dataset.groundtruth), yo = yaw_figures(ro, sim.dataset.groundtruth);
    s.rmse_with += yw.rmse_deg / seeds;
    s.rmse_without += yo.rmse_deg / seeds;
    s.settle_with += yw.settled_at_s / seeds;
    s.settle_without += yo.settled_at_s / seeds;
    s.ate_with += ate_of(sim.dataset.groundtruth, to_trajectory(rw.filtered)).translation_m.mean / seeds;
    s.ate_without += ate_of(sim.dataset.groundtruth, to_trajectory(ro.filtered)).translation_m.mean / seeds;
    const SensorStats& h = rw.stats[kSensorIpsHeading];
    s.nis_sum += h.nis_sum;
    s.nis_dof += h.nis_dof;
    s.accepted += h.accepted;
    s.rejected += h.rejected_gate;
    EXPECT_EQ(ro.stats[kSensorIpsHeading].accepted, 0);
  }
  std::printf("%-16s yaw rmse %.2f -> %.2f deg, settled under 2 deg at %.1f -> %.1f s (mean of %d seeds); "
              "ATE %.1f -> %.1f mm; heading NIS/dof %.2f, %ld accepted, %ld gated\n",
              name.c_str(), s.rmse_without, s.rmse_with, s.settle_without, s.settle_with, seeds, s.ate_without * 1e3, s.ate_with * 1e3,
              s.nis_sum / std::max<long>(s.nis_dof, 1), s.accepted, s.rejected);
  return s;
}

}  // namespace

TEST(PairedHeading, SettlesTheYawSoonerAndCutsItsError) {
  for (const std::string name : {"scan", "paper_v015_w039", "paper_v030_w078"}) {
    const Summary s = run_scenario(name, 5);
    // Measured (5 seeds): yaw rmse 2.86 -> 0.53 deg (scan), 10.1 -> 2.3 (v0.15 w0.39), 9.7 -> 2.3
    // (v0.30 w0.78); settled at 21.4 / 6.4 / 5.5 s without, 0.7-0.8 s with.
    EXPECT_LT(s.rmse_with, 0.5 * s.rmse_without) << name;
    EXPECT_LT(s.settle_with, 2.0) << name;
    EXPECT_LT(s.settle_with, s.settle_without) << name;
    const double nis = s.nis_sum / static_cast<double>(s.nis_dof);
    EXPECT_GT(nis, 0.5) << name;
    EXPECT_LT(nis, 1.5) << name;
  }
}

}  // namespace fusionmap::fusion
