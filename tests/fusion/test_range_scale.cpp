// The range scale estimated online (fusion/range_scale.hpp): the estimator on its own, then the
// filter in ranges mode on the default scenarios (the air 2 deg C off) and in a room that warms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "fusion/ips_calibration.hpp"
#include "fusion/range_scale.hpp"
#include "fusion_test_util.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {
namespace {

using namespace fusionmap::test;

FusionConfig ranges_config(bool online) {
  FusionConfig c = default_fusion_config();
  c.ips.mode = "ranges";
  c.ips.online_scale.enabled = online;
  c.finalize();
  return c;
}

double air_scale(const Scenario& sc, double t) {
  return 1.0 + sc.ips.temperature_coeff_per_c * (sc.ips.temperature_offset_c + sc.ips.temperature_rate_c_per_s * t);
}

// Ranges 0.4 % long with 1 cm noise and 5 % multipath of 0.2-1 m: the fit finds the scale within
// 3e-4 (its std over a window of 2,000 ranges of 1-5 m is 7e-5; measured 1.3e-4 off) and leaves
// the multipath out; before min_samples it claims nothing.
TEST(RangeScale, TheFitFindsTheScaleAndCutsTheMultipath) {
  RangeScaleConfig cfg;
  cfg.enabled = true;
  RangeScaleEstimator est(cfg, 0.01);
  Rng rng(7);
  for (int i = 0; i < cfg.min_samples - 1; ++i) {
    const double d = rng.uniform(1.0, 5.0);
    est.observe(1.004 * d + rng.normal(0.0, 0.01), d, 1e-4);
  }
  EXPECT_EQ(est.scale(), 1.0) << "no estimate before min_samples";
  EXPECT_EQ(est.refits(), 0);
  for (int i = 0; i < 3000; ++i) {
    const double d = rng.uniform(1.0, 5.0);
    const double multipath = rng.bernoulli(0.05) ? rng.uniform(0.2, 1.0) : 0.0;
    est.observe(1.004 * d + rng.normal(0.0, 0.01) + multipath, d, 1e-4);
  }
  std::printf("scale %.6f after %d refits, %ld of %d ranges in the last fit\n", est.scale(), est.refits(), est.used(),
              cfg.window);
  EXPECT_NEAR(est.scale(), 1.004, 3e-4);
  EXPECT_LT(est.used(), static_cast<long>(0.97 * cfg.window)) << "the multipath must be cut";
  EXPECT_GT(est.used(), static_cast<long>(0.9 * cfg.window));
  est.observe(std::numeric_limits<double>::quiet_NaN(), 1.0, 0.0);  // Ignored, not a crash.
  EXPECT_NEAR(est.scale(), 1.004, 3e-4);
}

TEST(RangeScale, BadKeysAreNamed) {
  RangeScaleConfig c;
  c.window = 5;
  EXPECT_NE(error_of([&] { c.check("f.yaml"); }).find("ips.online_scale.window"), std::string::npos);
  c = {};
  c.min_samples = c.window + 1;
  EXPECT_NE(error_of([&] { c.check("f.yaml"); }).find("ips.online_scale.min_samples"), std::string::npos);
  c = {};
  c.prior_std = 0.0;
  EXPECT_NE(error_of([&] { c.check("f.yaml"); }).find("ips.online_scale.prior_std"), std::string::npos);
  FusionConfig f = default_fusion_config();
  f.ips.online_scale.enabled = true;  // Position mode: nothing to scale.
  EXPECT_NE(error_of([&] { f.finalize(); }).find("needs ips.mode: ranges"), std::string::npos);
}

// The default scenarios (the air 2 deg C off: every range 0.34 % long), seeds 1-5, fused in
// ranges mode with nothing calibrated. The online scale ends within 1e-3 of the truth on every
// run, as the batch calibration's does, and takes a fifth or more off the error (measured:
// 17.4-22.5 -> 13.3-14.1 mm; end error mean within +-1.2e-4, worst 5.0e-4 to 7.3e-4, where the
// batch calibration's worst is 6.6e-4 to 8.8e-4). The batch calibration of the scale alone does a little better on such a
// run (12.7-13.0 mm, IpsCalibration.*): it knows the scale from the first second, where the
// online fit needs min_samples ranges (8 s) before its first estimate.
TEST(RangeScale, OnlineItFindsTheAirsScaleOnTheDefaultScenarios) {
  for (const char* name : {"paper_v015_w039", "paper_v015_w078", "paper_v030_w039", "paper_v030_w078"}) {
    const Scenario sc = builtin(name);
    double raw = 0, online = 0, worst = 0, mean_err = 0;
    constexpr int kSeeds = 5;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      const SimulationResult sim = simulate(sc, seed);
      const Trajectory& gt = sim.dataset.groundtruth;
      raw += ate_of(gt, to_trajectory(run_fusion(sim.dataset, ranges_config(false)).filtered)).translation_m.mean / kSeeds;
      const FusionRun r = run_fusion(sim.dataset, ranges_config(true));
      EXPECT_TRUE(r.health.ok()) << name << " seed " << seed;
      online += ate_of(gt, to_trajectory(r.filtered)).translation_m.mean / kSeeds;
      worst = std::max(worst, std::abs(r.range_scale - air_scale(sc, 0.0)));
      mean_err += (r.range_scale - air_scale(sc, 0.0)) / kSeeds;
    }
    std::printf("%-16s ranges %.2f mm -> online scale %.2f mm; scale error at the end: mean %+.5f, worst %.5f\n", name,
                raw * 1e3, online * 1e3, mean_err, worst);
    EXPECT_LT(worst, 1e-3) << name;
    EXPECT_LT(online, 0.8 * raw) << name;
  }
}

// A run too short for the first fit (5 s: about 200 ranges, min_samples 400) fuses the ranges as
// they come, and the log says why there is no estimate rather than printing a scale of 1.
TEST(RangeScale, ARunTooShortForTheFirstFitSaysSo) {
  Scenario sc = builtin("paper_v030_w078");
  sc.duration_s = 5.0;
  const SimulationResult sim = simulate(sc, 1);
  const FusionRun on = run_fusion(sim.dataset, ranges_config(true));
  EXPECT_EQ(on.range_scale, 1.0);
  EXPECT_NE(on.range_scale_note.find("no online estimate"), std::string::npos) << on.range_scale_note;
  EXPECT_NE(on.range_scale_note.find("ips.online_scale.min_samples"), std::string::npos) << on.range_scale_note;
  const FusionRun off = run_fusion(sim.dataset, ranges_config(false));
  ASSERT_EQ(on.filtered.size(), off.filtered.size());
  for (std::size_t i = 0; i < on.filtered.size(); ++i) EXPECT_EQ(on.filtered[i].x, off.filtered[i].x) << i;
  EXPECT_TRUE(off.range_scale_note.empty());
}

// A room that warms 3 deg C in 5 minutes (the HVAC starting): the ranges go from 0.34 % to 0.85 %
// long. A fixed scale, even the best one (the truth at mid-run, which the batch calibration finds:
// 1.0060 for 1.00595 on a 600 s run), is off by 0.25 % at either end; the online one follows the
// air. paper_v030_w078, 300 s, seeds 1-3. Measured: ranges 32.2 mm, the best fixed scale
// 15.3 mm, online 14.0 mm, its end value within 5.2e-4 of the air's (1.0085).
TEST(RangeScale, OnlineItFollowsTheAirAsTheRoomWarms) {
  Scenario sc = builtin("paper_v030_w078");
  sc.duration_s = 300;
  sc.ips.temperature_rate_c_per_s = 0.01;
  double raw = 0, fixed = 0, online = 0, end_err = 0;
  constexpr int kSeeds = 3;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const SimulationResult sim = simulate(sc, seed);
    const Trajectory& gt = sim.dataset.groundtruth;
    raw += ate_of(gt, to_trajectory(run_fusion(sim.dataset, ranges_config(false)).filtered)).translation_m.mean / kSeeds;
    Dataset best_fixed = sim.dataset;
    best_fixed.calibration.ips_range_scale = air_scale(sc, 0.5 * sc.duration_s);
    fixed += ate_of(gt, to_trajectory(run_fusion(best_fixed, ranges_config(false)).filtered)).translation_m.mean / kSeeds;
    const FusionRun r = run_fusion(sim.dataset, ranges_config(true));
    EXPECT_TRUE(r.health.ok()) << "seed " << seed;
    online += ate_of(gt, to_trajectory(r.filtered)).translation_m.mean / kSeeds;
    end_err = std::max(end_err, std::abs(r.range_scale - air_scale(sc, sc.duration_s)));
    std::printf("  seed %d: %s; the air's at the end %.5f\n", seed, r.range_scale_note.c_str(), air_scale(sc, sc.duration_s));
  }
  std::printf("warming room: ranges %.2f mm | the best fixed scale %.2f mm | online %.2f mm, worst end error %.5f\n",
              raw * 1e3, fixed * 1e3, online * 1e3, end_err);
  EXPECT_LT(end_err, 6e-4) << "the online scale must follow the air to its end value";
  EXPECT_LT(online, fixed) << "the online scale must beat the best fixed one in a warming room";
  EXPECT_LT(online, 0.6 * raw);
}

}  // namespace
}  // namespace fusionmap::fusion
