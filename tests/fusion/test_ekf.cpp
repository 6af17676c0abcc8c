#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "fusion/ekf.hpp"
#include "fusion/measurement_models.hpp"
#include "fusion/simd_kernels.hpp"
#include "fusion/small_linalg.hpp"
#include "random_models.hpp"

namespace fusionmap::fusion {

namespace {
using Planar = Ekf<PlanarMotionModel>;
using S = PlanarState;

Planar make_filter() {
  Planar f;
  Vec<PlanarState::kDim> x = Vec<PlanarState::kDim>::Zero();
  Mat<PlanarState::kDim> P = Mat<PlanarState::kDim>::Identity() * 0.5;
  f.reset(x, P, 0.0);
  Mat<PlanarState::kDim> Q = Mat<PlanarState::kDim>::Identity() * 0.01;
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

bool symmetric_pd(const Mat<PlanarState::kDim>& P) {
  // Exactly symmetric: the correction ends with symmetrize().
  if ((P - P.transpose()).cwiseAbs().maxCoeff() != 0.0) return false;
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(P)).eigenvalues().minCoeff() > 0;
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
  f.reset(Vec<PlanarState::kDim>::Zero(), Mat<PlanarState::kDim>::Identity() * 1e-4, 0.0);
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
  const Vec<PlanarState::kDim> before = f.x();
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
  Vec<PlanarState::kDim> x = Vec<PlanarState::kDim>::Zero();
  x[S::kYaw] = kPi - 0.05;
  f.reset(x, Mat<PlanarState::kDim>::Identity() * 0.01, 0.0);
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
  Mat<PlanarState::kDim> A;
  for (int i = 0; i < PlanarState::kDim; ++i)
    for (int j = 0; j < PlanarState::kDim; ++j) A(i, j) = r.uniform(-1, 1);
  const Mat<PlanarState::kDim> P0 = A * A.transpose() + Mat<PlanarState::kDim>::Identity();
  f.reset(Vec<PlanarState::kDim>::Zero(), P0, 0.0);
  const Measurement m = ips(0, 0.1, 0.2, 0.01);
  f.correct(m, kNoGate);
  Eigen::Matrix<double, 2, PlanarState::kDim> H = Eigen::Matrix<double, 2, PlanarState::kDim>::Zero();
  H(0, S::kX) = 1;
  H(1, S::kY) = 1;
  H(0, S::kYaw) = -0.0;  // yaw = 0: d/dyaw of R(yaw) lever = (-ly, lx) = (0, -0.05).
  H(1, S::kYaw) = -0.05;
  const Eigen::Matrix2d Sm = H * P0 * H.transpose() + Eigen::Matrix2d::Identity() * 0.01;
  const Eigen::Matrix<double, PlanarState::kDim, 2> K = P0 * H.transpose() * Sm.inverse();
  const Mat<PlanarState::kDim> simple = (Mat<PlanarState::kDim>::Identity() - K * H) * P0;
  EXPECT_LT((f.P() - simple).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(Ekf, PredictAddsProcessNoiseTimesDt) {
  Planar f = make_filter();
  f.reset(Vec<PlanarState::kDim>::Zero(), Mat<PlanarState::kDim>::Zero(), 0.0);
  Mat<PlanarState::kDim> Q = Mat<PlanarState::kDim>::Zero();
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

namespace {
using test::random_spd;

// The filter's propagation visits only F's pattern; it must equal the dense F P F^T + Q dt.
template <class Model>
void check_predict_against_dense(uint64_t seed) {
  constexpr int N = Model::N;
  Rng r(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec<N> x = test::random_state<N>(r, 0.8);  // Roll and pitch well inside +-pi/2.
    const Mat<N> P = random_spd<N>(r);
    const Mat<N> Q = random_spd<N>(r) * 0.01;
    const double dt = r.uniform(0.001, 0.2);
    Ekf<Model> f;
    f.reset(x, P, 1.0);
    f.set_process_noise(Q);
    f.predict_to(1.0 + dt);
    Vec<N> x_pred = x;
    Mat<N> F;
    Model::predict(x_pred, dt, &F);
    const Mat<N> dense = F * P * F.transpose() + Q * dt;
    EXPECT_LT((f.P() - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff()) << "trial " << trial;
    EXPECT_EQ((f.P() - f.P().transpose()).cwiseAbs().maxCoeff(), 0.0);
  }
}

// The correction's rank-2m Joseph update against the textbook (I - KH) P (I - KH)^T + K R K^T,
// and its state update against x + K (z - h(x)).
template <class Model>
void check_joseph_against_dense(const Measurement& m, uint64_t seed) {
  constexpr int N = Model::N;
  using State = typename Model::State;
  Rng r(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec<N> x = test::random_state<N>(r, 0.8);  // Roll and pitch well inside +-pi/2.
    const Mat<N> P = random_spd<N>(r);
    Ekf<Model> f;
    f.reset(x, P, 0.0);
    ASSERT_TRUE(f.correct(m, kNoGate).accepted);
    MeasVec z_pred;
    MeasJac<N> Hd;
    std::array<bool, kMaxMeasDim> angle;
    ASSERT_TRUE(linearize<State>(m, x, z_pred, Hd, angle));
    const Eigen::MatrixXd H = Hd, R = m.R;
    const Eigen::MatrixXd S = H * P * H.transpose() + R;
    const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
    const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(N, N) - K * H;
    const Eigen::MatrixXd joseph = IKH * P * IKH.transpose() + K * R * K.transpose();
    EXPECT_LT((f.P() - joseph).cwiseAbs().maxCoeff(), 1e-12 * P.cwiseAbs().maxCoeff()) << "trial " << trial;
    Eigen::VectorXd y = m.z - z_pred;
    for (int i = 0; i < y.size(); ++i)
      if (angle[i]) y[i] = wrap_angle(y[i]);
    Vec<N> x_expected = x + K * y;
    for (int a : State::kAngles) x_expected[a] = wrap_angle(x_expected[a]);
    EXPECT_LT((f.x() - x_expected).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_EQ((f.P() - f.P().transpose()).cwiseAbs().maxCoeff(), 0.0);
  }
}

Measurement direct(std::initializer_list<int> index, double var) {
  Measurement m;
  m.kind = MeasKind::kDirect;
  m.z.setZero(static_cast<int>(index.size()));
  m.R = MeasMat::Identity(m.z.size(), m.z.size()) * var;
  m.R(0, m.z.size() - 1) = m.R(m.z.size() - 1, 0) = 0.3 * var;  // A correlated pair.
  int i = 0;
  for (int k : index) m.index[i++] = k;
  return m;
}
}  // namespace

/// Runs `body` with the AVX2 kernels (when this CPU has them) and with the portable ones.
template <class Body>
void on_both_kernel_paths(Body body) {
  for (const bool avx2 : {true, false}) {
    simd::set_simd_enabled(avx2);
    SCOPED_TRACE(simd::simd_enabled() ? "AVX2 kernels" : "portable kernels");
    body();
  }
  simd::set_simd_enabled(true);
}

TEST(Ekf, SparsePredictEqualsDensePropagation) {
  on_both_kernel_paths([] {
    check_predict_against_dense<PlanarMotionModel>(21);
    check_predict_against_dense<Full3DMotionModel>(22);
  });
}

TEST(Ekf, JosephUpdateEqualsTextbookForm) {
  on_both_kernel_paths([] {
    check_joseph_against_dense<PlanarMotionModel>(ips(0, 0.1, 0.2, 0.01), 31);
    check_joseph_against_dense<PlanarMotionModel>(direct({S::kVx, S::kVy}, 1e-3), 32);
    check_joseph_against_dense<Full3DMotionModel>(ips(0, 0.1, 0.2, 0.01), 33);
    check_joseph_against_dense<Full3DMotionModel>(direct({Full3DState::kRoll, Full3DState::kPitch, Full3DState::kYaw}, 1e-3), 34);
    check_joseph_against_dense<Full3DMotionModel>(
        direct({Full3DState::kX, Full3DState::kY, Full3DState::kZ, Full3DState::kRoll, Full3DState::kPitch}, 1e-2), 35);
  });
}

TEST(SimdKernels, SwitchFollowsTheCpu) {
  simd::set_simd_enabled(false);
  EXPECT_FALSE(simd::simd_enabled());
  simd::set_simd_enabled(true);
  EXPECT_EQ(simd::simd_enabled(), simd::cpu_has_avx2_fma());
  if (!simd::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA: only the portable kernels ran";
}

// The sizes the motion models do not use go through the kernels' plain-loop fallbacks.
TEST(SimdKernels, OtherSizes) {
  if (!simd::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  Rng r(51);
  const Mat<7> A = random_spd<7>(r);
  Eigen::Matrix<double, 7, 2> U, V;
  for (int i = 0; i < 7; ++i)
    for (int k = 0; k < 2; ++k) {
      U(i, k) = r.uniform(-1, 1);
      V(i, k) = r.uniform(-1, 1);
    }
  Mat<7> B = A;
  simd::symmetric_rank2k_update_avx2(B.data(), U.data(), V.data(), 7, 2);
  EXPECT_LT((B - (A - (U * V.transpose() + V * U.transpose()))).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_EQ(B, B.transpose());
  // The propagation kernel serves only the two models' own sizes; it refuses others.
  double zero[patterns::Full3D::kEntries] = {};
  EXPECT_FALSE(simd::pattern_columns_avx2(patterns::PatternId::kFull3D, A.data(), 7, zero, B.data()));
}

// The filter uses the propagation kernel for the 3D model only (tested through the filter above);
// its planar instantiation is checked here against dense products, on both passes.
TEST(SimdKernels, PlanarPatternPassesMatchDenseProducts) {
  if (!simd::cpu_has_avx2_fma()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  using Pat = patterns::Planar;
  Rng r(52);
  const Mat<10> P = random_spd<10>(r);
  double coef[Pat::kEntries];
  Mat<10> F = Mat<10>::Identity();
  for (int e = 0; e < Pat::kEntries; ++e) {
    coef[e] = r.uniform(-1, 1);
    F(Pat::kRow[e], Pat::kCol[e]) += coef[e];
  }
  Eigen::Matrix<double, 10, 5> U;
  ASSERT_TRUE(simd::pattern_columns_avx2(Pat::kId, P.data(), 10, coef, U.data()));
  EXPECT_LT((U - (P * F.transpose()).leftCols<5>()).cwiseAbs().maxCoeff(), 1e-13);
  const Eigen::Matrix<double, 5, 10> W = U.transpose();
  Eigen::Matrix<double, 5, 5> Z;
  ASSERT_TRUE(simd::pattern_columns_avx2(Pat::kId, W.data(), 5, coef, Z.data()));
  EXPECT_LT((Z - (W * F.transpose()).leftCols<5>()).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(SmallLinalg, InvertSpdMatchesInverseAndRejectsIndefinite) {
  Rng r(41);
  const Mat<4> S = random_spd<4>(r);
  Mat<4> S_inv;
  ASSERT_TRUE(invert_spd(S, S_inv));
  EXPECT_LT((S_inv * S - Mat<4>::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(S_inv, S_inv.transpose());
  Mat<4> indefinite = S;
  indefinite(3, 3) = -1.0;
  EXPECT_FALSE(invert_spd(indefinite, S_inv));
}

TEST(SmallLinalg, SymmetricRank2kUpdateMatchesDenseProduct) {
  Rng r(42);
  Mat<15> A = random_spd<15>(r);
  Eigen::Matrix<double, 15, 3> U, V;
  for (int i = 0; i < 15; ++i)
    for (int k = 0; k < 3; ++k) {
      U(i, k) = r.uniform(-1, 1);
      V(i, k) = r.uniform(-1, 1);
    }
  const Mat<15> dense = A - (U * V.transpose() + V * U.transpose());
  symmetric_rank2k_update<15, 3, 3>(A, U, V);
  EXPECT_LT((A - dense).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_EQ(A, A.transpose());
}

}  // namespace fusionmap::fusion
