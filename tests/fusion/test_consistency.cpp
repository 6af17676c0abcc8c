// Monte-Carlo consistency over 50 seeded runs (Bar-Shalom; as OpenVINS and GTSAM test):
//  - NEES of the pose (x, y, yaw) at every output epoch, averaged over the runs, must lie inside
//    the two-sided 95 % chi-square interval for 50 x 3 degrees of freedom at most epochs, and the
//    time-averaged value inside the interval;
//  - NIS of each sensor likewise, over the k-th measurement of each run.
// The runs use matched models: the simulated sensor errors are white with the covariances the
// filter is told (no multipath, slip or wheel calibration errors; IMU at the base_link origin so
// the unmodelled lever-arm accelerations vanish; IPS in tight-coupling mode, whose range noise is
// exactly the configured one). A filter that is inconsistent on its own model is wrong; on
// mismatched models the NEES is reported by the `ReportsDefaultScenarioNees` test.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "fusion_test_util.hpp"

namespace fusionmap::fusion {

using namespace fusionmap::test;

namespace {

constexpr int kConsistencyRuns = 50;

/// Two-sided 95 % interval of chi-square(dof) / runs, by the Wilson-Hilferty approximation.
std::pair<double, double> chi2_bounds(double dof, double runs) {
  auto quantile = [dof](double z) {
    const double a = 2.0 / (9.0 * dof);
    return dof * std::pow(1.0 - a + z * std::sqrt(a), 3);
  };
  return {quantile(-1.959964) / runs, quantile(1.959964) / runs};
}

Scenario matched(const std::string& name, uint64_t seed) {
  Scenario sc = without_systematic_errors(builtin(name));
  // Each run drives its own trajectory: random start pose and first rest, so that the turns (whose
  // angular accelerations the constant-rate model leaves to the process noise) fall at different
  // epochs in different runs, as a Monte-Carlo over trajectories needs.
  Rng rng(seed, "trajectory");
  sc.start += Eigen::Vector3d(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3));
  if (!sc.path.empty() && sc.path[0].type == PathSegment::Type::kWait && sc.path.size() > 1) {
    sc.path[0].duration_s = rng.uniform(0.5, 1.5);
  }
  sc.ips.outlier_prob = 0.0;
  sc.ips.temperature_offset_c = 0.0;
  sc.wheels.left_radius_scale = sc.wheels.right_radius_scale = sc.wheels.wheelbase_scale = 1.0;
  sc.wheels.slip_per_mps2 = sc.wheels.slip_per_radps = 0.0;
  sc.wheels.slip_noise = 0.0;
  sc.robot.T_base_imu.translation().setZero();
  return sc;
}

FusionConfig matched_config(const Scenario& sc, uint64_t seed) {
  FusionConfig c = default_fusion_config();
  // The initial yaw error is drawn from the initial covariance, as the NEES test assumes.
  Rng rng(seed, "initial_state");
  const double yaw_sigma = 0.05;
  c.initial_state.assign(PlanarState::kDim, 0.0);
  c.initial_state[PlanarState::kYaw] = sc.start.z() + rng.normal(0.0, yaw_sigma);
  c.finalize();
  c.initial_estimate_covariance[PlanarState::kYaw] = yaw_sigma * yaw_sigma;
  c.heading_hypotheses = 1;  // The NEES test needs the one prior the initial error was drawn from.
  // The matched simulation stamps the true sample instants; the wheel stamps' de-jitter, made for
  // arrival stamps, would blur them into speed errors the configured noise does not cover.
  c.wheels.dejitter_stamps = false;
  // Process noise for the matched model: the true motion is smooth, so far less than the default
  // (which also covers slip, wheel calibration errors and lever-arm accelerations).
  c.process_noise_covariance = {1e-6, 1e-6, 1e-7, 1e-4, 1e-6, 0.002, 0.01, 0.01, 1e-9, 0.0};
  c.estimate_wheel_slip = false;  // The matched simulation has no slip.
  // The wheels give vx only: a differential drive's lateral speed is exactly zero here, and a
  // noiseless pseudo-measurement has no meaningful NIS.
  c.wheels.config.fill(false);
  c.wheels.config[kRlVx] = true;
  c.ips.mode = "ranges";
  c.ips.range_noise_m = sc.ips.range_noise_m;
  c.imu.gyro_noise_radps = sc.imu.gyro_noise_density * std::sqrt(sc.imu.gyro_rate_hz);
  c.imu.accel_noise_mps2 = sc.imu.accel_noise_density * std::sqrt(sc.imu.accel_rate_hz);
  // Encoder quantisation: one tick per 20 ms interval per wheel, uniform, on (left + right) / 2.
  const double tick_m = 2 * kPi * sc.robot.wheel_radius_m / sc.robot.ticks_per_rev;
  // The speed is the mean of the wheels' tick differences: var = (2/12 + 2/12) / 4 ticks^2 per interval.
  c.wheels.vx_noise_mps = tick_m / std::sqrt(12.0) * sc.wheels.rate_hz;
  c.finalize();
  return c;
}

struct Consistency {
  std::vector<double> nees;  ///< Per epoch, averaged over runs.
  std::vector<std::vector<double>> nis;  ///< Per sensor, per measurement index, averaged over runs.
  std::vector<int> nis_dim;
  // With smoothing: the smoothed pose NEES per epoch, and over all runs and epochs the mean
  // position error and mean model position std, sqrt(P_xx + P_yy), of the filter and smoother.
  std::vector<double> nees_smoothed;
  // With smoothing: the NEES of each output's motion since the previous output (x, y, yaw of
  // between(previous, this)) under its relative-motion covariance, filtered and smoothed.
  std::vector<double> nees_relative, nees_relative_smoothed;
  double error_filter = 0, error_smoother = 0, std_filter = 0, std_smoother = 0;
};

/// Pose (x, y, yaw) error of a fused sample against the ground truth at its time (100 Hz).
Eigen::Vector3d pose_error(const FusedSample& s, const Trajectory& gt) {
  const StampedPose& g = gt[std::min<std::size_t>(std::lround(s.t * 100.0), gt.size() - 1)];
  return {s.x[0] - g.p.x(), s.x[1] - g.p.y(), wrap_angle(s.x[2] - yaw_from_quat(g.q))};
}
double pose_nees(const FusedSample& s, const Eigen::Vector3d& e) {
  const Eigen::Matrix3d P = s.P.topLeftCorner<3, 3>();
  return e.dot(P.ldlt().solve(e));
}

/// NEES of sample b's motion since sample a, against the ground truth's, under b.rel_cov.
double relative_nees(const FusedSample& a, const FusedSample& b, const Trajectory& gt) {
  const auto pose_of = [&](double t) {
    const StampedPose& g = gt[std::min<std::size_t>(std::lround(t * 100.0), gt.size() - 1)];
    return Eigen::Vector3d(g.p.x(), g.p.y(), yaw_from_quat(g.q));
  };
  const auto between = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    const double c = std::cos(p.z()), s = std::sin(p.z());
    const Eigen::Vector2d d = q.head<2>() - p.head<2>();
    return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), wrap_angle(q.z() - p.z()));
  };
  Eigen::Vector3d e = between(a.x.head<3>(), b.x.head<3>()) - between(pose_of(a.t), pose_of(b.t));
  e.z() = wrap_angle(e.z());
  return e.dot(b.rel_cov.ldlt().solve(e));
}

Consistency monte_carlo(const std::string& scenario, bool matched_models, bool smooth = false) {
  Consistency c;
  c.nis.resize(kSensorCount);
  c.nis_dim.assign(kSensorCount, 0);
  for (int run = 0; run < kConsistencyRuns; ++run) {
    const Scenario sc = matched_models ? matched(scenario, 1000 + run) : builtin(scenario);
    const FusionConfig cfg = matched_models ? matched_config(sc, 1000 + run) : [] {
      FusionConfig f = default_fusion_config();
      f.finalize();
      return f;
    }();
    RunOptions ro;
    ro.keep_decisions = true;
    ro.smooth = smooth;
    ro.relative_motion = smooth;
    const FusedResult r = simulate_and_fuse(sc, 1000 + run, cfg, ro);
    // On the default simulation the start heading is unknown (up to 180 degrees off), and the
    // first seconds' errors reach about 0.12 m while it is acquired.
    EXPECT_LT(r.ate.translation_m.max, matched_models ? 0.1 : 0.25) << "run " << run << " diverged";
    const Trajectory& gt = r.sim.dataset.groundtruth;
    const std::size_t epochs = r.run.filtered.size();
    if (c.nees.empty()) c.nees.assign(epochs, 0.0);
    if (smooth && c.nees_smoothed.empty()) {
      c.nees_smoothed.assign(epochs, 0.0);
      c.nees_relative.assign(epochs, 0.0);
      c.nees_relative_smoothed.assign(epochs, 0.0);
    }
    for (std::size_t k = 0; k < epochs && k < c.nees.size(); ++k) {
      const FusedSample& f = r.run.filtered[k];
      const Eigen::Vector3d e = pose_error(f, gt);
      c.nees[k] += pose_nees(f, e) / kConsistencyRuns;
      if (!smooth) continue;
      const FusedSample& sm = r.run.smoothed[k];
      const Eigen::Vector3d es = pose_error(sm, gt);
      c.nees_smoothed[k] += pose_nees(sm, es) / kConsistencyRuns;
      if (k > 0) {
        c.nees_relative[k] += relative_nees(r.run.filtered[k - 1], f, gt) / kConsistencyRuns;
        c.nees_relative_smoothed[k] += relative_nees(r.run.smoothed[k - 1], sm, gt) / kConsistencyRuns;
      }
      const double n = static_cast<double>(kConsistencyRuns * c.nees.size());
      c.error_filter += e.head<2>().norm() / n;
      c.error_smoother += es.head<2>().norm() / n;
      c.std_filter += std::sqrt(f.P(0, 0) + f.P(1, 1)) / n;
      c.std_smoother += std::sqrt(sm.P(0, 0) + sm.P(1, 1)) / n;
    }
    for (int sensor = 0; sensor < kSensorCount; ++sensor) {
      const auto& d = r.run.decisions[sensor];
      if (c.nis[sensor].empty()) c.nis[sensor].assign(d.size(), 0.0);
      for (std::size_t k = 0; k < d.size() && k < c.nis[sensor].size(); ++k) {
        c.nis[sensor][k] += d[k].nis / kConsistencyRuns;
        if (d[k].dim > 0) c.nis_dim[sensor] = d[k].dim;
      }
    }
  }
  return c;
}

/// Fraction of values inside [lo, hi], skipping the first `skip` (initial transient).
double fraction_inside(const std::vector<double>& v, double lo, double hi, std::size_t skip) {
  int in = 0, n = 0;
  for (std::size_t i = skip; i < v.size(); ++i, ++n) in += v[i] >= lo && v[i] <= hi;
  return n ? static_cast<double>(in) / n : 0.0;
}
double mean_of(const std::vector<double>& v, std::size_t skip) {
  double s = 0;
  for (std::size_t i = skip; i < v.size(); ++i) s += v[i];
  return s / static_cast<double>(v.size() - skip);
}

}  // namespace

TEST(Consistency, PoseNeesAndSensorNisOnMatchedModels) {
  for (const char* name : {"paper_v030_w078", "stationary"}) {
    const Consistency c = monte_carlo(name, true);
    const auto [lo, hi] = chi2_bounds(3.0 * kConsistencyRuns, kConsistencyRuns);
    const std::size_t skip = 20;  // 2 s of initial convergence.
    const double inside = fraction_inside(c.nees, lo, hi, skip);
    const double mean = mean_of(c.nees, skip);
    std::printf("%s: pose NEES mean %.2f (95%% band for one epoch [%.2f, %.2f]), %.0f %% of epochs inside\n", name,
                mean, lo, hi, 100 * inside);
    // At rest the share is lower and moves with the noise realisation: 86 % and 76 % on the
    // simulator's streams before and after 2026-12-15 (the IMU draws its scale errors first now,
    // which shifts every later number), with the mean NEES inside the band in both.
    EXPECT_GE(inside, std::string(name) == "stationary" ? 0.70 : 0.80) << name;
    EXPECT_GT(mean, lo) << name;
    EXPECT_LT(mean, hi) << name;
    for (int s = 0; s < kSensorCount; ++s) {
      if (c.nis[s].empty()) continue;
      const auto [nlo, nhi] = chi2_bounds(c.nis_dim[s] * kConsistencyRuns, kConsistencyRuns);
      const double nin = fraction_inside(c.nis[s], nlo, nhi, c.nis[s].size() / 30);
      const double nmean = mean_of(c.nis[s], c.nis[s].size() / 30);
      std::printf("  NIS %-9s dim %d mean %.2f band [%.2f, %.2f], %.0f %% inside\n", kPlanarSensorNames[s].c_str(),
                  c.nis_dim[s], nmean, nlo, nhi, 100 * nin);
      // Mean NIS per degree of freedom near 1 for every sensor that sees motion.
      if (std::string(name) != "stationary" || s == kSensorIps) {
        EXPECT_GT(nmean / c.nis_dim[s], 0.6) << name << " " << kPlanarSensorNames[s];
        EXPECT_LT(nmean / c.nis_dim[s], 1.25) << name << " " << kPlanarSensorNames[s];
      }
      // Epoch-wise chi-square bands. IPS ranges and the accelerometer are white Gaussian here and
      // must sit in the band at >= 80 % of epochs. Two sensors cannot, and are held to 50 %:
      //  - gyro: the constant-yaw-rate model leaves the angular acceleration of each turn (about
      //    30 % of the time) to the process noise, so NIS rises at turns and falls on straights;
      //  - wheels: encoder quantisation is not Gaussian (zero at rest, f(1-f) ticks^2 otherwise).
      const bool gaussian = s == kSensorIps || s == kSensorAccel;
      if (std::string(name) != "stationary" || s == kSensorIps) {
        EXPECT_GE(nin, gaussian ? 0.80 : 0.50) << name << " " << kPlanarSensorNames[s];
      }
    }
  }
}

// The RTS smoother on matched runs (the filter's NEES test above has no smoother; test_smoother.cpp
// checks it on linear models only). Its pose NEES mean must sit in the chi-square band, and it must
// beat the filter by far. Epoch by epoch it is held to 50 %, not the filter's 80 %: measured, 63 %
// of epochs inside, with the mean (2.58) in the lower half of the band. By 5 s windows it is inside
// the band at every epoch of the first 25 s, and below it (conservative) at 8-100 % of the epochs
// after that, while the filter's NEES stays at 2.6-3.3 throughout. Split into parts: the position
// part is conservative throughout (0.62-0.90 per dof; the position process noise covers a random
// walk the simulated truth does not have), the yaw part overconfident in the first 20 s (1.39-1.60;
// the RTS pass linearises at the filter's early yaw estimates); docs/fusion.md has the figures.
// The ratio of the covariances' position stds, next to the measured error ratio, is printed.
TEST(Consistency, SmootherConsistentOnMatchedModels) {
  const Consistency c = monte_carlo("paper_v030_w078", true, true);
  const auto [lo, hi] = chi2_bounds(3.0 * kConsistencyRuns, kConsistencyRuns);
  const std::size_t skip = 20;
  const double inside = fraction_inside(c.nees_smoothed, lo, hi, skip);
  const double mean = mean_of(c.nees_smoothed, skip);
  std::printf("smoothed pose NEES mean %.2f (band [%.2f, %.2f]), %.0f %% of epochs inside\n", mean, lo, hi, 100 * inside);
  std::printf("mean position error: filter %.2f mm, smoother %.2f mm, ratio %.2f; mean position std: filter %.2f mm, "
              "smoother %.2f mm, ratio %.2f\n",
              1e3 * c.error_filter, 1e3 * c.error_smoother, c.error_filter / c.error_smoother, 1e3 * c.std_filter,
              1e3 * c.std_smoother, c.std_filter / c.std_smoother);
  EXPECT_GE(inside, 0.50);
  EXPECT_GT(mean, lo);
  EXPECT_LT(mean, hi);
  EXPECT_LT(c.error_smoother, c.error_filter / 1.5);
  // The motion between neighbouring outputs (0.1 s), what the mapper's odometry links carry:
  // its NEES under the covariance from the filter's cross-covariance and the smoother's lag-one.
  // On linear models both are exact (test_smoother.cpp, to 0.2 %). Measured here: filtered 3.11,
  // inside the band (its step is mostly the corrections the fixes make, which the model has
  // right); smoothed 1.07, conservative, because over a step the smoother's error is mostly the
  // model's position and yaw random walk (1e-6 m^2/s: 0.32 mm per step), which the simulated truth
  // does not have (with that random walk at 1e-10 it is 2.17). Neither may be overconfident.
  const double rel_f = mean_of(c.nees_relative, skip), rel_s = mean_of(c.nees_relative_smoothed, skip);
  std::printf("relative-motion NEES mean: filtered %.2f (%.0f %% of epochs inside), smoothed %.2f (%.0f %%); band [%.2f, %.2f]\n",
              rel_f, 100 * fraction_inside(c.nees_relative, lo, hi, skip), rel_s,
              100 * fraction_inside(c.nees_relative_smoothed, lo, hi, skip), lo, hi);
  EXPECT_GT(rel_f, lo);
  EXPECT_LT(rel_f, hi);
  EXPECT_GT(rel_s, 0.75) << "smoothed: more than 4x conservative";
  EXPECT_LT(rel_s, hi) << "smoothed: overconfident";
}

// On the default simulation the filter is overconfident, and says how much: its IPS noise is the
// fixes' random error, while the fixes also share a systematic one (the 2 deg C temperature
// offset and the 1 cm beacon survey error, some 1-2 cm), which no white noise describes.
// Measured: NEES mean 12.6 against the band's 3.72 (2.8 before the systematic errors).
TEST(Consistency, ReportsDefaultScenarioNees) {
  const Consistency c = monte_carlo("paper_v030_w078", false);
  const auto [lo, hi] = chi2_bounds(3.0 * kConsistencyRuns, kConsistencyRuns);
  std::printf("default scenario and config: pose NEES mean %.2f, %.0f %% of epochs in [%.2f, %.2f]\n", mean_of(c.nees, 20),
              100 * fraction_inside(c.nees, lo, hi, 20), lo, hi);
  EXPECT_LT(mean_of(c.nees, 20), 19.0) << "more overconfident than measured (12.6)";
}

// At rest, IPS fixes pin the mobile beacon, not base_link: with the beacon 5 cm off base_link,
// every yaw fits them with some base position. So 60 s at rest must leave yaw at its prior.
// (When x, y were initialised from the fixes without their lever-arm correlation with yaw, the
// fixes "observed" yaw against that prior: its std fell from 0.71 to 0.35 rad at rest.)
TEST(Consistency, YawStaysAtItsPriorAtRest) {
  const FusedResult r = simulate_and_fuse(builtin("stationary"), 1);
  FusionConfig cfg = default_fusion_config();
  cfg.finalize();  // Fills the state-length defaults.
  const double prior_std = std::sqrt(cfg.initial_estimate_covariance[PlanarState::kYaw]);
  const FusedSample& last = r.run.filtered.back();
  ASSERT_GT(last.t, 55.0);
  const double yaw_std = std::sqrt(last.P(PlanarState::kYaw, PlanarState::kYaw));
  // Not exactly: x and y random-walk (their process noise), which loosens the lever-arm correlation
  // a little, and the fixes then say a little about yaw. Measured 2.4-3.4 % below the prior.
  std::printf("yaw std after 60 s at rest %.4f rad (prior %.4f)\n", yaw_std, prior_std);
  EXPECT_NEAR(yaw_std, prior_std, 0.05 * prior_std);
  EXPECT_NEAR(last.x[PlanarState::kYaw], cfg.initial_state[PlanarState::kYaw], 0.05);
}

}  // namespace fusionmap::fusion
