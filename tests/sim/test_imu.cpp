#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.hpp"
#include "eval/allan.hpp"
#include "sim/imu_sim.hpp"
#include "sim/pose_helpers.hpp"
#include "sim/sim_test_util.hpp"

namespace fusionmap {

using namespace fusionmap::test;

namespace {
std::vector<ImuSample> run_imu(const Scenario& sc, uint64_t seed = 1) {
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(seed, "imu");
  return simulate_imu(sc.imu, sc.robot, gt, rng);
}

/// Least-squares slope of log(adev) against log(tau) over [tau_lo, tau_hi].
double loglog_slope(const std::vector<AllanPoint>& a, double tau_lo, double tau_hi) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& p : a) {
    if (p.tau_s < tau_lo || p.tau_s > tau_hi) continue;
    const double x = std::log(p.tau_s), y = std::log(p.adev);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++n;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}
}  // namespace

TEST(ImuSim, RatesAndUnsynchronisedStreams) {
  const auto imu = run_imu(quiet_scenario(10.0, {wait(10)}));
  int g = 0, a = 0;
  double last_g = -1, last_a = -1;
  for (const auto& s : imu) {
    if (s.kind == ImuKind::kGyro) {
      ++g;
      if (last_g >= 0) {
        EXPECT_NEAR(s.t - last_g, 1.0 / 200, 1e-9);
      }
      last_g = s.t;
    } else {
      ++a;
      if (last_a >= 0) {
        EXPECT_NEAR(s.t - last_a, 1.0 / 250, 1e-9);
      }
      last_a = s.t;
      EXPECT_GT(std::abs(std::remainder(s.t, 1.0 / 200)), 1e-6) << "accel shares a gyro stamp at " << s.t;
    }
  }
  EXPECT_EQ(g, 2001);
  EXPECT_EQ(a, 2500);
}

TEST(ImuSim, AtRestReadsGravityOnOpticalY) {
  Scenario sc = quiet_scenario(20.0, {wait(20)});
  const auto imu = run_imu(sc);
  Eigen::Vector3d acc = Eigen::Vector3d::Zero(), gyro = Eigen::Vector3d::Zero();
  int na = 0, ng = 0;
  for (const auto& s : imu) {
    if (s.kind == ImuKind::kAccel) {
      acc += s.v;
      ++na;
    } else {
      gyro += s.v;
      ++ng;
    }
  }
  acc /= na;
  gyro /= ng;
  // SENSORS.md: at rest about -9.8 m/s^2 on y; plus the configured bias.
  EXPECT_NEAR(acc.y(), -kGravity + sc.imu.accel_bias.y(), 0.01);
  EXPECT_NEAR(acc.x(), sc.imu.accel_bias.x(), 0.01);
  EXPECT_NEAR(acc.z(), sc.imu.accel_bias.z(), 0.01);
  EXPECT_LT((gyro - sc.imu.gyro_bias).norm(), 5e-4);
}

TEST(ImuSim, TurningShowsOnOpticalMinusY) {
  Scenario sc = quiet_scenario(20.0, {wait(1.0), turn(2 * kPi), wait(1e4)});
  sc.imu.gyro_noise_density = 0;
  sc.imu.gyro_bias_rw = 0;
  sc.imu.gyro_bias.setZero();
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  for (const auto& s : run_imu(sc)) {
    if (s.kind != ImuKind::kGyro) continue;
    // Yaw rate about base z is rotation about optical -y.
    EXPECT_NEAR(-s.v.y(), gt.at(s.t).w, 1e-12);
    EXPECT_NEAR(s.v.x(), 0.0, 1e-12);
  }
}

TEST(ImuSim, CentripetalAccelerationAtLeverArm) {
  Scenario sc = quiet_scenario(30.0, {wait(1.0), turn(8 * kPi), wait(1e4)});
  sc.imu.accel_noise_density = 0;
  sc.imu.accel_bias_rw = 0;
  sc.imu.accel_bias.setZero();
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  const Eigen::Matrix3d R = sc.robot.T_base_imu.linear();
  const Eigen::Vector3d r = sc.robot.T_base_imu.translation();
  for (const auto& s : run_imu(sc)) {
    if (s.kind != ImuKind::kAccel) continue;
    const KinematicState k = gt.at(s.t);
    const Eigen::Vector3d f_base = R * s.v;
    EXPECT_NEAR(f_base.x(), -k.w * k.w * r.x() - k.alpha * r.y(), 1e-9);
    EXPECT_NEAR(f_base.y(), -k.w * k.w * r.y() + k.alpha * r.x(), 1e-9);
    EXPECT_NEAR(f_base.z(), kGravity, 1e-9);
  }
}

// Gyro white noise: the Allan deviation falls with slope -1/2 at short averaging times, and
// equals the noise density at tau = 1 s.
TEST(ImuSim, GyroAllanDeviationSlope) {
  Scenario sc = quiet_scenario(1200.0, {wait(1e4)});
  const auto imu = run_imu(sc, 21);
  std::vector<double> rate;
  for (const auto& s : imu)
    if (s.kind == ImuKind::kGyro) rate.push_back(s.v.z());
  const auto adev = allan_deviation(rate, 1.0 / sc.imu.gyro_rate_hz);
  const double slope = loglog_slope(adev, 0.01, 2.0);
  EXPECT_NEAR(slope, -0.5, 0.05);
  // sigma(tau) sqrt(tau) is the noise density N for white noise; check near tau = 1 s.
  double best = 1e9, at_one = 0;
  for (const auto& p : adev) {
    if (std::abs(std::log(p.tau_s)) < best) {
      best = std::abs(std::log(p.tau_s));
      at_one = p.adev * std::sqrt(p.tau_s);
    }
  }
  EXPECT_NEAR(at_one / sc.imu.gyro_noise_density, 1.0, 0.1);
  // Bias random walk raises the curve at long tau (slope > -1/2 there).
  EXPECT_GT(loglog_slope(adev, 50.0, 300.0), -0.3);
}

TEST(ImuSim, AllanDeviationOfKnownWhiteNoise) {
  Rng r(3);
  std::vector<double> x(200000);
  const double dt = 0.01, density = 0.02;
  for (auto& v : x) v = r.normal(0.0, density / std::sqrt(dt));
  const auto adev = allan_deviation(x, dt);
  for (const auto& p : adev) {
    if (p.tau_s > 10) break;  // Beyond that too few clusters for a 10 % check.
    EXPECT_NEAR(p.adev * std::sqrt(p.tau_s) / density, 1.0, 0.1) << "tau " << p.tau_s;
  }
}

}  // namespace fusionmap

namespace fusionmap {

using namespace fusionmap::test;

// Samples are stamped on arrival at the host: 0.5-2.5 ms after their sampling instant (on the
// 200 / 250 Hz grids), never out of order within a stream.
TEST(ImuSim, StampsArriveLateByTheHostDelay) {
  Scenario sc = quiet_scenario(10.0, {wait(10)});
  sc.imu.stamp_delay_min_s = 0.0005;
  sc.imu.stamp_delay_max_s = 0.0025;
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  Rng rng(2, "imu");
  const auto imu = simulate_imu(sc.imu, sc.robot, gt, rng);
  double last[2] = {-1, -1}, sum = 0;
  int n = 0;
  for (const auto& s : imu) {
    const int k = s.kind == ImuKind::kGyro ? 0 : 1;
    const double period = k == 0 ? 1.0 / sc.imu.gyro_rate_hz : 1.0 / sc.imu.accel_rate_hz;
    const double offset = k == 0 ? 0.0 : sc.imu.accel_time_offset_s;
    const double delay = std::fmod(s.t - offset + 10 * period, period);  // Delays are below one period.
    EXPECT_GE(delay, 0.0005 - 1e-9);
    EXPECT_LE(delay, 0.0025 + 1e-9);
    EXPECT_GE(s.t, last[k]);
    last[k] = s.t;
    sum += delay;
    ++n;
  }
  EXPECT_NEAR(sum / n, 0.0015, 0.0001);
}

// Scale errors of an uncalibrated part: at rest (no noise, no bias) the accelerometer reads
// M g, so |reading| / g - 1 spreads with the configured std across seeds.
TEST(ImuSim, ScaleErrorsSpreadAsConfigured) {
  Scenario sc = quiet_scenario(1.0, {wait(10)});
  sc.imu.accel_noise_density = sc.imu.accel_bias_rw = 0;
  sc.imu.accel_bias = Eigen::Vector3d::Zero();
  sc.imu.accel_scale_error_std = 0.005;
  const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
  double sum2 = 0;
  constexpr int kSeeds = 400;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    Rng rng(seed, "imu");
    const auto imu = simulate_imu(sc.imu, sc.robot, gt, rng);
    for (const auto& s : imu) {
      if (s.kind != ImuKind::kAccel) continue;
      sum2 += std::pow(s.v.norm() / kGravity - 1.0, 2);
      break;
    }
  }
  // Gravity lies along one optical axis, so the relative error is that axis' scale error.
  EXPECT_NEAR(std::sqrt(sum2 / kSeeds), 0.005, 0.0006);
}

// The error matrix: scale errors on the diagonal, misalignment off it, each with its std.
TEST(ImuSim, ErrorMatrixHasTheConfiguredStds) {
  Rng rng(9, "m");
  double diag2 = 0, off2 = 0;
  constexpr int kDraws = 4000;
  for (int k = 0; k < kDraws; ++k) {
    const Eigen::Matrix3d M = imu_error_matrix(0.005, 0.2, rng) - Eigen::Matrix3d::Identity();
    diag2 += M.diagonal().squaredNorm();
    off2 += M.squaredNorm() - M.diagonal().squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(diag2 / (3 * kDraws)), 0.005, 0.0002);
  EXPECT_NEAR(std::sqrt(off2 / (6 * kDraws)), 0.2 * kPi / 180, 0.0001);
}

}  // namespace fusionmap
