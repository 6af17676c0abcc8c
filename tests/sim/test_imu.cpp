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
