// The yaw-acceleration estimator, and the accelerometer's lever-arm term it lets preprocessing
// take off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fusion/preprocess.hpp"
#include "fusion/yaw_acceleration.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::fusion {
namespace {

constexpr double kWindow = 0.05;  ///< The setting measured in docs/fusion.md (the default is off).

std::vector<YawRateSample> samples(int n, double dt, double (*rate)(int)) {
  std::vector<YawRateSample> v;
  for (int k = 0; k < n; ++k) v.push_back({k * dt, rate(k)});
  return v;
}

TEST(YawAcceleration, SlopeOfARampIsExactAndOnlyPastSamplesCount) {
  const auto ramp = samples(41, 0.005, [](int k) { return 0.3 + 1.2 * k * 0.005; });  // 200 Hz, 1.2 rad/s^2.
  EXPECT_NEAR(yaw_acceleration(ramp, 0.2, 0.05), 1.2, 1e-9);
  EXPECT_NEAR(yaw_acceleration(ramp, 0.1025, 0.05), 1.2, 1e-9);  // Between two samples.
  // At t = 0.1 only the samples up to 0.1 are used: a later change of slope does not show.
  const auto kink = samples(41, 0.005, [](int k) { return k <= 20 ? 1.2 * k * 0.005 : 0.12; });
  EXPECT_NEAR(yaw_acceleration(kink, 0.1, 0.05), 1.2, 1e-9);
  EXPECT_NEAR(yaw_acceleration(kink, 0.2, 0.05), 0.0, 1e-9);  // Flat over (0.15, 0.2].
}

TEST(YawAcceleration, ZeroWhenOffOrTheSamplesAreTooFewOrTooClose) {
  const auto ramp = samples(41, 0.005, [](int k) { return 1.2 * k * 0.005; });
  EXPECT_EQ(yaw_acceleration(ramp, 0.1, 0.0), 0.0);   // Turned off.
  EXPECT_EQ(yaw_acceleration(ramp, 0.01, 0.05), 0.0);  // Three samples over 0.01 s: under half the window.
  EXPECT_EQ(yaw_acceleration(ramp, 1.0, 0.05), 0.0);   // All samples older than the window.
  EXPECT_EQ(yaw_acceleration(ramp, -1.0, 0.05), 0.0);  // All samples in the future.
  EXPECT_NEAR(yaw_acceleration(ramp, 0.025, 0.05), 1.2, 1e-9);  // Six samples over 0.025 s: enough.
  const std::vector<YawRateSample> same_stamp = {{0.1, 0.0}, {0.1, 1.0}, {0.1, 2.0}, {0.1, 3.0}};
  EXPECT_EQ(yaw_acceleration(same_stamp, 0.12, 0.05), 0.0);
  EXPECT_EQ(yaw_acceleration({}, 0.1, 0.05), 0.0);
}

// The IMU's measurements (the rest calibration and the accelerometer's correction included) must
// not depend on how the file interleaves its two streams: all gyro rows first, then all
// accelerometer rows, give the same measurements.
TEST(YawAcceleration, TheStreamsOrderInTheFileDoesNotMatter) {
  const SimulationResult sim = simulate(test::without_systematic_errors(test::builtin("paper_v030_w078")), 1);
  Dataset grouped = sim.dataset;
  std::stable_partition(grouped.imu.begin(), grouped.imu.end(), [](const ImuSample& s) { return s.kind == ImuKind::kGyro; });
  ASSERT_EQ(grouped.imu.front().kind, ImuKind::kGyro);
  ASSERT_EQ(grouped.imu.back().kind, ImuKind::kAccel);
  FusionConfig cfg = default_fusion_config();
  cfg.imu.angular_acceleration_window_s = kWindow;
  cfg.finalize();
  PreprocessReport ra, rb;
  const std::vector<Measurement> a = make_measurements(sim.dataset, cfg, ra);
  const std::vector<Measurement> b = make_measurements(grouped, cfg, rb);
  std::vector<Eigen::Vector2d> za, zb;
  for (const Measurement& m : a)
    if (m.kind == MeasKind::kAccelXY) za.emplace_back(m.z[0], m.z[1]);
  for (const Measurement& m : b)
    if (m.kind == MeasKind::kAccelXY) zb.emplace_back(m.z[0], m.z[1]);
  std::vector<double> ga, gb;
  for (const Measurement& m : a)
    if (m.kind == MeasKind::kGyroZ) ga.push_back(m.z[0]);
  for (const Measurement& m : b)
    if (m.kind == MeasKind::kGyroZ) gb.push_back(m.z[0]);
  EXPECT_TRUE(ra.imu_calibrated);
  EXPECT_TRUE(rb.imu_calibrated);
  ASSERT_GT(ga.size(), 10000u);
  EXPECT_EQ(ga, gb);
  ASSERT_GT(za.size(), 10000u);
  ASSERT_EQ(za.size(), zb.size());
  std::size_t corrected = 0;
  for (std::size_t i = 0; i < za.size(); ++i) {
    EXPECT_EQ(za[i], zb[i]) << i;
    if (za[i] != zb[i]) break;
  }
  // And the correction is on: with it off the measurements differ where the yaw accelerates.
  cfg.imu.angular_acceleration_window_s = 0.0;
  PreprocessReport rc;
  const std::vector<Measurement> c = make_measurements(sim.dataset, cfg, rc);
  std::size_t k = 0;
  for (const Measurement& m : c)
    if (m.kind == MeasKind::kAccelXY && Eigen::Vector2d(m.z[0], m.z[1]) != za[k++]) ++corrected;
  EXPECT_GT(corrected, 1000u);
}

/// RMS over the accelerometer measurements with |alpha| > 0.3 rad/s^2 of the difference between
/// the measurement and what the filter's model predicts from the true state (a - w^2 r).
double turn_onset_residual(const SimulationResult& sim, double window_s, int* samples) {
  FusionConfig cfg = default_fusion_config();
  cfg.imu.angular_acceleration_window_s = window_s;
  cfg.finalize();
  PreprocessReport rep;
  const std::vector<Measurement> ms = make_measurements(sim.dataset, cfg, rep);
  const auto& tw = sim.dataset.groundtruth_twist;
  double sum2 = 0.0;
  int n = 0;
  for (const Measurement& m : ms) {
    if (m.kind != MeasKind::kAccelXY) continue;
    const auto it = std::lower_bound(tw.begin(), tw.end(), m.t, [](const BodyTwist& b, double t) { return b.t < t; });
    if (it == tw.begin() || it == tw.end()) continue;
    const BodyTwist &b = *it, &a = *(it - 1);
    const double u = (m.t - a.t) / (b.t - a.t);
    const double w = a.wz + u * (b.wz - a.wz), alpha = (b.wz - a.wz) / (b.t - a.t);
    if (std::abs(alpha) < 0.3) continue;
    const double ax = a.ax + u * (b.ax - a.ax), ay = a.ay + u * (b.ay - a.ay);
    sum2 += std::pow(m.z[0] - (ax - w * w * m.lever.x()), 2) + std::pow(m.z[1] - (ay - w * w * m.lever.y()), 2);
    ++n;
  }
  *samples = n;
  return std::sqrt(sum2 / std::max(n, 1));
}

// With a noise-free IMU the accelerometer reads a + alpha x r + w x (w x r) exactly. Where the
// yaw is accelerating, the measurement left after preprocessing must match the model's a - w^2 r
// much better once alpha x r is taken off.
TEST(YawAcceleration, TakesTheLeverArmTermOffTheAccelerometerInTurnOnsets) {
  Scenario sc = test::without_systematic_errors(test::builtin("paper_v030_w078"));
  sc.imu.gyro_noise_density = sc.imu.accel_noise_density = 0.0;
  sc.imu.gyro_bias_rw = sc.imu.accel_bias_rw = 0.0;
  sc.imu.gyro_bias.setZero();
  sc.imu.accel_bias.setZero();
  const SimulationResult sim = simulate(sc, 1);
  int n_off = 0, n_on = 0;
  const double off = turn_onset_residual(sim, 0.0, &n_off);
  const double on = turn_onset_residual(sim, kWindow, &n_on);
  std::printf("accelerometer residual where |alpha| > 0.3 rad/s^2 (%d samples): %.4f m/s^2 without the term, "
              "%.4f m/s^2 with it taken off\n", n_on, off, on);
  ASSERT_GT(n_on, 500);
  EXPECT_EQ(n_on, n_off);
  EXPECT_GT(off, 0.08);  // alpha up to 1.2 rad/s^2 at the 0.11 m lever arm.
  EXPECT_LT(on, 0.3 * off);
}

}  // namespace
}  // namespace fusionmap::fusion
