#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "fusion/ekf.hpp"

namespace fusionmap::fusion {

namespace {
using Planar = Ekf<PlanarMotionModel>;
using S = PlanarState;

Planar make_filter() {
  Planar f;
  Vec<9> x = Vec<9>::Zero();
  Mat<9> P = Mat<9>::Identity() * 0.5;
  f.reset(x, P, 0.0);
  Mat<9> Q = Mat<9>::Identity() * 0.01;
  f.set_process_noise(Q);
  return f;
}

Measurement ips(double t, double x, double y, double var = 4e-4) {
  Measurement m;
  m.t = t;
  m.kind = MeasKind::kIpsPosition;
  m.z.resize(2);
  m.z << x, y;
  m.R = MeasMat::Identity(2, 2) * var;
  m.lever = {-0.05, 0.0, 0.3};
  return m;
}

bool symmetric_pd(const Mat<9>& P) {
  // Exactly symmetric: the correction ends with symmetrize().
  if ((P - P.transpose()).cwiseAbs().maxCoeff() != 0.0) return false;
  return Eigen::SelfAdjointEigenSolver<Mat<9>>(P).eigenvalues().minCoeff() > 0;
}
}  // namespace

TEST(Ekf, CovarianceStaysSymmetricPositiveDefinite) {
  Planar f = make_filter();
  Rng r(5);
  for (int k = 1; k <= 5000; ++k) {
    const double t = 0.01 * k;
    f.predict_to(t);
    Measurement m;
    m.t = t;
    switch (k % 4) {
      case 0: m = ips(t, r.normal(0, 0.02), r.normal(0, 0.02), 1e-8); break;  // Very precise: stresses the update.
      case 1:
        m.kind = MeasKind::kGyroZ;
        m.z.resize(1);
        m.z << r.normal(0, 0.01);
        m.R = MeasMat::Identity(1, 1) * 1e-4;
        break;
      case 2:
        m.kind = MeasKind::kAccelXY;
        m.z.resize(2);
        m.z << r.normal(0, 0.1), r.normal(0, 0.1);
        m.R = MeasMat::Identity(2, 2) * 1e-2;
        m.lever = {0.11, 0.005, 0.2};
        break;
      default:
        m.kind = MeasKind::kDirect;
        m.z.resize(2);
        m.z << r.normal(0, 0.01), 0.0;
        m.R = MeasMat::Identity(2, 2) * 1e-10;
        m.index[0] = S::kVx;
        m.index[1] = S::kVy;
    }
    ASSERT_TRUE(f.correct(m, kNoGate).accepted);
    ASSERT_TRUE(symmetric_pd(f.P())) << "step " << k << "\n" << f.P();
    ASSERT_TRUE(f.x().allFinite());
  }
}

TEST(Ekf, GateRejectsOutlierAndCountsDistance) {
  Planar f = make_filter();
  f.reset(Vec<9>::Zero(), Mat<9>::Identity() * 1e-4, 0.0);
  const CorrectResult near = f.correct(ips(0, -0.05, 0.005), 4.0);
  EXPECT_TRUE(near.accepted);
  const CorrectResult far = f.correct(ips(0, 0.5, 0.5), 4.0);
  EXPECT_FALSE(far.accepted);
  EXPECT_EQ(far.reason, Rejection::kGate);
  EXPECT_GT(far.mahalanobis, 4.0);
  EXPECT_NEAR(far.nis, far.mahalanobis * far.mahalanobis, 1e-9);
}

TEST(Ekf, BadMeasurementsRejectedWithReason) {
  Planar f = make_filter();
  const Vec<9> before = f.x();
  Measurement nan = ips(0, std::nan(""), 0);
  EXPECT_EQ(f.correct(nan, kNoGate).reason, Rejection::kNotFinite);
  Measurement inf = ips(0, 0, 0);
  inf.R(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.correct(inf, kNoGate).reason, Rejection::kNotFinite);
  EXPECT_EQ(f.correct(ips(0, 0, 0, 0.0), kNoGate).reason, Rejection::kBadCovariance);
  EXPECT_EQ(f.correct(ips(0, 0, 0, -1.0), kNoGate).reason, Rejection::kBadCovariance);
  Measurement wrong_dim = ips(0, 0, 0);
  wrong_dim.kind = MeasKind::kGyroZ;  // Gyro takes 1 component, not 2.
  EXPECT_EQ(f.correct(wrong_dim, kNoGate).reason, Rejection::kModel);
  EXPECT_EQ(f.x(), before);
}

TEST(Ekf, YawInnovationIsWrapped) {
  Planar f = make_filter();
  Vec<9> x = Vec<9>::Zero();
  x[S::kYaw] = kPi - 0.05;
  f.reset(x, Mat<9>::Identity() * 0.01, 0.0);
  Measurement m;
  m.kind = MeasKind::kDirect;
  m.z.resize(1);
  m.z << -kPi + 0.05;  // 0.1 rad away across the wrap, not 2 pi - 0.1.
  m.R = MeasMat::Identity(1, 1) * 0.01;
  m.index[0] = S::kYaw;
  const CorrectResult r = f.correct(m, 3.0);
  ASSERT_TRUE(r.accepted);
  EXPECT_NEAR(r.mahalanobis, 0.1 / std::sqrt(0.02), 1e-9);
  EXPECT_NEAR(std::abs(f.x()[S::kYaw]), kPi, 0.06);  // Moved across the wrap, by half the gap.
  EXPECT_GE(f.x()[S::kYaw], -kPi);
  EXPECT_LT(f.x()[S::kYaw], kPi);
}

TEST(Ekf, JosephMatchesSimpleFormForOptimalGain) {
  // With the optimal gain, (I-KH)P(I-KH)^T + KRK^T equals (I-KH)P (paper eq. 6) in exact arithmetic.
  Planar f = make_filter();
  Rng r(9);
  Mat<9> A;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) A(i, j) = r.uniform(-1, 1);
  const Mat<9> P0 = A * A.transpose() + Mat<9>::Identity();
  f.reset(Vec<9>::Zero(), P0, 0.0);
  const Measurement m = ips(0, 0.1, 0.2, 0.01);
  f.correct(m, kNoGate);
  Eigen::Matrix<double, 2, 9> H = Eigen::Matrix<double, 2, 9>::Zero();
  H(0, S::kX) = 1;
  H(1, S::kY) = 1;
  H(0, S::kYaw) = -0.0;  // yaw = 0: d/dyaw of R(yaw) lever = (-ly, lx) = (0, -0.05).
  H(1, S::kYaw) = -0.05;
  const Eigen::Matrix2d Sm = H * P0 * H.transpose() + Eigen::Matrix2d::Identity() * 0.01;
  const Eigen::Matrix<double, 9, 2> K = P0 * H.transpose() * Sm.inverse();
  const Mat<9> simple = (Mat<9>::Identity() - K * H) * P0;
  EXPECT_LT((f.P() - simple).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(Ekf, PredictAddsProcessNoiseTimesDt) {
  Planar f = make_filter();
  f.reset(Vec<9>::Zero(), Mat<9>::Zero(), 0.0);
  Mat<9> Q = Mat<9>::Zero();
  Q(S::kVyaw, S::kVyaw) = 0.5;
  f.set_process_noise(Q);
  f.predict_to(0.2);
  EXPECT_NEAR(f.P()(S::kVyaw, S::kVyaw), 0.1, 1e-15);
  EXPECT_NEAR(f.P()(S::kYaw, S::kVyaw), 0.0, 1e-15);
  f.predict_to(0.1);  // Never backwards.
  EXPECT_DOUBLE_EQ(f.time(), 0.2);
}

TEST(Ekf, SymmetrizeAveragesBothTrianglesWithoutAliasing) {
  Mat<3> P;
  P << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  symmetrize(P);
  Mat<3> expected;
  expected << 1, 3, 5, 3, 5, 7, 5, 7, 9;
  EXPECT_EQ(P, expected);
}

}  // namespace fusionmap::fusion
