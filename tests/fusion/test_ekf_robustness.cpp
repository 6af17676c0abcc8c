// The filter's edge cases: the Joseph update with any gain and with extreme conditioning, R's
// symmetry, and finiteness under random and adversarial input.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "fusion/ekf.hpp"
#include "fusion/engine.hpp"
#include "fusion/joseph.hpp"
#include "fusion/measurement_models.hpp"
#include "fusion/simd_kernels.hpp"

namespace fusionmap::fusion {

namespace {

using Planar = Ekf<PlanarMotionModel>;
using Full3D = Ekf<Full3DMotionModel>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

template <int N>
double min_eigenvalue(const Mat<N>& P) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(P)).eigenvalues().minCoeff();
}

/// Runs `body` on the portable kernels, then on the AVX2 ones when the CPU has them.
template <class F>
void on_each_kernel_path(F body) {
  simd::set_simd_enabled(false);
  body("portable");
  simd::set_simd_enabled(true);
  if (simd::simd_enabled()) body("avx2");
}

Measurement direct(double t, std::initializer_list<std::pair<int, double>> parts, double var) {
  Measurement m;
  m.t = t;
  m.kind = MeasKind::kDirect;
  m.z.resize(static_cast<int>(parts.size()));
  m.R = MeasMat::Identity(m.z.size(), m.z.size()) * var;
  int i = 0;
  for (const auto& [index, value] : parts) {
    m.index[i] = index;
    m.z[i++] = value;
  }
  return m;
}

/// The Joseph form multiplied out in long double, as the reference: (I - KH) P (I - KH)^T + K R K^T.
template <int N>
Mat<N> joseph_reference(const Mat<N>& P, const Eigen::MatrixXd& K, const Eigen::MatrixXd& H, const Eigen::MatrixXd& R) {
  using L = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const L A = L::Identity(N, N) - K.cast<long double>() * H.cast<long double>();
  const L out = A * P.template cast<long double>() * A.transpose() +
                K.cast<long double>() * R.cast<long double>() * K.transpose().cast<long double>();
  return out.cast<double>();
}

/// One random measurement for the model's state, `adversarial` of them poisoned: NaN, Inf, 1e300,
/// zero, negative or asymmetric variances, a wrong size, pitch at +-90 degrees (3D), and stamps
/// far in the past or the future, or not finite.
template <class S>
Measurement random_measurement(Rng& r, double t, int sensors, bool adversarial) {
  constexpr int N = S::kDim;
  Measurement m;
  m.t = m.t_arrival = t;
  m.sensor = static_cast<int>(r.uniform() * sensors) % sensors;
  m.seq = static_cast<uint64_t>(t * 1e6);
  const double u = r.uniform();
  const int dim = 1 + static_cast<int>(r.uniform() * 3) % 3;
  m.kind = MeasKind::kDirect;
  if (u < 0.15) m.kind = MeasKind::kIpsPosition;
  else if (u < 0.25) m.kind = MeasKind::kRange;
  else if (u < 0.35) m.kind = MeasKind::kGyroZ;
  else if (u < 0.45) m.kind = MeasKind::kAccelXY;
  else if (u < 0.5) m.kind = MeasKind::kWheelTwist;
  const int d = m.kind == MeasKind::kIpsPosition || m.kind == MeasKind::kAccelXY ? 2
              : (m.kind == MeasKind::kRange || m.kind == MeasKind::kGyroZ ? 1 : dim);
  m.z.resize(d);
  m.R = MeasMat::Identity(d, d) * std::pow(10.0, r.uniform(-6, 0));
  for (int i = 0; i < d; ++i) {
    m.index[i] = static_cast<int>(r.uniform() * N) % N;
    m.z[i] = r.normal(0, 0.5);
  }
  m.lever = {r.normal(0, 0.2), r.normal(0, 0.2), 0.3};
  m.anchor = {r.uniform(0, 6), r.uniform(0, 5), 2.5};
  if (!adversarial) return m;
  switch (static_cast<int>(r.uniform() * 12)) {
    case 0: m.z[0] = kNan; break;
    case 1: m.z[d - 1] = kInf; break;
    case 2: m.z[0] = r.bernoulli(0.5) ? 1e300 : -1e300; break;
    case 3: m.R(0, 0) = 0.0; break;
    case 4: m.R(d - 1, d - 1) = -1e-3; break;
    case 5: m.R(0, 0) = kNan; break;
    case 6: m.R = MeasMat::Identity(d, d) * 1e-300; break;  // Positive, but only just.
    case 7:
      if (d > 1) m.R(0, 1) = 0.5 * m.R(0, 0);  // Asymmetric.
      break;
    case 8:  // The Euler singularity: pitch measured at +-90 degrees, very precisely.
      m.kind = MeasKind::kDirect;
      m.index[0] = requires { S::kPitch; } ? 4 : 2;
      m.z[0] = r.bernoulli(0.5) ? kPi / 2 : -kPi / 2;
      m.R(0, 0) = 1e-12;
      break;
    case 9: m.t = t + (r.bernoulli(0.5) ? 1e9 : 1e300); break;
    case 10: m.t = r.bernoulli(0.5) ? -1e300 : t - 1e6; break;
    default: m.t = r.bernoulli(0.5) ? kNan : kInf;
  }
  return m;
}

/// Pushes `count` measurements through a FusionEngine (a tenth adversarial; a tenth arriving up to
/// 0.3 s late, which rolls the filter back), checking x, P and the sampled estimate for
/// finiteness after every one.
template <class Model>
void never_non_finite(long count, uint64_t seed) {
  constexpr int N = Model::N;
  EngineOptions o;
  o.history_length_s = 0.5;
  o.sensor_names = {"a", "b", "c", "d"};
  o.rejection_threshold = {kNoGate, 6.0, kNoGate, 3.0};
  o.max_consecutive_rejections = {0, 5, 0, 2};
  o.max_time_jump_s = 60.0;
  FusionEngine<Model> e(o);
  e.initialize(Vec<N>::Zero(), Mat<N>::Identity(), Mat<N>::Identity() * 0.1, 0.0);
  Rng r(seed);
  long accepted = 0, bad = 0;
  std::array<long, 16> reasons{};
  Vec<N> x;
  Mat<N> P;
  for (long k = 0; k < count; ++k) {
    const double t = 1e-3 * static_cast<double>(k) - (r.bernoulli(0.1) ? r.uniform(0.0, 0.3) : 0.0);
    const CorrectResult res = e.push(random_measurement<typename Model::State>(r, t, 4, r.bernoulli(0.1)));
    accepted += res.accepted;
    ++reasons[static_cast<int>(res.reason)];
    if (!e.ekf().x().allFinite() || !e.ekf().P().allFinite()) ++bad;
    if (k % 64 == 0) {
      e.estimate_at(e.time() + 0.1, x, P);
      if (!x.allFinite() || !P.allFinite()) ++bad;
    }
    ASSERT_EQ(bad, 0) << "non-finite after measurement " << k;
  }
  std::printf("%ld measurements, %ld accepted, filter time %.3f s; by reason:", count, accepted, e.time());
  for (int i = 0; i <= static_cast<int>(Rejection::kTimeJump); ++i) {
    std::printf(" %s %ld", to_string(static_cast<Rejection>(i)), reasons[i]);
  }
  std::printf("\n");
  EXPECT_GT(accepted, count / 4) << "the filter must still be working";
  EXPECT_LT(e.time(), 1e-3 * static_cast<double>(count) + 1.0) << "a bad stamp carried the filter away";
}

}  // namespace

// "The filter never outputs NaN", under 10^6 random and adversarial measurements, for each model.
TEST(EkfRobustness, NeverNonFiniteUnderAMillionRandomAndAdversarialMeasurements) {
  never_non_finite<PlanarMotionModel>(500000, 1);
  never_non_finite<Full3DMotionModel>(500000, 2);
}

// R must be symmetric: an asymmetric one is refused, one symmetric to rounding is taken.
TEST(EkfRobustness, AsymmetricMeasurementCovarianceIsRefused) {
  Planar f;
  f.reset(Vec<10>::Zero(), Mat<10>::Identity(), 0.0);
  Measurement m = direct(0.0, {{PlanarState::kVx, 0.1}, {PlanarState::kVy, 0.0}}, 1e-2);
  m.R(0, 1) = 5e-3;
  EXPECT_EQ(f.correct(m, kNoGate).reason, Rejection::kBadCovariance);
  EXPECT_EQ(f.x(), Vec<10>::Zero());
  m.R(1, 0) = 5e-3 * (1 + 1e-14);  // Symmetric to rounding.
  EXPECT_TRUE(f.correct(m, kNoGate).accepted);
  m.R(0, 1) = m.R(1, 0) = 2e-2;  // Symmetric but not positive definite (correlation 2).
  EXPECT_EQ(f.correct(m, kNoGate).reason, Rejection::kBadCovariance);
}

// A measurement whose NIS is not finite is refused, gate or no gate: with robot_localization's
// default threshold (infinity), inf > inf is false and the old gate let it through.
TEST(EkfRobustness, NonFiniteNisIsRejected) {
  for (double threshold : {4.0, kNoGate}) {
    Planar f;
    f.reset(Vec<10>::Zero(), Mat<10>::Identity(), 0.0);
    // Finite inputs whose NIS overflows: y^T S^-1 y = (1e200)^2 / 1 = inf.
    const CorrectResult r = f.correct(direct(0.0, {{PlanarState::kVx, 1e200}}, 1e-6), threshold);
    EXPECT_FALSE(r.accepted) << threshold;
    EXPECT_EQ(r.reason, Rejection::kNotFinite) << threshold;
    EXPECT_EQ(f.x(), Vec<10>::Zero()) << threshold;
  }
}

// A prediction that would overflow leaves the filter where it was and says so.
TEST(EkfRobustness, PredictionThatWouldOverflowIsRefused) {
  Full3D f;
  Vec<15> x = Vec<15>::Zero();
  x[Full3DState::kVx] = 1.0;
  f.reset(x, Mat<15>::Identity(), 0.0);
  f.set_process_noise(Mat<15>::Identity());
  EXPECT_FALSE(f.predict_to(1e300));
  EXPECT_EQ(f.time(), 0.0);
  EXPECT_EQ(f.x(), x);
  EXPECT_FALSE(f.predict_to(std::nan("")));
  EXPECT_TRUE(f.predict_to(1.0));
  EXPECT_NEAR(f.x()[Full3DState::kX], 1.0, 1e-12);
}

// A measurement with more components than a measurement can hold, or a size its model does not
// take, is refused before anything is indexed.
TEST(EkfRobustness, MeasurementSizeIsCheckedBeforeIndexing) {
  Planar f;
  f.reset(Vec<10>::Zero(), Mat<10>::Identity(), 0.0);
  Measurement m = direct(0.0, {{PlanarState::kX, 0.0}}, 1e-2);
  m.kind = MeasKind::kIpsPosition;  // Takes 2 components; has 1.
  EXPECT_EQ(f.correct(m, kNoGate).reason, Rejection::kModel);
  m.R.resize(2, 2);  // R's size differs from z's.
  m.R.setIdentity();
  m.kind = MeasKind::kDirect;
  EXPECT_EQ(f.correct(m, kNoGate).reason, Rejection::kModel);
  MeasVec z;
  MeasJac<10> H;
  std::array<bool, kMaxMeasDim> angle;
  m.z.resize(0);
  EXPECT_FALSE(linearize<PlanarState>(m, f.x(), z, H, angle));
}

// A position known to 3e4 m observed to 3e-5 m (variance ratio 1e18): the posterior variance is
// R's. Written out as P - (K D^T + D K^T) with D = G - K S / 2, the update cancels two numbers of
// 1e9 and loses R entirely (S = 1e9 + 1e-9 rounds to 1e9), leaving a zero or negative variance.
TEST(EkfJoseph, KeepsTheMeasurementVarianceUnderExtremeConditioning) {
  on_each_kernel_path([](const char* path) {
    using S3 = Full3DState;
    Full3D f;
    Mat<15> P = Mat<15>::Identity() * 1e9;
    P(S3::kX, S3::kY) = P(S3::kY, S3::kX) = 0.5e9;  // Correlated, so an error can go negative.
    f.reset(Vec<15>::Zero(), P, 0.0);
    const CorrectResult r = f.correct(direct(0.0, {{S3::kX, 1.0}, {S3::kY, 2.0}}, 1e-9), kNoGate);
    ASSERT_TRUE(r.accepted) << path;
    EXPECT_NEAR(f.P()(S3::kX, S3::kX), 1e-9, 1e-12) << path;
    EXPECT_NEAR(f.P()(S3::kY, S3::kY), 1e-9, 1e-12) << path;
    EXPECT_GT(min_eigenvalue<15>(f.P()), 0.0) << path;
  });
}

// The update equals the Joseph form for ANY gain, not only the optimal one: deliberately scaled
// and perturbed gains, random P, H and R, both kernel paths and both forms (one step, two steps),
// compared with the product form in long double. P stays symmetric positive definite every time.
TEST(EkfJoseph, EqualsTheProductFormForSuboptimalGains) {
  on_each_kernel_path([](const char* path) {
    Rng rng(17);
    double worst = 0.0;
    for (int trial = 0; trial < 300; ++trial) {
      constexpr int N = 15;
      const int m = 1 + trial % 6;
      Eigen::MatrixXd A(N, N);
      for (int i = 0; i < A.size(); ++i) A.data()[i] = rng.normal(0, 1);
      Mat<N> P = A * A.transpose() / N + Mat<N>::Identity() * 1e-3;
      symmetrize(P);  // Exactly, as the filter keeps it: the AVX2 kernel then keeps it so.
      Eigen::MatrixXd H(m, N), B(m, m), K(N, m);
      for (int i = 0; i < H.size(); ++i) H.data()[i] = rng.normal(0, 1);
      for (int i = 0; i < B.size(); ++i) B.data()[i] = rng.normal(0, 0.1);
      const Eigen::MatrixXd R = B * B.transpose() + Eigen::MatrixXd::Identity(m, m) * 1e-2;
      const Eigen::MatrixXd G = P * H.transpose(), S0 = H * G;
      const Eigen::MatrixXd K_opt = G * (S0 + R).inverse();
      const double scale = trial % 3 == 0 ? 0.5 : (trial % 3 == 1 ? 1.7 : 1.0);
      for (int i = 0; i < K.size(); ++i) K.data()[i] = scale * K_opt.data()[i] + rng.normal(0, 0.05);
      const Mat<N> ref = joseph_reference<N>(P, K, H, R);
      for (bool two_steps : {false, true}) {  // The one-step form (chosen here: S0 / R is small) and the two-step one.
        Mat<N> P_out = P;
        joseph_update<N, Eigen::Dynamic, kMaxMeasDim>(P_out, K, G, S0, R, two_steps);
        worst = std::max(worst, (P_out - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff());
        ASSERT_EQ((P_out - P_out.transpose()).cwiseAbs().maxCoeff(), 0.0) << path << " trial " << trial;
        ASSERT_GT(min_eigenvalue<N>(P_out), 0.0) << path << " trial " << trial;
      }
    }
    std::printf("%s kernels: largest difference from the long-double Joseph product form %.2e (relative)\n", path,
                worst);
    EXPECT_LT(worst, 1e-13) << path;
  });
}

}  // namespace fusionmap::fusion
