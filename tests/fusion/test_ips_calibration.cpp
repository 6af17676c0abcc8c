// Self-calibration of the IPS range scale in ranges mode (fusion/ips_calibration.hpp), and the
// floor the beacon survey leaves once the scale is calibrated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "core/angles.hpp"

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
    // 11.0-11.2), worst scale errors 0.00066-0.00088 against the 0.0034 offset; scale and beacons
    // 9.67-10.36 mm (smoother 7.48-8.45), beacon xy error 13.1 -> 8.1-8.9 mm. One round (the
    // beacons refined once): 9.84-10.44 mm; a third round adds nothing (within 0.03 mm). Tried
    // and left: segments of 1, 2, 3, 15 and 30 s, segments tied to their neighbours, segments of
    // a wheels-and-IMU path, a looser survey prior; none gains on every setting.
    EXPECT_LT(worst_scale, 0.001) << name;
    EXPECT_LT(cal, 0.85 * fixes) << name;
    EXPECT_LT(cal, 0.0135) << name;
    EXPECT_LT(refined_err, 0.75 * survey_err) << name;
    EXPECT_LT(full, 0.85 * cal) << name;
    EXPECT_LT(full, 0.0105) << name;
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

/// The survey's own frame: the rigid (x, y, yaw) motion that best maps the true beacons onto the
/// surveyed ones. The ranges, the wheels and the IMU see only relative geometry, so no
/// calibration from a recording can tell this motion from the truth: the survey alone fixes it.
struct SurveyGauge {
  Eigen::Vector2d c_true = Eigen::Vector2d::Zero(), c_survey = Eigen::Vector2d::Zero();
  Eigen::Rotation2Dd R{0.0};
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const { return R * (p - c_true) + c_survey; }
};

SurveyGauge survey_gauge(const std::vector<Beacon>& truth, const std::vector<Beacon>& survey) {
  SurveyGauge g;
  const double n = static_cast<double>(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    g.c_true += truth[i].p_in_map.head<2>() / n;
    g.c_survey += survey[i].p_in_map.head<2>() / n;
  }
  double cross = 0.0, dot = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Eigen::Vector2d a = truth[i].p_in_map.head<2>() - g.c_true, b = survey[i].p_in_map.head<2>() - g.c_survey;
    cross += a.x() * b.y() - a.y() * b.x();
    dot += a.dot(b);
  }
  g.R = Eigen::Rotation2Dd(std::atan2(cross, dot));
  return g;
}

/// The beacons that the ranges give when the path is known but for one rigid motion: every valid
/// range against the true mobile-beacon position at its emission, the motion (x, y, yaw) and the
/// beacons solved together, with the survey as the prior (Gauss-Newton; multipath left out as the
/// calibration does). No estimated path can do better than the true one.
std::vector<Beacon> beacons_from_the_true_path(const SimulationResult& sim, double scale, double noise_m) {
  std::map<double, Eigen::Vector3d> hedge_at;
  for (const IpsTruth& t : sim.ips_truth) hedge_at[t.t] = t.p_hedge_in_map;
  const std::vector<Beacon>& survey = sim.dataset.calibration.beacons;
  std::map<int, int> index_of;
  for (std::size_t i = 0; i < survey.size(); ++i) index_of[survey[i].address] = static_cast<int>(i);
  struct Obs {
    Eigen::Vector3d p;
    int beacon;
    double r;
  };
  std::vector<Obs> obs;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const IpsRange& r : sim.dataset.ips_ranges) {
    const auto it = hedge_at.find(r.t);
    if (!r.valid || it == hedge_at.end()) continue;
    obs.push_back({it->second, index_of.at(r.beacon_address), r.distance_m / scale});
    c += it->second.head<2>();
  }
  c /= static_cast<double>(obs.size());
  const int nb = static_cast<int>(survey.size()), n = 3 + 3 * nb;
  Eigen::VectorXd th = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < nb; ++i) th.segment<3>(3 + 3 * i) = survey[i].p_in_map;
  const double w = 1.0 / (noise_m * noise_m), w_survey = 1.0 / (0.01 * 0.01), w_motion = 1.0 / (0.05 * 0.05);
  for (int iter = 0; iter < 10; ++iter) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (const Obs& o : obs) {
      const Eigen::Vector2d q = o.p.head<2>() - c;
      const Eigen::Vector2d p = c + rotate2(th[2], q) + th.head<2>();
      const Eigen::Vector3d v = Eigen::Vector3d(p.x(), p.y(), o.p.z()) - th.segment<3>(3 + 3 * o.beacon);
      const double e = v.norm() - o.r;
      if (std::abs(e) > 5.0 * noise_m) continue;  // Multipath.
      const Eigen::Vector3d u = v.normalized();
      Eigen::Matrix<double, 6, 1> J;
      J << u.x(), u.y(), u.head<2>().dot(rotate2(th[2] + kPi / 2, q)), -u;
      const int idx[6] = {0, 1, 2, 3 + 3 * o.beacon, 4 + 3 * o.beacon, 5 + 3 * o.beacon};
      for (int a = 0; a < 6; ++a) {
        g[idx[a]] += w * J[a] * e;
        for (int b = 0; b < 6; ++b) A(idx[a], idx[b]) += w * J[a] * J[b];
      }
    }
    for (int k = 0; k < 3; ++k) {
      A(k, k) += w_motion;
      g[k] += w_motion * th[k];
    }
    for (int k = 3; k < n; ++k) {
      A(k, k) += w_survey;
      g[k] += w_survey * (th[k] - survey[(k - 3) / 3].p_in_map[(k - 3) % 3]);
    }
    th += A.ldlt().solve(-g);
  }
  std::vector<Beacon> out = survey;
  for (int i = 0; i < nb; ++i) out[i].p_in_map = th.segment<3>(3 + 3 * i);
  return out;
}

double mean_ate(const SimulationResult& sim, Dataset d) {
  return ate_of(sim.dataset.groundtruth, to_trajectory(run_fusion(d, ranges_config()).filtered)).translation_m.mean;
}

// How far below the 10 mm goal a self-calibration can go, on the default scenarios (every error
// on). Three bounds, each fused in ranges mode with the true range scale:
// - the gauge alone: the survey's rigid-motion error, which no recording can see, moves the whole
//   trajectory (6.8-7.0 mm on average; any unbiased estimator's mean error is at least this);
// - the true beacons in the survey's frame, a perfect calibration: 9.14-9.96 mm;
// - the beacons the ranges give with the true path known but for one rigid motion, the best a
//   calibration from this recording can hope for: 9.40-9.93 mm (their 1.6-2.2 mm from the
//   survey-frame truth can as well help as hurt the filter by 0.1 mm).
// So the goal lies 0.07-0.6 mm above what the ranges allow. It is not out of reach, but there is
// little to spare: the calibration (9.67-10.36 mm, above) is 0.16-0.59 mm above the last bound,
// its beacons 2.7-5.4 mm from the survey-frame truth.
TEST(IpsCalibration, WhatTheSurveysFrameAndTheRangesLeaveBelowTheGoal) {
  for (const char* name : kPaper) {
    const Scenario sc = builtin(name);
    double gauge = 0, perfect = 0, true_path = 0, shape = 0;
    for (int seed = 1; seed <= kCalibrationSeeds; ++seed) {
      const SimulationResult sim = simulate(sc, seed);
      const SurveyGauge gg = survey_gauge(sim.true_beacons, sim.dataset.calibration.beacons);
      double moved = 0.0;
      for (const StampedPose& p : sim.dataset.groundtruth) moved += (gg.apply(p.p.head<2>()) - p.p.head<2>()).norm();
      gauge += moved / static_cast<double>(sim.dataset.groundtruth.size()) / kCalibrationSeeds;
      Dataset d = with_scale(sim.dataset, true_scale(sc));
      d.calibration.beacons = sim.true_beacons;
      for (std::size_t i = 0; i < d.calibration.beacons.size(); ++i)
        d.calibration.beacons[i].p_in_map.head<2>() = gg.apply(sim.true_beacons[i].p_in_map.head<2>());
      const std::vector<Beacon> best = beacons_from_the_true_path(sim, true_scale(sc), sc.ips.range_noise_m);
      for (std::size_t i = 0; i < best.size(); ++i)
        shape += (best[i].p_in_map - d.calibration.beacons[i].p_in_map).head<2>().norm() /
                 (kCalibrationSeeds * static_cast<double>(best.size()));
      perfect += mean_ate(sim, d) / kCalibrationSeeds;
      d.calibration.beacons = best;
      true_path += mean_ate(sim, d) / kCalibrationSeeds;
    }
    std::printf("%-16s the survey's frame alone %.2f mm | true beacons in it %.2f mm | beacons from the ranges on the "
                "true path %.2f mm (%.2f mm from the true ones in the survey's frame)\n",
                name, gauge * 1e3, perfect * 1e3, true_path * 1e3, shape * 1e3);
    EXPECT_GT(gauge, 0.006) << name << ": the survey's frame error";
    EXPECT_LT(gauge, perfect) << name;
    EXPECT_LT(true_path, 0.010) << name << ": if this fails, the goal is out of reach of any calibration";
    EXPECT_LT(shape, 0.003) << name;
  }
}

}  // namespace
}  // namespace fusionmap::fusion
