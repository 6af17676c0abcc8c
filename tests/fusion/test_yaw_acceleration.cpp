// The yaw-acceleration estimator, and the accelerometer's lever-arm term it lets preprocessing
// take off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fusion/preprocess.hpp"
#include "fusion/yaw_acceleration.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::fusion {
namespace {

TEST(YawAcceleration, SlopeOfARampIsExactAndOnlyPastSamplesCount) {
  YawAccelerationEstimator est(0.05);
  for (int k = 0; k <= 40; ++k) est.add(k * 0.005, 0.3 + 1.2 * k * 0.005);  // 200 Hz, 1.2 rad/s^2.
  EXPECT_NEAR(est.estimate(0.2), 1.2, 1e-9);
  // At t = 0.1 only the samples up to 0.1 are used: a later change of slope does not show.
  YawAccelerationEstimator kink(0.05);
  for (int k = 0; k <= 40; ++k) kink.add(k * 0.005, k <= 20 ? 1.2 * k * 0.005 : 0.12);
  EXPECT_NEAR(kink.estimate(0.1), 1.2, 1e-9);
  EXPECT_NEAR(kink.estimate(0.2), 0.0, 1e-9);  // Flat over (0.15, 0.2].
}

TEST(YawAcceleration, OffWithAZeroWindowOrTooFewSamples) {
  YawAccelerationEstimator off(0.0);
  for (int k = 0; k < 10; ++k) off.add(k * 0.005, k * 0.01);
  EXPECT_EQ(off.estimate(0.05), 0.0);
  YawAccelerationEstimator two(0.05);
  two.add(0.0, 0.0);
  two.add(0.005, 0.01);
  EXPECT_EQ(two.estimate(0.005), 0.0);
  EXPECT_EQ(two.estimate(1.0), 0.0);  // Both samples older than the window.
}

TEST(YawAcceleration, KeepsTheNewestSamplesWhenTheRingIsFull) {
  YawAccelerationEstimator est(100.0);  // A window longer than the ring holds.
  const int cap = static_cast<int>(YawAccelerationEstimator::kCapacity), n = 3 * cap + 5;
  auto rate = [](int k) { return std::sin(0.1 * k) + 0.02 * k; };
  for (int k = 0; k < n; ++k) est.add(0.01 * k, rate(k));
  // Least-squares slope over the newest `cap` samples, by hand.
  double st = 0, sw = 0, stt = 0, stw = 0;
  for (int k = n - cap; k < n; ++k) {
    const double t = 0.01 * k;
    st += t;
    sw += rate(k);
    stt += t * t;
    stw += t * rate(k);
  }
  const double expected = (cap * stw - st * sw) / (cap * stt - st * st);
  EXPECT_NEAR(est.estimate(0.01 * (n - 1)), expected, 1e-6 * std::abs(expected));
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
  const double on = turn_onset_residual(sim, FusionConfig{}.imu.angular_acceleration_window_s, &n_on);
  std::printf("accelerometer residual where |alpha| > 0.3 rad/s^2 (%d samples): %.4f m/s^2 without the term, "
              "%.4f m/s^2 with it taken off\n", n_on, off, on);
  ASSERT_GT(n_on, 500);
  EXPECT_EQ(n_on, n_off);
  EXPECT_GT(off, 0.08);  // alpha up to 1.2 rad/s^2 at the 0.11 m lever arm.
  EXPECT_LT(on, 0.3 * off);
}

}  // namespace
}  // namespace fusionmap::fusion
