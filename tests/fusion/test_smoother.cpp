// The RTS smoother against theory, statistically: on linear models that the planar filter runs
// exactly (yaw held at 0, so x moves by vx dt), Monte-Carlo errors of the filter and the smoother
// must match their steady-state Riccati covariances, and the filter/smoother error ratio must match
// the theoretical one. That ratio depends on what drives the error: about sqrt(2) = 1.41 when the
// position itself random-walks, about 2 when a random-walking velocity drives it (as a heading or
// slip error drives a robot's cross- or along-track error between IPS fixes).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "core/rng.hpp"
#include "fusion/smoother.hpp"

namespace fusionmap::fusion {

namespace {

using S = PlanarState;
constexpr int N = S::kDim;
constexpr double kDt = 0.1;   // 10 Hz fixes, one predict per fix.
constexpr double kR = 1e-4;   // Fix variance: 1 cm std.
constexpr int kSteps = 400;
constexpr int kSmootherRuns = 1000;
constexpr int kFrom = 150, kTo = 250;  // Steady state, far from both ends.

struct MonteCarlo {
  double mse_filter = 0, mse_smoother = 0;  ///< Of x over the steady-state steps and all runs.
  double P_filter = 0, P_smoother = 0;      ///< Mean reported variance of x there.
  /// The step's motion x_k - x_k-1: its mean squared error and mean reported variance, from the
  /// filter's cross-covariance (filtered_cross_covariances) and the smoother's lag-one.
  double mse_step_filter = 0, mse_step_smoother = 0, P_step_filter = 0, P_step_smoother = 0;
};

/// Truth: x_k+1 = x_k + v_k dt + w_x, v_k+1 = v_k + w_v with w ~ N(0, q dt), measured x + N(0, R).
/// The filter is given exactly this model (every other state frozen near zero).
MonteCarlo run(double q_x, double q_v) {
  MonteCarlo mc;
  for (int run = 0; run < kSmootherRuns; ++run) {
    Rng rng(static_cast<uint64_t>(run) + 1, "smoother_test");
    Mat<N> P0 = Mat<N>::Identity() * 1e-12, Q = Mat<N>::Identity() * 1e-12;
    P0(S::kX, S::kX) = 1.0;
    // Without velocity noise the velocity is a known constant (0), as the steady-state theory has it.
    const double P0_v = q_v > 1e-9 ? 0.01 : 1e-12;
    P0(S::kVx, S::kVx) = P0_v;
    Q(S::kX, S::kX) = q_x;
    Q(S::kVx, S::kVx) = q_v;
    Ekf<PlanarMotionModel> f;
    f.reset(Vec<N>::Zero(), P0, 0.0);
    f.set_process_noise(Q);
    std::vector<PredictRecord<N>> records;
    f.record_to(&records);
    double x = rng.normal(0.0, 1.0), v = rng.normal(0.0, std::sqrt(P0_v));
    std::vector<double> truth, filtered, filtered_var;
    for (int k = 0; k < kSteps; ++k) {
      if (k > 0) {
        x += v * kDt + rng.normal(0.0, std::sqrt(q_x * kDt));
        v += rng.normal(0.0, std::sqrt(q_v * kDt));
      }
      f.predict_to(k * kDt);
      Measurement m;
      m.t = k * kDt;
      m.kind = MeasKind::kDirect;
      m.z.resize(1);
      m.z[0] = x + rng.normal(0.0, std::sqrt(kR));
      m.R = MeasMat::Identity(1, 1) * kR;
      m.index[0] = S::kX;
      EXPECT_TRUE(f.correct(m, kNoGate).accepted);
      truth.push_back(x);
      filtered.push_back(f.x()[S::kX]);
      filtered_var.push_back(f.P()(S::kX, S::kX));
    }
    const auto sm = rts_smooth<PlanarMotionModel>(records, f.Q(), f.x(), f.P(), f.time());
    std::vector<double> times;
    for (int k = kFrom; k < kTo; ++k) times.push_back(k * kDt);
    std::vector<Mat<N>> lag_one;
    const auto at = rts_smooth_at<PlanarMotionModel>(records, f.Q(), f.x(), f.P(), f.time(), times, &lag_one);
    const auto cross = filtered_cross_covariances<PlanarMotionModel>(records, f.Q(), f.P(), f.time(), times);
    for (int k = kFrom; k < kTo; ++k) {
      const SmoothedState<N> s = smoothed_at<PlanarMotionModel>(sm, k * kDt);
      // The one-pass version keeps only these times; it must give the same states.
      EXPECT_EQ(at[k - kFrom].x, s.x);
      EXPECT_EQ(at[k - kFrom].P, s.P);
      const double n = static_cast<double>(kSmootherRuns * (kTo - kFrom));
      mc.mse_filter += std::pow(filtered[k] - truth[k], 2) / n;
      mc.mse_smoother += std::pow(s.x[S::kX] - truth[k], 2) / n;
      mc.P_filter += filtered_var[k] / n;
      mc.P_smoother += s.P(S::kX, S::kX) / n;
      if (k == kFrom) continue;
      const std::size_t j = k - kFrom;
      const double m = static_cast<double>(kSmootherRuns * (kTo - kFrom - 1));
      const double step_f = (filtered[k] - filtered[k - 1]) - (truth[k] - truth[k - 1]);
      const double step_s = (at[j].x[S::kX] - at[j - 1].x[S::kX]) - (truth[k] - truth[k - 1]);
      mc.mse_step_filter += step_f * step_f / m;
      mc.mse_step_smoother += step_s * step_s / m;
      mc.P_step_filter += (filtered_var[k - 1] + filtered_var[k] - 2 * cross[j](S::kX, S::kX)) / m;
      mc.P_step_smoother += (at[j - 1].P(S::kX, S::kX) + at[j].P(S::kX, S::kX) - 2 * lag_one[j](S::kX, S::kX)) / m;
    }
  }
  return mc;
}

struct Theory {
  double P_filter, P_smoother;            ///< Steady-state variance of x.
  double P_step_filter, P_step_smoother;  ///< Of the step x_k - x_k-1.
};

/// Steady-state filtered and smoothed variance of x for the same model, from the Riccati
/// recursions (two states: x, v), and of one step's motion: the filtered errors' cross-covariance
/// is Cov(e_k, e_k-1) = (I - K H) F P, the smoothed ones' (lag one) Cov(e_k-1, e_k) = C Ps.
Theory theory(double q_x, double q_v) {
  Eigen::Matrix2d F, Q;
  F << 1, kDt, 0, 1;
  Q << q_x * kDt, 0, 0, q_v * kDt;
  const Eigen::RowVector2d H(1, 0);
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity(), Pp = P;
  for (int i = 0; i < 20000; ++i) {
    Pp = F * P * F.transpose() + Q;
    const Eigen::Vector2d K = Pp * H.transpose() / (H * Pp * H.transpose() + kR);
    P = (Eigen::Matrix2d::Identity() - K * H) * Pp;
  }
  // Steady-state RTS: Ps = P + C (Ps - Pp) C^T, iterated to its fixed point.
  const Eigen::Matrix2d C = P * F.transpose() * Pp.inverse();
  Eigen::Matrix2d Ps = P;
  for (int i = 0; i < 20000; ++i) Ps = P + C * (Ps - Pp) * C.transpose();
  const Eigen::Vector2d K = Pp * H.transpose() / (H * Pp * H.transpose() + kR);
  const Eigen::Matrix2d cross_f = (Eigen::Matrix2d::Identity() - K * H) * F * P, cross_s = C * Ps;
  return {P(0, 0), Ps(0, 0), 2 * P(0, 0) - 2 * cross_f(0, 0), 2 * Ps(0, 0) - 2 * cross_s(0, 0)};
}

void check(const char* name, double q_x, double q_v, double ratio_lo, double ratio_hi) {
  const MonteCarlo mc = run(q_x, q_v);
  const Theory th = theory(q_x, q_v);
  const double Pf = th.P_filter, Ps = th.P_smoother;
  const double ratio = std::sqrt(mc.mse_filter / mc.mse_smoother);
  std::printf("%s: filter rms %.3f mm (theory %.3f), smoother rms %.3f mm (theory %.3f); ratio %.3f (theory %.3f)\n",
              name, std::sqrt(mc.mse_filter) * 1e3, std::sqrt(Pf) * 1e3, std::sqrt(mc.mse_smoother) * 1e3,
              std::sqrt(Ps) * 1e3, ratio, std::sqrt(Pf / Ps));
  // 20000 correlated samples per estimate: the mean squared errors are good to a few per cent.
  EXPECT_NEAR(mc.P_filter / Pf, 1.0, 0.01) << name << ": reported filter variance is not the Riccati one";
  EXPECT_NEAR(mc.P_smoother / Ps, 1.0, 0.01) << name << ": reported smoother variance is not the Riccati one";
  EXPECT_NEAR(mc.mse_filter / Pf, 1.0, 0.1) << name;
  EXPECT_NEAR(mc.mse_smoother / Ps, 1.0, 0.1) << name;
  EXPECT_NEAR(ratio, std::sqrt(Pf / Ps), 0.05 * std::sqrt(Pf / Ps)) << name;
  EXPECT_GT(std::sqrt(Pf / Ps), ratio_lo) << name;
  EXPECT_LT(std::sqrt(Pf / Ps), ratio_hi) << name;
  // One step's motion (what the mapper's odometry links carry), from the cross-covariances.
  std::printf("%s: step rms filter %.4f mm (reported %.4f, theory %.4f), smoother %.4f mm (reported %.4f, theory %.4f)\n",
              name, 1e3 * std::sqrt(mc.mse_step_filter), 1e3 * std::sqrt(mc.P_step_filter),
              1e3 * std::sqrt(th.P_step_filter), 1e3 * std::sqrt(mc.mse_step_smoother),
              1e3 * std::sqrt(mc.P_step_smoother), 1e3 * std::sqrt(th.P_step_smoother));
  EXPECT_NEAR(mc.P_step_filter / th.P_step_filter, 1.0, 0.01) << name;
  EXPECT_NEAR(mc.P_step_smoother / th.P_step_smoother, 1.0, 0.01) << name;
  EXPECT_NEAR(mc.mse_step_filter / th.P_step_filter, 1.0, 0.1) << name;
  EXPECT_NEAR(mc.mse_step_smoother / th.P_step_smoother, 1.0, 0.1) << name;
  // Without the cross-covariance, P_k-1 + P_k, the step would be far less certain than it is.
  EXPECT_LT(th.P_step_filter, 0.9 * 2 * Pf) << name;
}

}  // namespace

TEST(Smoother, RandomWalkPositionGainsSqrt2) { check("random-walk position", 1e-6, 1e-12, 1.35, 1.42); }

TEST(Smoother, RandomWalkVelocityGainsAbout2) { check("random-walk velocity", 1e-12, 1e-6, 1.8, 2.0); }

}  // namespace fusionmap::fusion
