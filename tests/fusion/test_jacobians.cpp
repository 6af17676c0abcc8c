// Every analytic Jacobian against central differences (GTSAM / manif style).
#include <gtest/gtest.h>

#include <initializer_list>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "fusion/measurement_models.hpp"
#include "fusion/motion_model.hpp"
#include "fusion/relative_motion.hpp"
#include "random_models.hpp"

namespace fusionmap::fusion {

namespace {

template <class Model>
void check_motion_jacobian(uint64_t seed) {
  constexpr int N = Model::N;
  Rng r(seed);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec<N> x = test::random_state<N>(r, 1.5);
    const double dt = r.uniform(0.001, 0.2);
    Vec<N> fx = x;
    Mat<N> F;
    Model::predict(fx, dt, &F);
    Mat<N> Fn;
    const double h = 1e-6;
    for (int j = 0; j < N; ++j) {
      Vec<N> xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      Model::predict(xp, dt, nullptr);
      Model::predict(xm, dt, nullptr);
      Vec<N> d = xp - xm;
      for (int a : Model::State::kAngles) d[a] = wrap_angle(d[a]);
      Fn.col(j) = d / (2 * h);
    }
    EXPECT_LT((F - Fn).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial << "\nF=\n" << F << "\nnumeric=\n" << Fn;
    // The covariance propagation relies on F - I being zero outside the declared pattern.
    Mat<N> outside = F - Mat<N>::Identity();
    for (const auto& [i, j] : Model::kJacobianPattern) outside(i, j) = 0.0;
    EXPECT_EQ(outside.cwiseAbs().maxCoeff(), 0.0) << "F has entries outside kJacobianPattern\n" << F;
    // ... and on every pattern entry lying in the first kMovingRows rows.
    for (const auto& [i, j] : Model::kJacobianPattern) EXPECT_LT(i, Model::kMovingRows) << "(" << i << ", " << j << ")";
  }
}

template <class S>
void check_measurement_jacobian(const Measurement& m, uint64_t seed) {
  constexpr int N = S::kDim;
  Rng r(seed);
  for (int trial = 0; trial < 30; ++trial) {
    const Vec<N> x = test::random_state<N>(r, 1.5);
    MeasVec z;
    MeasJac<N> H;
    std::array<bool, kMaxMeasDim> angle;
    ASSERT_TRUE(linearize<S>(m, x, z, H, angle));
    MeasJac<N> Hn(z.size(), N);
    const double h = 1e-6;
    for (int j = 0; j < N; ++j) {
      Vec<N> xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      MeasVec zp, zm;
      MeasJac<N> tmp;
      linearize<S>(m, xp, zp, tmp, angle);
      linearize<S>(m, xm, zm, tmp, angle);
      Hn.col(j) = (zp - zm) / (2 * h);
    }
    EXPECT_LT((H - Hn).cwiseAbs().maxCoeff(), 1e-7) << "kind " << static_cast<int>(m.kind) << " trial " << trial;
  }
}

Measurement meas(MeasKind kind, int dim) {
  Measurement m;
  m.kind = kind;
  m.z.setZero(dim);
  m.R.setIdentity(dim, dim);
  m.lever = {-0.05, 0.02, 0.32};
  m.anchor = {5.9, 0.2, 2.45};
  return m;
}

/// A measurement of the state entries `index` (kDirect and kWheelTwist).
Measurement meas(MeasKind kind, std::initializer_list<int> index) {
  Measurement m = meas(kind, static_cast<int>(index.size()));
  int i = 0;
  for (int k : index) m.index[i++] = k;
  return m;
}

}  // namespace

TEST(Jacobians, PlanarMotionModel) { check_motion_jacobian<PlanarMotionModel>(1); }
TEST(Jacobians, Full3DMotionModel) { check_motion_jacobian<Full3DMotionModel>(2); }

TEST(Jacobians, PlanarMeasurementModels) {
  check_measurement_jacobian<PlanarState>(meas(MeasKind::kIpsPosition, 2), 3);
  check_measurement_jacobian<PlanarState>(meas(MeasKind::kRange, 1), 4);
  check_measurement_jacobian<PlanarState>(meas(MeasKind::kGyroZ, 1), 5);
  check_measurement_jacobian<PlanarState>(meas(MeasKind::kAccelXY, 2), 6);
  check_measurement_jacobian<PlanarState>(meas(MeasKind::kDirect, {PlanarState::kVx, PlanarState::kVy, PlanarState::kYaw}), 7);
  // Wheel twist with the slip state: vx and vyaw scale with (1 + slip |vyaw|).
  check_measurement_jacobian<PlanarState>(
      meas(MeasKind::kWheelTwist, {PlanarState::kVx, PlanarState::kVy, PlanarState::kVyaw}), 13);
}

TEST(MeasurementModels, WheelTwistReadsSlipScaledSpeed) {
  Vec<PlanarState::kDim> x = Vec<PlanarState::kDim>::Zero();
  x[PlanarState::kVx] = 0.3;
  x[PlanarState::kVyaw] = -0.78;
  x[PlanarState::kWheelSlip] = 0.02;
  const Measurement w = meas(MeasKind::kWheelTwist, {PlanarState::kVx, PlanarState::kVyaw});
  MeasVec z;
  MeasJac<PlanarState::kDim> H;
  std::array<bool, kMaxMeasDim> angle;
  ASSERT_TRUE(linearize<PlanarState>(w, x, z, H, angle));
  EXPECT_NEAR(z[0], 0.3 * (1 + 0.02 * 0.78), 1e-15);
  EXPECT_NEAR(z[1], -0.78 * (1 + 0.02 * 0.78), 1e-15);
  // Without a slip state (3D), the wheel twist is a plain direct measurement.
  Vec<Full3DState::kDim> x3 = Vec<Full3DState::kDim>::Zero();
  x3[Full3DState::kVx] = 0.3;
  x3[Full3DState::kVyaw] = -0.78;
  const Measurement w3 = meas(MeasKind::kWheelTwist, {Full3DState::kVx, Full3DState::kVyaw});
  MeasJac<Full3DState::kDim> H3;
  ASSERT_TRUE(linearize<Full3DState>(w3, x3, z, H3, angle));
  EXPECT_EQ(z[0], 0.3);
  EXPECT_EQ(z[1], -0.78);
}

TEST(Jacobians, Full3DMeasurementModels) {
  check_measurement_jacobian<Full3DState>(meas(MeasKind::kIpsPosition, 2), 8);
  check_measurement_jacobian<Full3DState>(meas(MeasKind::kRange, 1), 9);
  check_measurement_jacobian<Full3DState>(meas(MeasKind::kGyroZ, 1), 10);
  check_measurement_jacobian<Full3DState>(meas(MeasKind::kAccelXY, 2), 11);
  check_measurement_jacobian<Full3DState>(
      meas(MeasKind::kDirect, {Full3DState::kRoll, Full3DState::kVz, Full3DState::kAz, Full3DState::kVyaw}), 12);
}

// The gravity-carrying accelerometer: its acceleration columns against central differences; its
// roll and pitch columns are zero by design (robot_localization's treatment, see
// measurement_models.hpp), while the prediction itself does depend on roll and pitch.
TEST(Jacobians, AccelWithGravityTakesTheOrientationAsKnown) {
  using S3 = Full3DState;
  Measurement m = meas(MeasKind::kAccelGravity, {S3::kAx, S3::kAy, S3::kAz});
  m.gravity_mps2 = 9.80665;
  Rng r(14);
  for (int trial = 0; trial < 30; ++trial) {
    const Vec<15> x = test::random_state<15>(r, 1.2);
    MeasVec z, zp, zm;
    MeasJac<15> H, tmp;
    std::array<bool, kMaxMeasDim> angle;
    ASSERT_TRUE(linearize<S3>(m, x, z, H, angle));
    for (int j = 0; j < 15; ++j) {
      Vec<15> xp = x, xm = x;
      xp[j] += 1e-6;
      xm[j] -= 1e-6;
      linearize<S3>(m, xp, zp, tmp, angle);
      linearize<S3>(m, xm, zm, tmp, angle);
      const MeasVec numeric = (zp - zm) / 2e-6;
      if (j == S3::kRoll || j == S3::kPitch) {
        EXPECT_EQ(H.col(j).cwiseAbs().maxCoeff(), 0.0) << j;
        EXPECT_GT(numeric.cwiseAbs().maxCoeff(), 1e-3) << "the prediction must depend on " << j;
      } else {
        EXPECT_LT((H.col(j) - numeric).cwiseAbs().maxCoeff(), 1e-7) << "column " << j;
      }
    }
  }
}

// Level, the accelerometer reads a + (0, 0, g). Pitched by +30 degrees (REP-103: nose down),
// gravity's reaction in base_link is g (-sin 30, 0, cos 30). Values by hand.
TEST(MeasurementModels, AccelWithGravityReadsTheSpecificForce) {
  Measurement m = meas(MeasKind::kAccelGravity, {Full3DState::kAx, Full3DState::kAy, Full3DState::kAz});
  m.gravity_mps2 = 10.0;
  Vec<Full3DState::kDim> x = Vec<Full3DState::kDim>::Zero();
  x[Full3DState::kAx] = 0.5;
  MeasVec z;
  MeasJac<Full3DState::kDim> H;
  std::array<bool, kMaxMeasDim> angle;
  ASSERT_TRUE(linearize<Full3DState>(m, x, z, H, angle));
  EXPECT_NEAR(z[0], 0.5, 1e-15);
  EXPECT_NEAR(z[1], 0.0, 1e-15);
  EXPECT_NEAR(z[2], 10.0, 1e-15);
  x[Full3DState::kPitch] = kPi / 6;
  x[Full3DState::kYaw] = 1.0;        // Yaw changes nothing.
  ASSERT_TRUE(linearize<Full3DState>(m, x, z, H, angle));
  EXPECT_NEAR(z[0], 0.5 - 10.0 * 0.5, 1e-12);
  EXPECT_NEAR(z[2], 10.0 * std::sqrt(3.0) / 2, 1e-12);
  // The planar state has no roll or pitch: the model does not apply.
  MeasJac<PlanarState::kDim> H2;
  const Vec<PlanarState::kDim> x2 = Vec<PlanarState::kDim>::Zero();
  EXPECT_FALSE(linearize<PlanarState>(m, x2, z, H2, angle));
}

TEST(MotionModel, PlanarConstantTurnIsExactForSmallSteps) {
  // vx = 0.3, vyaw = 0.78 and the centripetal ay = v w for 1 s: the robot moves on a circle of
  // radius v / w and its body velocity stays (0.3, 0). The position error is first order in the step.
  Vec<PlanarState::kDim> x = Vec<PlanarState::kDim>::Zero();
  x[PlanarState::kVx] = 0.3;
  x[PlanarState::kVyaw] = 0.78;
  x[PlanarState::kAy] = 0.3 * 0.78;
  for (int i = 0; i < 10000; ++i) PlanarMotionModel::predict(x, 1e-4, nullptr);
  const double R = 0.3 / 0.78;
  EXPECT_NEAR(x[PlanarState::kX], R * std::sin(0.78), 2e-5);
  EXPECT_NEAR(x[PlanarState::kY], R * (1 - std::cos(0.78)), 2e-5);
  EXPECT_NEAR(x[PlanarState::kYaw], 0.78, 1e-12);
  EXPECT_NEAR(x[PlanarState::kVx], 0.3, 1e-4);
  EXPECT_NEAR(x[PlanarState::kVy], 0.0, 1e-4);
}

TEST(MotionModel, PlanarWithoutCentripetalAccelerationGoesStraight) {
  // A body velocity with yaw rate but no lateral acceleration: in the world the velocity is constant.
  Vec<PlanarState::kDim> x = Vec<PlanarState::kDim>::Zero();
  x[PlanarState::kVx] = 0.3;
  x[PlanarState::kVyaw] = 0.78;
  for (int i = 0; i < 10000; ++i) PlanarMotionModel::predict(x, 1e-4, nullptr);
  EXPECT_NEAR(x[PlanarState::kX], 0.3, 1e-4);
  EXPECT_NEAR(x[PlanarState::kY], 0.0, 1e-4);
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {

// The relative pose's Jacobians (the mapper's odometry-link covariance) against central
// differences, at random pose pairs.
TEST(Jacobians, RelativePoseBetweenTwoPlanarPoses) {
  Rng rng(11, "relative_pose");
  const auto between = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const double c = std::cos(a.z()), s = std::sin(a.z());
    const Eigen::Vector2d d = b.head<2>() - a.head<2>();
    return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), wrap_angle(b.z() - a.z()));
  };
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d a(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-kPi, kPi));
    const Eigen::Vector3d b(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-kPi, kPi));
    Eigen::Matrix3d J_a, J_b, N_a, N_b;
    relative_pose_jacobians(a, b, J_a, J_b);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = Eigen::Vector3d::Unit(i) * h;
      Eigen::Vector3d da = between(a + d, b) - between(a - d, b), db = between(a, b + d) - between(a, b - d);
      da.z() = wrap_angle(da.z());
      db.z() = wrap_angle(db.z());
      N_a.col(i) = da / (2 * h);
      N_b.col(i) = db / (2 * h);
    }
    EXPECT_LT((J_a - N_a).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
    EXPECT_LT((J_b - N_b).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
  }
}

// Two poses that share their uncertainty entirely (the same error in both) have a certain
// relative pose; independent ones add their covariances.
TEST(RelativeMotion, SharedErrorCancelsAndIndependentErrorAdds) {
  const Eigen::Vector3d a(1, 2, 0.3), b(1.5, 2.2, 0.5);
  const Eigen::Matrix3d P = Eigen::Vector3d(1e-4, 2e-4, 0.25).asDiagonal();
  Eigen::Matrix3d J_a, J_b;
  relative_pose_jacobians(a, b, J_a, J_b);
  // The same translation error in both moves both poses alike: x and y cancel exactly.
  const Eigen::Matrix3d Pt = Eigen::Vector3d(1e-4, 2e-4, 0).asDiagonal();
  EXPECT_LT(relative_pose_covariance(a, b, Pt, Pt, Pt).cwiseAbs().maxCoeff(), 1e-18);
  const Eigen::Matrix3d independent = relative_pose_covariance(a, b, P, P, Eigen::Matrix3d::Zero());
  EXPECT_TRUE(independent.isApprox(J_a * P * J_a.transpose() + J_b * P * J_b.transpose()));
  EXPECT_NEAR(independent(2, 2), 0.5, 1e-12);
}

}  // namespace fusionmap::fusion
