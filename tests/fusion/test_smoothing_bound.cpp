// How close can any causal estimator come to a smoother on the paper's scenarios?
//
// The lower bound: the Riccati recursion of a Kalman filter, linearised along the true trajectory,
// for a model that is given more information than the real sensors give:
//   - state: base_link x, y, yaw and the gyro z bias;
//   - wheels as an input: the true speed, with only the simulator's random slip noise (the slip
//     coefficients, encoder quantisation and wheel calibration errors are taken as known);
//   - zero lateral speed, exactly;
//   - the gyro as an input: the simulator's white noise and bias random walk, with the bias known
//     from the 1 s rest to the accuracy that rest allows;
//   - every IPS emission: all four raw beacon ranges, with the simulator's range noise and no
//     misses, dropouts, outliers or latency.
// It leaves out the accelerometers, which our filter fuses: their heading information in turns
// and changes of speed is not in the bound. It is given the start heading to 1 degree. With a
// large heading prior (our reference config's 0.707 rad) the linearised recursion is no bound: it
// comes out above our filter (5.8-6.1 against 3.5-3.9 mm, measured 2026-12-18), because at rest
// the heading's uncertainty reaches the position through the IPS lever arm (35 mm RMS in the
// first second), while our filter's prior happens to be centred on the true start heading.
// So the target compares like with like: our filter given the bound's heading knowledge (a prior
// of 1 degree std, its mean drawn per seed from N(truth, 1 degree)). The reference config, which
// must learn the heading from the track, is reported beside it.
// For this linear-Gaussian model the filter's covariance is the least mean-square error any causal
// estimator reaches, and the RTS covariance the least any smoother reaches (for the nonlinear
// model it is the usual posterior Cramer-Rao approximation, Jacobians at the truth). Their ratio
// says how much of the smoother's gain is left for a better filter to win.
#include <gtest/gtest.h>

#include <algorithm>
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::fusion {

using namespace fusionmap::test;

namespace {

using Mat4 = Eigen::Matrix4d;
using Vec4 = Eigen::Vector4d;
enum : int { kX, kY, kYaw, kBias };
constexpr double kDegree = kPi / 180.0;

struct BoundOptions {
  double yaw_prior_std_rad = 0.707;   ///< Std of the initial heading, rad.
  double position_prior_std_m = 1.0;  ///< Std of the initial x and y, m.
};

struct Bound {
  double filter_rmse_m = 0;    ///< sqrt of the mean position variance at the 10 Hz output times.
  double smoother_rmse_m = 0;
  double filter_rmse_after_9s_m = 0;
  double smoother_rmse_after_9s_m = 0;
};

/// Riccati forward pass and RTS backward pass along the simulated truth; the errors are taken at
/// `output_times` (those of our filter's output).
Bound riccati_bound(const SimulationResult& sim, const Scenario& sc, const BoundOptions& o,
                    const std::vector<double>& output_times) {
  const auto& gt = sim.dataset.groundtruth;
  const auto& tw = sim.dataset.groundtruth_twist;
  const Calibration& cal = sim.dataset.calibration;
  const double dt = 1.0 / sc.groundtruth_rate_hz;
  const std::size_t n = gt.size();

  // Each IPS emission on the truth grid.
  std::vector<char> emits(n, 0);
  for (const IpsTruth& e : sim.ips_truth) {
    const auto k = static_cast<std::size_t>(std::lround(e.t_emit / dt));
    if (k < n) emits[k] = 1;
  }

  const double q_along_per_s = std::pow(sc.wheels.slip_noise, 2) / sc.wheels.rate_hz;  // times v^2
  const double q_yaw = std::pow(sc.imu.gyro_noise_density, 2) * dt;
  const double q_bias = std::pow(sc.imu.gyro_bias_rw, 2) * dt;
  const double r_range = std::pow(sc.ips.range_noise_m, 2);

  Mat4 P = Mat4::Zero();
  P(kX, kX) = P(kY, kY) = std::pow(o.position_prior_std_m, 2);
  P(kYaw, kYaw) = std::pow(o.yaw_prior_std_rad, 2);
  P(kBias, kBias) = std::pow(sc.imu.gyro_noise_density, 2) / 1.0;  // Averaged over the 1 s rest.

  std::vector<Mat4> P_filt(n), P_pred(n), F_of(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double yaw = yaw_from_quat(gt[k].q);
    if (k > 0) {
      const double v = tw[k - 1].vx, yaw_prev = yaw_from_quat(gt[k - 1].q);
      Mat4 F = Mat4::Identity();
      F(kX, kYaw) = -v * std::sin(yaw_prev) * dt;
      F(kY, kYaw) = v * std::cos(yaw_prev) * dt;
      F(kYaw, kBias) = -dt;
      Mat4 Q = Mat4::Zero();
      const Eigen::Vector2d dir(std::cos(yaw_prev), std::sin(yaw_prev));
      Q.topLeftCorner<2, 2>() = dir * dir.transpose() * (q_along_per_s * v * v * dt);
      Q(kYaw, kYaw) = q_yaw;
      Q(kBias, kBias) = q_bias;
      F_of[k] = F;
      P = F * P * F.transpose() + Q;
    }
    P_pred[k] = P;
    if (emits[k]) {
      const Eigen::Vector3d lever = cal.p_hedge_in_base;
      const Eigen::Vector2d lever_xy = rotate2(yaw, lever.head<2>());
      const Eigen::Vector2d dlever_dyaw(-lever_xy.y(), lever_xy.x());
      const Eigen::Vector3d hedge(gt[k].p.x() + lever_xy.x(), gt[k].p.y() + lever_xy.y(), gt[k].p.z() + lever.z());
      for (const Beacon& b : cal.beacons) {
        const Eigen::Vector3d u = (hedge - b.p_in_map).normalized();
        Eigen::RowVector4d H;
        H << u.x(), u.y(), u.head<2>().dot(dlever_dyaw), 0.0;
        const double s = (H * P * H.transpose())(0, 0) + r_range;
        const Vec4 K = P * H.transpose() / s;
        P = P - K * s * K.transpose();
        P = 0.5 * (P + P.transpose());
      }
    }
    P_filt[k] = P;
  }

  std::vector<Mat4> P_s(n);
  P_s[n - 1] = P_filt[n - 1];
  for (std::size_t k = n - 1; k-- > 0;) {
    const Mat4 C = P_filt[k] * F_of[k + 1].transpose() * P_pred[k + 1].ldlt().solve(Mat4::Identity());
    P_s[k] = P_filt[k] + C * (P_s[k + 1] - P_pred[k + 1]) * C.transpose();
  }

  Bound b;
  double sf = 0, ss = 0, sf9 = 0, ss9 = 0;
  int m = 0, m9 = 0;
  for (const double t : output_times) {
    const auto k = std::min(n - 1, static_cast<std::size_t>(std::lround(t / dt)));
    const double pf = P_filt[k](kX, kX) + P_filt[k](kY, kY), ps = P_s[k](kX, kX) + P_s[k](kY, kY);
    sf += pf;
    ss += ps;
    ++m;
    if (t >= 9.0) {
      sf9 += pf;
      ss9 += ps;
      ++m9;
    }
  }
  b.filter_rmse_m = std::sqrt(sf / m);
  b.smoother_rmse_m = std::sqrt(ss / m);
  b.filter_rmse_after_9s_m = std::sqrt(sf9 / m9);
  b.smoother_rmse_after_9s_m = std::sqrt(ss9 / m9);
  return b;
}

}  // namespace

namespace {

/// Our filter's and smoother's RMSE ATE over seeds 1..n on the scenario, in m.
struct Ours {
  double filter = 0, smoother = 0;
};

/// `known_heading`: start one filter with the heading known to 1 degree, as the bound is: the
/// prior's mean drawn from N(truth, 1 degree) per seed, its std 1 degree. Otherwise the
/// reference config (4 heading hypotheses, 0.707 rad each).
Ours run_ours(const Scenario& sc, int seeds, bool known_heading, std::vector<double>* output_times,
              SimulationResult* first_sim) {
  Ours o;
  for (int seed = 1; seed <= seeds; ++seed) {
    RunOptions ro;
    ro.smooth = true;
    FusionConfig cfg = default_fusion_config();
    // This scenario stamps the true sample instants (no host delays): the wheel stamps'
    // de-jitter, made for arrival stamps, would only blur them (measured: 2-3 % more error).
    cfg.wheels.dejitter_stamps = false;
    if (known_heading) {
      cfg.finalize();
      cfg.heading_hypotheses = 1;
      Rng rng(static_cast<uint64_t>(seed), "heading_prior");
      cfg.initial_state[PlanarState::kYaw] = true_start_yaw(sc, seed) + kDegree * rng.normal();
      cfg.initial_estimate_covariance[PlanarState::kYaw] = kDegree * kDegree;
    }
    const FusedResult r = simulate_and_fuse(sc, seed, cfg, ro);
    const AteResult smoothed = ate_of(r.sim.dataset.groundtruth, to_trajectory(r.run.smoothed));
    o.filter += std::pow(r.ate.translation_m.rmse, 2) / seeds;
    o.smoother += std::pow(smoothed.translation_m.rmse, 2) / seeds;
    if (seed == 1 && output_times != nullptr) {
      for (const FusedSample& f : r.run.filtered) output_times->push_back(f.t);
      *first_sim = r.sim;
    }
  }
  o.filter = std::sqrt(o.filter);
  o.smoother = std::sqrt(o.smoother);
  return o;
}

}  // namespace

// On every paper speed setting the bound's filter RMSE is more than twice its smoother's, even with
// the initial heading known to 1 degree. The error has memory (heading and gyro bias are integrated),
// and the filter sees only the fixes before each instant, the smoother those on both sides. So a
// filter within 1.5x of a smoother that uses the same information is out of reach. The target that
// replaced it: our filter within 1.6x of the optimal filter, given what the bound is given. Our
// filter and smoother must not beat the bound; if one did, the bound or its noise levels would be
// wrong.
TEST(SmoothingBound, OptimalFilterIsMoreThanTwiceTheOptimalSmootherOnThePaperScenarios) {
  constexpr int kSeeds = 5;
  BoundOptions o;
  o.yaw_prior_std_rad = kDegree;  // The heading known from the start.
  for (const char* name : {"paper_v015_w039", "paper_v015_w078", "paper_v030_w039", "paper_v030_w078"}) {
    // The bound knows none of the systematic errors (IPS scale and survey, host delays, IMU
    // scale): compare on the scenario without them, so that the ratio measures the filter's use
    // of the information, not biases no estimator of these sensors can see.
    const Scenario sc = without_systematic_errors(builtin(name));
    std::vector<double> times;
    SimulationResult sim;
    const Ours known = run_ours(sc, kSeeds, true, &times, &sim);
    const Ours reference = run_ours(sc, kSeeds, false, nullptr, nullptr);
    const Bound bound = riccati_bound(sim, sc, o, times);  // The truth and the noise levels only.
    std::printf("%-16s bound: filter %.2f / smoother %.2f mm RMSE, ratio %.2f (after 9 s: %.2f / %.2f mm, %.2f)\n",
                name, bound.filter_rmse_m * 1e3, bound.smoother_rmse_m * 1e3,
                bound.filter_rmse_m / bound.smoother_rmse_m, bound.filter_rmse_after_9s_m * 1e3,
                bound.smoother_rmse_after_9s_m * 1e3, bound.filter_rmse_after_9s_m / bound.smoother_rmse_after_9s_m);
    std::printf("%-16s ours, heading known to 1 deg: filter %.2f / smoother %.2f mm, ratio %.2f; "
                "ours / best filter %.2f (target <= 1.6)\n",
                name, known.filter * 1e3, known.smoother * 1e3, known.filter / known.smoother,
                known.filter / bound.filter_rmse_m);
    std::printf("%-16s ours, reference config (heading learnt): filter %.2f / smoother %.2f mm; "
                "ours / best filter %.2f\n",
                name, reference.filter * 1e3, reference.smoother * 1e3, reference.filter / bound.filter_rmse_m);
    // Measured 2026-12-18 with the defaults: 1.47-1.56 over these 5 seeds, 1.46-1.57 over 20 (with
    // the accelerometer's yaw-acceleration term on: 1.46-1.51 and 1.45-1.50).
    EXPECT_LE(known.filter / bound.filter_rmse_m, 1.6) << name;
    // The reference config pays for learning the heading in the first seconds: measured 1.57-1.65
    // (5 seeds) and 1.67-1.77 (20 seeds). This guards that level.
    EXPECT_LE(reference.filter / bound.filter_rmse_m, 1.8) << name;
    EXPECT_GE(known.filter, bound.filter_rmse_m) << name;
    EXPECT_GE(known.smoother, bound.smoother_rmse_m) << name;
    EXPECT_GT(bound.filter_rmse_m / bound.smoother_rmse_m, 2.0) << name;
    EXPECT_GT(bound.filter_rmse_after_9s_m / bound.smoother_rmse_after_9s_m, 1.5) << name;
  }
}

}  // namespace fusionmap::fusion
