// Self-calibration of the IPS range scale in ranges mode (fusion/ips_calibration.hpp), and the
// floor the beacon survey leaves once the scale is calibrated.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/error.hpp"
#include "fusion/ips_calibration.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::fusion {
namespace {

using namespace fusionmap::test;
constexpr int kCalibrationSeeds = 5;
const char* const kPaper[] = {"paper_v015_w039", "paper_v015_w078", "paper_v030_w039", "paper_v030_w078"};

FusionConfig ranges_config() {
  FusionConfig c = default_fusion_config();
  c.ips.mode = "ranges";
  c.finalize();
  return c;
}

Dataset with_scale(Dataset d, double scale) {
  d.calibration.ips_range_scale = scale;
  return d;
}

double true_scale(const Scenario& sc) { return 1.0 + sc.ips.temperature_coeff_per_c * sc.ips.temperature_offset_c; }

// The default scenarios' air is 2 deg C off the installation's: every range 0.34 % long, and the
// beacons are surveyed with 1 cm std per axis. The scale comes out of each recording to within
// 0.1 % (the survey's errors move it from seed to seed), the beacons come a third closer to the
// truth, and with both the ranges-mode filter is a third better than the device's fixes.
TEST(IpsCalibration, TheRangeScaleComesOutOfTheRecordingAndLowersTheError) {
  for (const char* name : kPaper) {
    const Scenario sc = builtin(name);
    double fixes = 0, raw = 0, cal = 0, cal_smooth = 0, worst_scale = 0, full = 0, full_smooth = 0;
    double survey_err = 0, refined_err = 0;
    for (int seed = 1; seed <= kCalibrationSeeds; ++seed) {
      const SimulationResult sim = simulate(sc, seed);
      RunOptions ro;
      ro.smooth = true;
      const IpsCalibrationResult c = calibrate_ips(sim.dataset, ranges_config());
      const FusionRun pos = run_fusion(sim.dataset, default_fusion_config());
      const FusionRun rng = run_fusion(sim.dataset, ranges_config());
      const FusionRun after = run_fusion(with_scale(sim.dataset, c.range_scale), ranges_config(), ro);
      const FusionRun both = run_fusion(apply_ips_calibration(sim.dataset, c), ranges_config(), ro);
      const Trajectory& gt = sim.dataset.groundtruth;
      fixes += ate_of(gt, to_trajectory(pos.filtered)).translation_m.mean / kCalibrationSeeds;
      raw += ate_of(gt, to_trajectory(rng.filtered)).translation_m.mean / kCalibrationSeeds;
      cal += ate_of(gt, to_trajectory(after.filtered)).translation_m.mean / kCalibrationSeeds;
      cal_smooth += ate_of(gt, to_trajectory(after.smoothed)).translation_m.mean / kCalibrationSeeds;
      full += ate_of(gt, to_trajectory(both.filtered)).translation_m.mean / kCalibrationSeeds;
      full_smooth += ate_of(gt, to_trajectory(both.smoothed)).translation_m.mean / kCalibrationSeeds;
      worst_scale = std::max(worst_scale, std::abs(c.range_scale - true_scale(sc)));
      const double per = 1.0 / (kCalibrationSeeds * static_cast<double>(c.beacons.size()));
      for (std::size_t i = 0; i < c.beacons.size(); ++i) {
        survey_err += (sim.dataset.calibration.beacons[i].p_in_map - sim.true_beacons[i].p_in_map).head<2>().norm() * per;
        refined_err += (c.beacons[i].p_in_map - sim.true_beacons[i].p_in_map).head<2>().norm() * per;
      }
      EXPECT_TRUE(after.health.ok()) << name << " seed " << seed;
      EXPECT_TRUE(both.health.ok()) << name << " seed " << seed;
      if (seed == 1) {
        for (const IpsCalibrationPass& p : c.passes) {
          std::printf("  %s seed 1: scale %.5f, rms %.4f -> %.4f m over %ld ranges\n", name, p.range_scale,
                      p.rms_before_m, p.rms_after_m, p.ranges);
        }
      }
    }
    std::printf("%-16s fixes %.2f mm | ranges %.2f mm | scale calibrated %.2f mm (smoother %.2f) | scale and beacons "
                "%.2f mm (smoother %.2f) | scale %.4f, worst error %.5f | beacon xy error %.1f -> %.1f mm\n",
                name, fixes * 1e3, raw * 1e3, cal * 1e3, cal_smooth * 1e3, full * 1e3, full_smooth * 1e3,
                true_scale(sc), worst_scale, survey_err * 1e3, refined_err * 1e3);
    // Measured: fixes 15.5-19.0 mm, ranges 17.4-22.5 mm, scale calibrated 12.7-13.0 mm (smoother
    // 11.0-11.2), worst scale errors 0.00067-0.00089 against the 0.0034 offset; scale and beacons
    // 9.84-10.44 mm (smoother 7.66-8.51), beacon xy error 13.1 -> 8.1-8.9 mm. (Segments of 15 s
    // instead of 6: 9.73-10.37 mm, beacons 8.3-9.4 mm; the 6 s default was chosen before.)
    EXPECT_LT(worst_scale, 0.001) << name;
    EXPECT_LT(cal, 0.85 * fixes) << name;
    EXPECT_LT(cal, 0.0135) << name;
    EXPECT_LT(refined_err, 0.75 * survey_err) << name;
    EXPECT_LT(full, 0.85 * cal) << name;
    EXPECT_LT(full, 0.0106) << name;
    EXPECT_LT(full_smooth, 0.009) << name;
  }
}

// With the ranges already right, the calibration leaves them so (no harm where there is nothing to fix).
TEST(IpsCalibration, ARightScaleStaysRight) {
  Scenario sc = builtin("paper_v030_w078");
  sc.ips.temperature_offset_c = 0.0;
  const SimulationResult sim = simulate(sc, 2);
  const IpsCalibrationResult c = calibrate_ips(sim.dataset, ranges_config());
  std::printf("no temperature offset: scale %.5f\n", c.range_scale);
  EXPECT_NEAR(c.range_scale, 1.0, 0.001);  // Measured: 1.00078 (seed 2's survey errors).
  EXPECT_THROW(calibrate_ips(sim.dataset, default_fusion_config()), Error) << "position mode has no ranges to scale";
}

// What the scale calibration alone leaves: the beacon map, surveyed with 1 cm std per axis.
// A noise-free IPS with that error alone (no range noise, multipath, misses, dropouts, host
// delays or temperature), fused in ranges mode with the true scale, is already more than 1 cm
// off on average: the error is the same for every range of a beacon, and the wheels and IMU
// measure motion, not where the map is. So the <= 10 mm goal is below the floor of any filter
// that takes the surveyed map as given (measured: 10.31 mm); the scale-calibrated default sits
// 1.25x above it. Refining the beacons goes below it (above: 9.84-10.44 mm).
TEST(IpsCalibration, TheBeaconSurveySetsAFloorAboveTheGoal) {
  double floor = 0.0;
  for (int seed = 1; seed <= kCalibrationSeeds; ++seed) {
    Scenario sc = without_systematic_errors(builtin("paper_v030_w078"));
    sc.ips.beacon_survey_std_m = builtin("paper_v030_w078").ips.beacon_survey_std_m;
    sc.ips.range_noise_m = 0.0;
    sc.ips.outlier_prob = sc.ips.beacon_miss_prob = sc.ips.dropout_prob = 0.0;
    floor += simulate_and_fuse(sc, seed, ranges_config()).ate.translation_m.mean / kCalibrationSeeds;
  }
  std::printf("noise-free ranges, true scale, surveyed beacons (1 cm): fused ATE %.2f mm\n", floor * 1e3);
  EXPECT_GT(floor, 0.01) << "the <= 1 cm goal is below the floor";
}

}  // namespace
}  // namespace fusionmap::fusion
