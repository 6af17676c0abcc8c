#include <gtest/gtest.h>

#include <cmath>

#include "sim/ips_sim.hpp"
#include "core/multilateration.hpp"
#include "sim/pose_helpers.hpp"
#include "sim/sim_test_util.hpp"

namespace fusionmap {

using namespace fusionmap::test;

namespace {
std::vector<Eigen::Vector3d> beacon_positions(const Calibration& c) {
  std::vector<Eigen::Vector3d> b;
  for (const auto& x : c.beacons) b.push_back(x.p_in_map);
  return b;
}

struct FixStats {
  Eigen::Vector2d mean_err = Eigen::Vector2d::Zero();
  Eigen::Vector2d std_err = Eigen::Vector2d::Zero();
  int n = 0;
};

FixStats fix_error_stats(const IpsSimOutput& out) {
  FixStats s;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum2 = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < out.fixes.size(); ++i) {
    if (!out.fixes[i].valid()) continue;
    const Eigen::Vector2d e = (out.fixes[i].p_hedge_in_map - out.truth[i].p_hedge_in_map).head<2>();
    sum += e;
    sum2 += e.cwiseProduct(e);
    ++s.n;
  }
  s.mean_err = sum / s.n;
  s.std_err = (sum2 / s.n - s.mean_err.cwiseProduct(s.mean_err)).cwiseSqrt();
  return s;
}
}  // namespace

TEST(Multilateration, ExactRangesGiveExactPoint) {
  const std::vector<Eigen::Vector3d> b{{0, 0, 2.5}, {6, 0, 2.4}, {6, 5, 2.6}, {0, 5, 2.45}};
  const Eigen::Vector3d p(2.3, 1.7, 0.3);
  std::vector<double> r;
  for (const auto& x : b) r.push_back((p - x).norm());
  const MultilaterationResult m = multilaterate(b, r, Eigen::Vector3d(3, 2.5, 0));
  EXPECT_TRUE(m.converged);
  EXPECT_LT((m.p - p).norm(), 1e-6);
  // Three beacons still solve it (square system), from below.
  const MultilaterationResult m3 = multilaterate({b[0], b[1], b[2]}, {r[0], r[1], r[2]}, Eigen::Vector3d(3, 2.5, 0));
  EXPECT_LT((m3.p - p).norm(), 1e-6);
}

// The fix error std over 10^4 fixes is within 10 % of what the range noise and geometry predict
// (sigma^2 (J^T J)^-1), at two places whose geometry differs.
TEST(IpsSim, FixErrorMatchesGeometryPrediction) {
  for (const Eigen::Vector3d& start : {Eigen::Vector3d(3.0, 2.5, 0.0), Eigen::Vector3d(0.8, 0.7, 0.6)}) {
    Scenario sc = quiet_scenario(10000.0 / 12.0 + 1.0, {wait(1e4)});
    sc.start = start;
    const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
    Rng rng(11, "ips");
    const IpsSimOutput out = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng);
    ASSERT_GE(out.fixes.size(), 10000u);
    const FixStats s = fix_error_stats(out);
    const Eigen::Vector3d p = T_map_base(gt.at(0)) * sc.robot.p_hedge_in_base;
    const Eigen::Matrix3d C = multilateration_covariance(beacon_positions(sc.robot), p, sc.ips.range_noise_m);
    const Eigen::Vector2d predicted(std::sqrt(C(0, 0)), std::sqrt(C(1, 1)));
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(s.std_err[i] / predicted[i], 1.0, 0.10) << "axis " << i << " at " << start.transpose()
                                                          << ": measured " << s.std_err[i] << " predicted " << predicted[i];
      EXPECT_LT(std::abs(s.mean_err[i]), 4 * predicted[i] / std::sqrt(s.n) + 1e-4);
    }
  }
}

TEST(IpsSim, OutlierRateAsConfigured) {
  Scenario sc = quiet_scenario(2000.0, {wait(1e4)});
  sc.ips.outlier_prob = 0.05;
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(3, "ips");
  const IpsSimOutput out = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng);
  const double n = static_cast<double>(out.fixes.size());
  const double rate = out.outliers / n;
  EXPECT_NEAR(rate, 0.05, 4 * std::sqrt(0.05 * 0.95 / n));
  // Multipath makes the fix jump by roughly the excess distance: check the jump sizes.
  int big = 0, flagged = 0;
  for (std::size_t i = 0; i < out.fixes.size(); ++i) {
    if (out.truth[i].outlier_m == 0) continue;
    ++flagged;
    EXPECT_GE(out.truth[i].outlier_m, sc.ips.outlier_min_m);
    EXPECT_LE(out.truth[i].outlier_m, sc.ips.outlier_max_m);
    big += (out.fixes[i].p_hedge_in_map - out.truth[i].p_hedge_in_map).head<2>().norm() > 0.1;
  }
  EXPECT_EQ(flagged, out.outliers);
  EXPECT_GT(big, 0.8 * flagged);
}

TEST(IpsSim, DropoutRateAsConfigured) {
  Scenario sc = quiet_scenario(3000.0, {wait(1e4)});
  sc.ips.dropout_prob = 0.02;
  sc.ips.dropout_mean_length = 3.0;
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(5, "ips");
  const IpsSimOutput out = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng);
  // A burst starts at a non-dropped emission with probability p and lasts L emissions on average:
  // dropped fraction = pL / (1 - p + pL).
  const double p = 0.02, L = 3.0, expected = p * L / (1 - p + p * L);
  const double frac = static_cast<double>(out.dropped) / out.emissions;
  EXPECT_NEAR(frac, expected, 0.15 * expected) << "dropped " << out.dropped << " of " << out.emissions;
  // Burst lengths: gaps between consecutive fixes, in emission periods.
  double gaps = 0, bursts = 0;
  for (std::size_t i = 1; i < out.truth.size(); ++i) {
    const double k = std::round((out.truth[i].t_emit - out.truth[i - 1].t_emit) * sc.ips.rate_hz) - 1;
    if (k >= 1) {
      gaps += k;
      ++bursts;
    }
  }
  EXPECT_NEAR(gaps / bursts, L, 0.15 * L);
}

// The device reports its own latency (time since emission, whole ms); the host adds an unreported
// delay on top, 5-30 ms around 15 ms: the fix's host stamp minus the reported latency is the
// emission time plus that delay.
TEST(IpsSim, LatencyAndRate) {
  Scenario sc = quiet_scenario(300.0, {wait(1e4)});
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(8, "ips");
  const IpsSimOutput out = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng);
  double sum = 0, sum_host = 0;
  for (std::size_t i = 0; i < out.fixes.size(); ++i) {
    const double lat = out.fixes[i].time_since_emission_s;
    EXPECT_GE(lat, sc.ips.latency_min_s - 1e-3);
    EXPECT_LE(lat, sc.ips.latency_max_s + 1e-3);
    const double host = out.truth[i].host_delay_s;
    EXPECT_NEAR(out.fixes[i].t - lat, out.truth[i].t_emit + host, 0.6e-3);  // Whole-ms field.
    EXPECT_GE(host, sc.ips.host_delay_min_s - 1e-12);
    if (i > 0) {
      EXPECT_GE(out.fixes[i].t, out.fixes[i - 1].t);
    } else {
      EXPECT_LE(host, sc.ips.host_delay_max_s + 1e-12);
    }
    sum += lat;
    sum_host += host;
  }
  std::printf("mean reported latency %.1f ms, mean unreported host delay %.1f ms\n", 1e3 * sum / out.fixes.size(),
              1e3 * sum_host / out.fixes.size());
  EXPECT_NEAR(sum / out.fixes.size(), sc.ips.latency_mean_s, 0.005);
  EXPECT_NEAR(sum_host / out.fixes.size(), sc.ips.host_delay_mean_s, 0.001);
  EXPECT_NEAR(out.fixes.size() / sc.duration_s, sc.ips.rate_hz, 0.1);
}

// An uncalibrated installation (the harsh variant): each beacon's distances carry their own
// systematic error of 1-3 %, on top of the common temperature scale.
TEST(IpsSim, BeaconScaleErrorsArePerBeacon) {
  Scenario sc = quiet_scenario(20.0, {wait(1e4)});
  sc.ips.beacon_scale_error_min = 0.01;
  sc.ips.beacon_scale_error_max = 0.03;
  sc.ips.temperature_offset_c = 2.0;  // x 1.0034.
  sc.ips.range_noise_m = 0.0;
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(3, "ips");
  const IpsSimOutput out = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng);
  const Eigen::Vector3d p = out.truth[0].p_hedge_in_map;
  std::vector<double> err;
  for (std::size_t i = 0; i < 4; ++i) {
    const double ratio = out.ranges[i].distance_m / (p - sc.robot.beacons[i].p_in_map).norm() / 1.0034;
    err.push_back(ratio - 1.0);
    EXPECT_GE(std::abs(ratio - 1.0), 0.01 - 1e-9) << i;
    EXPECT_LE(std::abs(ratio - 1.0), 0.03 + 1e-9) << i;
    for (std::size_t k = 1; k < 20; ++k) {  // The same error at every emission: systematic.
      EXPECT_NEAR(out.ranges[4 * k + i].distance_m / out.ranges[i].distance_m, 1.0, 1e-12);
    }
  }
  EXPECT_NE(err[0], err[1]);
}

// The map the device and the fusion use is surveyed: 1 cm std per axis from the truth, and the
// fixes are computed with it while the distances come from the true beacons.
TEST(IpsSim, SurveyedBeaconsCarryTheSurveyError) {
  Scenario sc = quiet_scenario(20.0, {wait(1e4)});
  sc.ips.beacon_survey_std_m = 0.01;
  Rng rng(5, "survey");
  double sum2 = 0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    const std::vector<Beacon> s = surveyed_beacons(sc.ips, sc.robot.beacons, rng);
    for (std::size_t i = 0; i < s.size(); ++i, ++n) sum2 += (s[i].p_in_map - sc.robot.beacons[i].p_in_map).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sum2 / (3 * n)), 0.01, 0.0003);
  // With exact ranges, fixes from the surveyed map miss the truth by about the survey error.
  sc.ips.range_noise_m = 0.0;
  Calibration surveyed = sc.robot;
  surveyed.beacons = surveyed_beacons(sc.ips, sc.robot.beacons, rng);
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng_ips(5, "ips");
  const IpsSimOutput exact = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng_ips);
  Rng rng_ips2(5, "ips");
  const IpsSimOutput off = simulate_ips(sc.ips, surveyed, sc.robot.beacons, gt, rng_ips2);
  const double e_exact = (exact.fixes[0].p_hedge_in_map - exact.truth[0].p_hedge_in_map).norm();
  const double e_off = (off.fixes[0].p_hedge_in_map - off.truth[0].p_hedge_in_map).norm();
  std::printf("fix error with the true map %.2e m, with the surveyed map %.4f m\n", e_exact, e_off);
  EXPECT_LT(e_exact, 1e-6);
  EXPECT_GT(e_off, 1e-3);
  EXPECT_LT(e_off, 0.1);
}

TEST(IpsSim, OutageWindowHasNoFixes) {
  Scenario sc = quiet_scenario(60.0, {wait(1e4)});
  sc.ips.outages = {{20.0, 30.0}};
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(1, "ips");
  const IpsSimOutput out = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng);
  for (const auto& t : out.truth) EXPECT_FALSE(t.t_emit >= 20.0 && t.t_emit <= 30.0);
  EXPECT_NEAR(out.dropped, 10.0 * sc.ips.rate_hz, 2.0);
}

TEST(IpsSim, TemperatureScalesRanges) {
  Scenario sc = quiet_scenario(100.0, {wait(1e4)});
  sc.ips.temperature_offset_c = 10.0;
  sc.ips.range_noise_m = 0.0;
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(1, "ips");
  const IpsSimOutput out = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng);
  const Eigen::Vector3d p = out.truth[0].p_hedge_in_map;
  for (std::size_t i = 0; i < 4; ++i) {
    const double true_d = (p - sc.robot.beacons[i].p_in_map).norm();
    EXPECT_NEAR(out.ranges[i].distance_m / true_d, 1.017, 1e-4);
  }
}

TEST(IpsSim, MissedBeaconsStillGiveFixesOrInvalidFlag) {
  Scenario sc = quiet_scenario(600.0, {wait(1e4)});
  sc.ips.beacon_miss_prob = 0.3;
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(2, "ips");
  const IpsSimOutput out = simulate_ips(sc.ips, sc.robot, sc.robot.beacons, gt, rng);
  int three = 0;
  for (std::size_t i = 0; i < out.fixes.size(); ++i) {
    EXPECT_EQ(out.fixes[i].valid(), out.truth[i].beacons_used >= 3);
    three += out.truth[i].beacons_used == 3;
  }
  // P(fewer than 3 of 4 heard) = 1 - 0.7^4 - 4 * 0.3 * 0.7^3 = 0.3483.
  EXPECT_NEAR(static_cast<double>(out.invalid) / out.fixes.size(), 0.3483, 0.03);
  EXPECT_GT(three, 0);
}

}  // namespace fusionmap
