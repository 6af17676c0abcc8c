// The benchmark's robot_localization reference (bench/robot_localization_core.hpp) must compute
// the estimate our 3D filter computes, or the speed ratio would compare different work. The
// reference has its own model, written from robot_localization's equations, so these tests also
// check that our Full3DMotionModel is robot_localization's: x and P are both compared.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fusion/ekf.hpp"
#include "fusion/simd_kernels.hpp"
#include "robot_localization_core.hpp"

namespace fusionmap::fusion {

namespace {
using Core = bench::RobotLocalizationCore;
using S3 = Full3DState;

struct Estimate {
  Eigen::VectorXd x;
  Eigen::MatrixXd P;
  std::vector<bool> accepted;
};

Estimate run_ours(const std::vector<Measurement>& ms, double gate) {
  Ekf<Full3DMotionModel> f;
  f.reset(Vec<15>::Zero(), Mat<15>::Identity() * 0.1, 0.0);
  f.set_process_noise(Mat<15>::Identity() * 0.01);
  Estimate e;
  for (const Measurement& m : ms) {
    f.predict_to(m.t);
    e.accepted.push_back(f.correct(m, gate).accepted);
  }
  e.x = f.x();
  e.P = f.P();
  return e;
}

Estimate run_reference(Core::Level level, const std::vector<Measurement>& ms, double gate) {
  Core core(level);
  const std::vector<bench::FullSizeMeasurement> full = bench::to_full_size(ms);
  Estimate e;
  for (std::size_t k = 0; k < ms.size(); ++k) {
    core.predict_to(ms[k].t);
    e.accepted.push_back(level == Core::Level::kFullCore ? core.correct(full[k], gate) : core.correct(ms[k], gate));
  }
  e.x = core.x();
  e.P = core.P();
  return e;
}

/// Largest |x_a - x_b|, the angles' differences wrapped: the filters clamp at +-pi differently
/// (ours into [-pi, pi), rl's into [-pi, pi]), so one may hold yaw = pi where the other has -pi.
double state_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd d = a - b;
  for (int i : S3::kAngles) d(i) = std::remainder(d(i), 2.0 * M_PI);
  return d.cwiseAbs().maxCoeff();
}

/// Largest |P_a - P_b| in units of the standard deviations, |dP_ij| / sqrt(P_ii P_jj), so the
/// small cross-covariances count as much as the variances.
double covariance_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::VectorXd sd = a.diagonal().cwiseSqrt();
  return ((a - b).array() / (sd * sd.transpose()).array()).abs().maxCoeff();
}

// Our Full3DMotionModel is robot_localization's model on purpose (only the planar model adds the
// w x v transport term, docs/fusion.md), so the two filters differ by rounding alone: on these
// streams, at most 1.8e-14 in x (positions reach 5 m) and 2.9e-14 of the standard deviations in
// P (entry by entry, 1.5e-12 relative, on cross-covariances near zero), on both of our kernel
// paths: the dense products and the inverse of S round differently from our sparse propagation,
// rank-2m update and Cholesky inverse. The bound is far below what a model difference gives: rl's sign
// error in d(yaw)/d(pitch) before its PR #592, put into the reference as a check, moved x by
// 1.3e-9 and P by 3.9e-7 sds on the benchmark stream, and by 5e-5 and 1e-2 when tilted and turning.
// Not exercised here, and different on purpose: ours rejects a measurement with a variance <= 0
// where rl's correct repairs it (our bag input repairs it first), and ours gates at a distance
// > threshold where rl does at >= (the same but for a tie).
constexpr double kStateBound = 1e-11;       // Max |x_ref - x_ours|.
constexpr double kCovarianceBound = 1e-11;  // Max |P_ref - P_ours| in units of the sds.

void expect_same_estimate(const std::vector<Measurement>& ms, double gate) {
  for (bool avx2 : {true, false}) {
    SCOPED_TRACE(avx2 ? "our AVX2 kernels (when the CPU has them)" : "our portable kernels");
    simd::set_simd_enabled(avx2);
    const Estimate ours = run_ours(ms, gate);
    simd::set_simd_enabled(true);
    for (Core::Level level : {Core::Level::kArithmetic, Core::Level::kFullCore}) {
      SCOPED_TRACE(level == Core::Level::kFullCore ? "full core" : "arithmetic");
      const Estimate ref = run_reference(level, ms, gate);
      EXPECT_EQ(ref.accepted, ours.accepted);
      EXPECT_LT(state_difference(ref.x, ours.x), kStateBound);
      EXPECT_LT(covariance_difference(ref.P, ours.P), kCovarianceBound);
    }
  }
}
}  // namespace

TEST(RobotLocalizationReference, ImuPartsShareTheirMessageStamp) {
  const std::vector<Measurement> ms = bench::full3d_stream(400);
  for (std::size_t k = 0; k < ms.size(); k += 4) {
    EXPECT_EQ(ms[k + 1].t, ms[k].t);
    EXPECT_EQ(ms[k + 2].t, ms[k].t);
    EXPECT_GT(ms[k + 3].t, ms[k].t);  // The wheel twist, between two IMU messages.
    if (k + 4 < ms.size()) {
      EXPECT_GT(ms[k + 4].t, ms[k + 3].t);
    }
  }
}

TEST(RobotLocalizationReference, BothLevelsMatchOurFilterOnTheBenchmarkStream) {
  const std::vector<Measurement> ms = bench::full3d_stream(2000);
  // The robot moves (vx near 0.5 m/s for 10 s), so the comparison covers the position rows.
  EXPECT_GT(run_ours(ms, kNoGate).x[S3::kX], 1.0);
  expect_same_estimate(ms, kNoGate);
}

// Level and straight, most angle terms of the Jacobian are near zero. Tilted by 0.2 and -0.3 rad
// and turning at 0.8 rad/s (yaw wraps at +-pi three times in 10 s), every one of them counts.
TEST(RobotLocalizationReference, BothLevelsMatchOurFilterTiltedAndTurning) {
  bench::StreamMotion turn;
  turn.roll = 0.2;
  turn.pitch = -0.3;
  turn.yaw_rate = 0.8;
  expect_same_estimate(bench::full3d_stream(2000, turn), kNoGate);
}

// A 3-sigma gate with outliers in the stream: both filters must reject the same measurements.
TEST(RobotLocalizationReference, TheMahalanobisGateRejectsTheSameMeasurements) {
  bench::StreamMotion turn;
  turn.roll = 0.2;
  turn.pitch = -0.3;
  turn.yaw_rate = 0.8;
  std::vector<Measurement> ms = bench::full3d_stream(2000, turn);
  for (std::size_t k = 7; k < ms.size(); k += 25) ms[k].z[0] += 0.3;  // 80 outliers, every part in turn.
  const Estimate ours = run_ours(ms, 3.0);
  const long rejected = std::count(ours.accepted.begin(), ours.accepted.end(), false);
  EXPECT_GE(rejected, 80);
  EXPECT_LT(rejected, 100);
  expect_same_estimate(ms, 3.0);
}

// The reference's Jacobian is the derivative of its own transition x -> A(x) x (central
// differences), at a tilted, turning, accelerating state: it is rl's model, not merely ours.
TEST(RobotLocalizationReference, ReferenceJacobianIsItsTransitionsDerivative) {
  Eigen::VectorXd x(15);
  x << 1.0, -2.0, 0.5, 0.4, -0.6, 2.9, 0.8, -0.3, 0.2, 0.5, -0.7, 1.1, 0.6, -0.4, 0.9;
  const double dt = 0.05;
  auto step = [dt](Eigen::VectorXd s) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(15, 15);
    bench::rl_model::transfer_function(bench::rl_model::Attitude(s), dt, A);
    return Eigen::VectorXd(A * s);
  };
  const bench::rl_model::Attitude att(x);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(15, 15), J(15, 15);
  bench::rl_model::transfer_function(att, dt, A);
  bench::rl_model::transfer_function_jacobian(att, x, dt, A, J);
  const double h = 1e-6;
  for (int c = 0; c < 15; ++c) {
    Eigen::VectorXd plus = x, minus = x;
    plus(c) += h;
    minus(c) -= h;
    const Eigen::VectorXd numeric = (step(plus) - step(minus)) / (2.0 * h);
    for (int r = 0; r < 15; ++r) EXPECT_NEAR(J(r, c), numeric(r), 1e-8) << "row " << r << " col " << c;
  }
  // The kinematic form (the arithmetic level's state step) is the same step as A x.
  Eigen::VectorXd stepped = x;
  bench::rl_model::step_state(att, dt, stepped);
  EXPECT_LT((stepped - A * x).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace fusionmap::fusion
