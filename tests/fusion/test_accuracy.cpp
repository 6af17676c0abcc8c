// Accuracy of the fused estimate against ground truth on the simulated paper scenarios.
// Every guard sits at about 1.5x the figure the test itself prints (same seeds and durations as
// CI), so that a 50 % regression fails; the paper's targets, where looser, are said beside them.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "fusion_test_util.hpp"

namespace fusionmap::fusion {

using namespace fusionmap::test;

namespace {
constexpr int kAccuracySeeds = 5;
}

// Paper Sec. III-A: error std at rest over 60 s <= 5 mm on each axis. Measured 1.3-4.3 mm on the
// default simulation (1.4-2.5 mm before its systematic errors and host delays): the paper's
// target is the tighter guard here.
TEST(Accuracy, ErrorStdAtRestBelow5mm) {
  for (int seed = 1; seed <= kAccuracySeeds; ++seed) {
    const FusedResult r = simulate_and_fuse(builtin("stationary"), seed);
    Eigen::Vector2d s = Eigen::Vector2d::Zero(), s2 = Eigen::Vector2d::Zero();
    for (const auto& e : r.ate.error_vectors_m) {
      s += e.head<2>();
      s2 += e.head<2>().cwiseProduct(e.head<2>());
    }
    const double n = static_cast<double>(r.ate.error_vectors_m.size());
    const Eigen::Vector2d std = (s2 / n - (s / n).cwiseProduct(s / n)).cwiseSqrt();
    std::printf("stationary seed %d: error std x %.2f mm, y %.2f mm, ATE %.2f mm\n", seed, std.x() * 1e3,
                std.y() * 1e3, r.ate.translation_m.mean * 1e3);
    EXPECT_LE(std.x(), 0.005);
    EXPECT_LE(std.y(), 0.005);
  }
}

namespace {
struct PaperFigures {
  double fused = 0, raw = 0, smooth = 0;  ///< Mean Euclidean ATE, m, averaged over the seeds.
  double yaw_rmse_deg = 0, yaw_max_deg = 0, t_heading_s = 0;  ///< Averaged; t_heading: yaw std < 2 deg.
  int never_acquired = 0;
  int unhealthy = 0;  ///< Runs with a health failure (fusion/health.hpp): none on these scenarios.
};

/// The paper table's figures for one scenario over kAccuracySeeds seeds, printed.
PaperFigures paper_figures(const char* label, const Scenario& sc) {
  PaperFigures f;
  for (int seed = 1; seed <= kAccuracySeeds; ++seed) {
    RunOptions ro;
    ro.smooth = true;
    const FusedResult r = simulate_and_fuse(sc, seed, default_fusion_config(), ro);
    const Trajectory& gt = r.sim.dataset.groundtruth;
    f.fused += r.ate.translation_m.mean / kAccuracySeeds;
    f.raw += ate_of(gt, raw_ips_trajectory(r.sim)).translation_m.mean / kAccuracySeeds;
    f.smooth += ate_of(gt, to_trajectory(r.run.smoothed)).translation_m.mean / kAccuracySeeds;
    const HeadingFigures h = heading_figures(r);
    f.yaw_rmse_deg += h.yaw_rmse_deg / kAccuracySeeds;
    f.yaw_max_deg = std::max(f.yaw_max_deg, h.yaw_max_deg);
    f.t_heading_s += h.t_std_below_2deg / kAccuracySeeds;
    f.never_acquired += h.t_std_below_2deg < 0;
    f.unhealthy += !r.run.health.ok();
  }
  std::printf("%-28s fused ATE %.2f mm | raw IPS %.2f mm (%.1fx) | smoother %.2f mm (%.2f) | yaw rmse %.2f deg, "
              "max %.1f deg, std < 2 deg after %.1f s\n",
              label, f.fused * 1e3, f.raw * 1e3, f.raw / f.fused, f.smooth * 1e3, f.fused / f.smooth, f.yaw_rmse_deg,
              f.yaw_max_deg, f.t_heading_s);
  return f;
}
}  // namespace

// All four paper speed settings on the default simulation: fused ATE (mean Euclidean, no
// alignment), raw IPS ATE, smoother ATE, and the heading's acquisition from an unknown start.
// The goals (<= 1 cm, >= 3x better than raw IPS) do not hold here: the IPS's systematic errors
// (a 2 deg C temperature offset, 1 cm beacon survey error) bias every fix alike, and nothing in
// these sensors can see an absolute bias. PaperSpeedSettingsWithoutSystematicErrors shows the
// goals hold once those are gone. These guards sit at 1.5x of what is measured.
TEST(Accuracy, PaperSpeedSettings) {
  for (const char* name : {"paper_v015_w039", "paper_v015_w078", "paper_v030_w039", "paper_v030_w078"}) {
    const PaperFigures f = paper_figures(name, builtin(name));
    // Measured: fused 15.5-19.0 mm, raw / fused 1.5-1.6, filter / smoother 1.09-1.11, yaw rmse
    // 9.7-10.1 deg (most of it the first seconds, from start headings up to 180 degrees off),
    // yaw std below 2 degrees after 6.1-7.4 s.
    EXPECT_LE(f.fused, 0.0285) << name;
    EXPECT_GE(f.raw / f.fused, 1.03) << name;
    EXPECT_LE(f.fused / f.smooth, 1.67) << name;
    EXPECT_LE(f.yaw_rmse_deg, 15.2) << name;
    EXPECT_LE(f.t_heading_s, 11.1) << name;
    EXPECT_EQ(f.never_acquired, 0) << name;
    EXPECT_EQ(f.unhealthy, 0) << name;
  }
}

// The same without the imperfections no filter of these sensors can remove (IPS systematic
// errors, unreported host delays, IMU scale errors, the unknown start heading): the goals hold.
TEST(Accuracy, PaperSpeedSettingsWithoutSystematicErrors) {
  for (const char* name : {"paper_v015_w039", "paper_v015_w078", "paper_v030_w039", "paper_v030_w078"}) {
    const PaperFigures f = paper_figures((std::string(name) + " (no systematic)").c_str(),
                                         without_systematic_errors(builtin(name)));
    EXPECT_LE(f.fused, 0.01) << name << ": the goal";
    EXPECT_GE(f.raw / f.fused, 3.0) << name << ": the goal";
    // Measured: fused 2.85-3.24 mm, raw / fused 5.9-6.7.
    EXPECT_LE(f.fused, 0.0049) << name;
    EXPECT_GE(f.raw / f.fused, 3.9) << name;
  }
}

namespace {
/// Only the IPS's static systematic errors: no range noise, multipath, misses, dropouts or host delay.
Scenario systematic_only(Scenario sc) {
  sc.ips.range_noise_m = 0.0;
  sc.ips.outlier_prob = sc.ips.beacon_miss_prob = sc.ips.dropout_prob = 0.0;
  sc.ips.host_delay_mean_s = sc.ips.host_delay_std_s = sc.ips.host_delay_min_s = sc.ips.host_delay_max_s = 0.0;
  return sc;
}

/// Mean raw-IPS ATE over the seeds.
double raw_ips_ate(const Scenario& sc) {
  double ate = 0.0;
  for (int seed = 1; seed <= kAccuracySeeds; ++seed) {
    const SimulationResult sim = simulate(sc, seed);
    ate += ate_of(sim.dataset.groundtruth, raw_ips_trajectory(sim)).translation_m.mean / kAccuracySeeds;
  }
  return ate;
}
}  // namespace

// Why the goals miss on the calibrated default, proved rather than asserted: a noise-free IPS that
// has only the default's static errors (ranges 0.34 % long from a 2 deg C temperature offset, the
// beacon map surveyed with 1 cm std) is already off by more than 1 cm on average. Those errors are
// the same for every fix, so averaging cannot remove them, and the wheels and IMU measure only
// motion, never an absolute offset: a filter that takes the beacon map and the speed of sound as
// given cannot get below this floor. The fused estimate sits just above it.
TEST(Accuracy, IpsSystematicErrorsSetAFloorAboveTheGoal) {
  const Scenario sc = builtin("paper_v030_w078");
  Scenario temperature = systematic_only(sc), survey = systematic_only(sc);
  temperature.ips.beacon_survey_std_m = 0.0;
  survey.ips.temperature_offset_c = 0.0;
  const double floor = raw_ips_ate(systematic_only(sc)), floor_t = raw_ips_ate(temperature), floor_s = raw_ips_ate(survey);
  double fused = 0.0;
  for (int seed = 1; seed <= kAccuracySeeds; ++seed) fused += simulate_and_fuse(sc, seed).ate.translation_m.mean / kAccuracySeeds;
  const double raw = raw_ips_ate(sc);
  std::printf("noise-free IPS with the default's static errors: ATE %.2f mm (temperature alone %.2f, survey alone %.2f); "
              "fused %.2f mm, raw IPS %.2f mm\n",
              floor * 1e3, floor_t * 1e3, floor_s * 1e3, fused * 1e3, raw * 1e3);
  EXPECT_GT(floor, 0.01) << "the <= 1 cm goal is below the floor";
  EXPECT_GT(fused, 0.9 * floor);
  EXPECT_LT(raw / floor, 3.0) << "the 3x goal is out of reach too";
}

// Injected multipath jumps of 0.3 m or more are rejected at least 99 % of the time. Only fixes
// the filter decided on count: those before the initialisation never reach it (their decision
// slot stays empty, dim 0), and taking them for rejections would flatter the rate.
TEST(Accuracy, MultipathJumpsRejected) {
  int big = 0, rejected = 0, undecided = 0;
  for (int seed = 1; seed <= 10; ++seed) {
    Scenario sc = builtin("paper_v030_w078");
    sc.ips.outlier_prob = 0.10;
    RunOptions ro;
    ro.keep_decisions = true;
    const FusedResult r = simulate_and_fuse(sc, seed, default_fusion_config(), ro);
    const auto& dec = r.run.decisions[kSensorIps];
    uint64_t seq = 0;
    for (std::size_t i = 0; i < r.sim.dataset.ips.size(); ++i) {
      const IpsFix& f = r.sim.dataset.ips[i];
      if (!f.valid()) continue;
      const double jump = (f.p_hedge_in_map - r.sim.ips_truth[i].p_hedge_in_map).head<2>().norm();
      if (r.sim.ips_truth[i].outlier_m > 0 && jump >= 0.3) {
        if (seq >= dec.size() || dec[seq].dim == 0) {
          ++undecided;
        } else {
          ++big;
          rejected += !dec[seq].accepted;
        }
      }
      ++seq;
    }
  }
  std::printf("multipath jumps >= 0.3 m decided by the filter: %d, rejected %d (%.2f %%); %d before it started\n",
              big, rejected, 100.0 * rejected / big, undecided);
  ASSERT_GT(big, 300);
  EXPECT_GE(static_cast<double>(rejected) / big, 0.99);
}

// A 10 s IPS outage: the filter carries on with wheels and IMU and is back within 2 s. "Back" is
// judged against the same run without the outage (same seed, so the same sensor noise): from 2 s
// after the IPS returns, the RMS error must be within 1.5x of the undisturbed run's, plus 1 mm.
TEST(Accuracy, ReconvergesAfterIpsOutage) {
  auto rms = [](const AteResult& a, double t0, double t1) {
    double s = 0;
    int n = 0;
    for (std::size_t i = 0; i < a.t.size(); ++i) {
      if (a.t[i] >= t0 && a.t[i] < t1) {
        s += a.translation_errors_m[i] * a.translation_errors_m[i];
        ++n;
      }
    }
    return std::sqrt(s / n);
  };
  for (int seed = 1; seed <= kAccuracySeeds; ++seed) {
    const Scenario with = builtin("ips_outage");
    Scenario without = with;
    without.ips.outages.clear();
    const FusedResult r = simulate_and_fuse(with, seed);
    const FusedResult ref = simulate_and_fuse(without, seed);
    double during = 0;
    for (std::size_t i = 0; i < r.ate.t.size(); ++i) {
      if (r.ate.t[i] > 20.3 && r.ate.t[i] < 30) during = std::max(during, r.ate.translation_errors_m[i]);
    }
    bool flagged = false;
    for (const auto& s : r.run.filtered) flagged |= s.t > 21 && s.t < 30 && (s.timed_out & (1u << kSensorIps));
    const double after = rms(r.ate, 32.0, 40.0), baseline = rms(ref.ate, 32.0, 40.0);
    std::printf("outage seed %d: max error during %.1f mm; rms 2-10 s after %.1f mm (no outage: %.1f mm)\n", seed,
                during * 1e3, after * 1e3, baseline * 1e3);
    EXPECT_TRUE(flagged) << "the IPS timeout must be flagged during the outage";
    EXPECT_LT(during, 0.054) << "dead reckoning on wheels + IMU must carry on (measured 7-36 mm)";
    EXPECT_LT(after, 1.5 * baseline + 0.001) << "not re-converged 2 s after the IPS returned";
  }
}

// With a large gyro z bias and no rest calibration, estimating the bias state lowers the yaw error.
TEST(Accuracy, GyroBiasStateHelps) {
  double yaw_with = 0, yaw_without = 0, ate_with = 0, ate_without = 0;
  for (int seed = 1; seed <= kAccuracySeeds; ++seed) {
    // Without the systematic errors and the unknown start heading, which would hide the bias' effect.
    Scenario sc = without_systematic_errors(builtin("paper_v015_w039"));
    sc.imu.gyro_bias = Eigen::Vector3d(0.0, -0.01, 0.0);  // +0.01 rad/s about base z (0.57 deg/s).
    FusionConfig cfg = default_fusion_config();
    cfg.imu.calibrate_at_rest_s = 0.0;
    const FusedResult with = simulate_and_fuse(sc, seed, cfg);
    cfg.estimate_gyro_bias = false;
    const FusedResult without = simulate_and_fuse(sc, seed, cfg);
    yaw_with += with.ate.rotation_deg.rmse / kAccuracySeeds;
    yaw_without += without.ate.rotation_deg.rmse / kAccuracySeeds;
    ate_with += with.ate.translation_m.mean / kAccuracySeeds;
    ate_without += without.ate.translation_m.mean / kAccuracySeeds;
  }
  std::printf("gyro bias 0.01 rad/s: yaw rmse %.2f deg with bias state, %.2f deg without; ATE %.2f vs %.2f mm\n",
              yaw_with, yaw_without, ate_with * 1e3, ate_without * 1e3);
  EXPECT_LT(yaw_with, 1.45) << "degrees; measured 0.97";
  EXPECT_LT(ate_with, 0.0048) << "measured 3.18 mm";
  EXPECT_LT(yaw_with, 0.5 * yaw_without);
  EXPECT_LT(ate_with, ate_without);
}

// The simulated wheels slip in turns (sensors.wheels.slip_per_radps). Estimating the slip
// coefficient must lower the filter's along-track lead and its ATE at the fastest setting.
TEST(Accuracy, WheelSlipStateHelps) {
  double ate_with = 0, ate_without = 0, slip = 0;
  for (int seed = 1; seed <= kAccuracySeeds; ++seed) {
    const Scenario sc = without_systematic_errors(builtin("paper_v030_w078"));
    FusionConfig cfg = default_fusion_config();
    const FusedResult with = simulate_and_fuse(sc, seed, cfg);
    cfg.estimate_wheel_slip = false;
    const FusedResult without = simulate_and_fuse(sc, seed, cfg);
    ate_with += with.ate.translation_m.mean / kAccuracySeeds;
    ate_without += without.ate.translation_m.mean / kAccuracySeeds;
    slip += with.run.filtered.back().x[PlanarState::kWheelSlip] / kAccuracySeeds;
  }
  std::printf("paper_v030_w078: ATE %.2f mm with the slip state, %.2f mm without; final slip %.4f per rad/s "
              "(simulated %.4f)\n",
              ate_with * 1e3, ate_without * 1e3, slip, builtin("paper_v030_w078").wheels.slip_per_radps);
  EXPECT_LT(ate_with, 0.9 * ate_without);
  EXPECT_LT(ate_with, 0.0048) << "measured 3.23 mm";
  EXPECT_GT(slip, 0.0);
}

TEST(Accuracy, OutputNeverNan) {
  const FusedResult r = simulate_and_fuse(builtin("coverage"), 1);
  EXPECT_TRUE(r.run.health.ok()) << r.run.health.events.size() << " health failures";
  for (const auto& s : r.run.filtered) {
    ASSERT_TRUE(s.x.allFinite()) << s.t;
    ASSERT_TRUE(s.P.allFinite()) << s.t;
  }
  std::printf("coverage (720 s): ATE %.2f mm over %zu poses\n", r.ate.translation_m.mean * 1e3, r.ate.matched);
  EXPECT_LT(r.ate.translation_m.mean, 0.0235) << "measured 15.68 mm";
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {

// A filter started 0.5 m off with a confident prior gates every correct IPS fix at first; the
// lock-out rule then applies one without the gate (with the position variance reset) and the
// filter recovers instead of dead-reckoning for ever.
TEST(Accuracy, RecoversFromGateLockOut) {
  using namespace fusionmap::test;
  FusionConfig cfg = default_fusion_config();
  cfg.initialize_from_ips = false;
  cfg.initial_state = {1.5 + 0.5, 1.2 - 0.3, 0, 0, 0, 0, 0, 0, 0, 0};
  cfg.initial_estimate_covariance = {1e-4, 1e-4, 1e-3, 0.01, 0.01, 0.01, 0.1, 0.1, 1e-5, 1e-3};
  const Scenario sc = without_systematic_errors(builtin("paper_v030_w078"));
  const FusedResult r = simulate_and_fuse(sc, 2, cfg);
  EXPECT_GE(r.run.stats[kSensorIps].forced, 1);
  double late = 0;
  for (std::size_t i = 0; i < r.ate.t.size(); ++i)
    if (r.ate.t[i] > 10) late = std::max(late, r.ate.translation_errors_m[i]);
  std::printf("lock-out: %ld forced IPS fixes; largest error after 10 s %.1f mm\n", r.run.stats[kSensorIps].forced,
              late * 1e3);
  EXPECT_LT(late, 0.0195) << "not recovered 10 s after the start (measured 13.0 mm)";
  // Two lock-outs of 12 fixes each: 24 of the first 40 fixes gated, which the monitor calls lost
  // (measured: one event, one reset). It is: the filter was 0.5 m off for 2.4 s.
  EXPECT_LE(r.run.health.events.size(), 1u);
  cfg.ips.max_consecutive_rejections = 0;
  // Without the rule, the health monitor finds the filter lost once a window of fixes is gated,
  // and re-localises it: a counted reset, and the run is marked unhealthy.
  const FusedResult relocalised = simulate_and_fuse(sc, 2, cfg);
  ASSERT_FALSE(relocalised.run.health.events.empty());
  EXPECT_EQ(relocalised.run.health.events.front().issue, HealthIssue::kLost);
  EXPECT_EQ(relocalised.run.health.resets, 1);
  EXPECT_GT(relocalised.run.health.unhealthy_outputs, 0);
  double late_reset = 0;
  for (std::size_t i = 0; i < relocalised.ate.t.size(); ++i)
    if (relocalised.ate.t[i] > 10) late_reset = std::max(late_reset, relocalised.ate.translation_errors_m[i]);
  std::printf("without the rule: lost at %.2f s, %ld reset; largest error after 10 s %.1f mm\n",
              relocalised.run.health.events.front().t, relocalised.run.health.resets, late_reset * 1e3);
  EXPECT_LT(late_reset, 0.0195);
  cfg.health.enabled = false;  // Without the rule and the monitor, the IPS stays locked out.
  const FusedResult locked = simulate_and_fuse(sc, 2, cfg);
  EXPECT_GT(locked.ate.translation_m.mean, 5 * r.ate.translation_m.mean);
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {

// Heavy occlusion: each wall beacon misses half the pulses, so about 69 % of emissions have fewer
// than 3 beacons and give no valid fix. Tight coupling fuses every heard range and keeps going.
TEST(Accuracy, TightCouplingWorksWithFewerThanThreeBeacons) {
  using namespace fusionmap::test;
  double ate_pos = 0, ate_rng = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    // Without the systematic errors, which would bias both alike and hide the difference.
    Scenario sc = without_systematic_errors(builtin("paper_v030_w078"));
    sc.ips.beacon_miss_prob = 0.5;
    FusionConfig cfg = default_fusion_config();
    const FusedResult pos = simulate_and_fuse(sc, seed, cfg);
    cfg.ips.mode = "ranges";
    const FusedResult rng = simulate_and_fuse(sc, seed, cfg);
    EXPECT_GT(pos.run.preprocess.ips_invalid, 0.6 * pos.sim.dataset.ips.size());
    ate_pos += pos.ate.translation_m.mean / 3;
    ate_rng += rng.ate.translation_m.mean / 3;
  }
  std::printf("half the pulses missed: ATE %.2f mm from fixes, %.2f mm from ranges\n", ate_pos * 1e3, ate_rng * 1e3);
  EXPECT_LT(ate_rng, ate_pos);
  EXPECT_LT(ate_rng, 0.0066) << "measured 4.40 mm";
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {

namespace {
/// A visual-odometry-like trajectory: the ground truth at 10 Hz in another frame (a rigid offset),
/// with a random-walk drift of `drift_m` per step.
Trajectory fake_vo(const Trajectory& gt, double drift_m, const Eigen::Isometry3d& T_vo_map, uint64_t seed) {
  Rng rng(seed, "vo");
  Trajectory vo;
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < gt.size(); i += 10) {
    drift += Eigen::Vector3d(rng.normal(), rng.normal(), 0.0) * drift_m;
    const Eigen::Isometry3d T = T_vo_map * gt[i].T();
    vo.push_back({gt[i].t, T.translation() + drift, Eigen::Quaterniond(T.linear())});
  }
  return vo;
}

/// Wheels and IMU without the IPS, started at the true pose (nothing else fixes the map frame).
FusionConfig no_ips_config(const Scenario& sc) {
  FusionConfig cfg = default_fusion_config();
  cfg.ips.enabled = false;
  cfg.initialize_from_ips = false;
  cfg.initial_state = {sc.start.x(), sc.start.y(), sc.start.z(), 0, 0, 0, 0, 0, 0, 0};
  cfg.heading_hypotheses = 1;  // Started at the true heading: nothing to acquire.
  return cfg;
}
}  // namespace

// Without the IPS, wheels and IMU dead-reckon and drift; a differential VO source (in its own frame,
// which differential fusion does not need to know) holds the drift down.
TEST(Accuracy, DifferentialVisualOdometryReducesDrift) {
  using namespace fusionmap::test;
  const Scenario sc = without_systematic_errors(builtin("paper_v030_w078"));
  FusionConfig cfg = no_ips_config(sc);
  cfg.initial_estimate_covariance = {1e-6, 1e-6, 1e-6, 0.01, 0.01, 0.01, 0.1, 0.1, 1e-5, 1e-3};
  SimulationResult sim = simulate(sc, 3);
  const Eigen::Isometry3d T_vo_map = Eigen::Translation3d(10, -4, 0) * Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ());
  sim.dataset.visual_odometry = fake_vo(sim.dataset.groundtruth, 0.001, T_vo_map, 3);
  cfg.finalize();
  const AteResult without = ate_of(sim.dataset.groundtruth, to_trajectory(run_fusion(sim.dataset, cfg).filtered));
  cfg.visual_odometry.enabled = true;
  const FusionRun run = run_fusion(sim.dataset, cfg);
  const AteResult with = ate_of(sim.dataset.groundtruth, to_trajectory(run.filtered));
  std::printf("no IPS: ATE %.1f mm from wheels + IMU, %.1f mm with differential VO (%ld VO twists accepted)\n",
              without.translation_m.mean * 1e3, with.translation_m.mean * 1e3, run.stats[kSensorVo].accepted);
  EXPECT_GT(run.stats[kSensorVo].accepted, 500);
  EXPECT_LT(with.translation_m.mean, 0.5 * without.translation_m.mean);
  EXPECT_LT(with.translation_m.mean, 0.0206) << "measured 13.7 mm";
}

// VO already in the map frame, fused as absolute poses, replaces the IPS.
TEST(Accuracy, AbsoluteVisualOdometry) {
  using namespace fusionmap::test;
  const Scenario sc = without_systematic_errors(builtin("paper_v030_w078"));
  FusionConfig cfg = no_ips_config(sc);
  cfg.visual_odometry.enabled = true;
  cfg.visual_odometry.differential = false;
  cfg.visual_odometry.config.fill(false);
  cfg.visual_odometry.config[kRlX] = cfg.visual_odometry.config[kRlY] = cfg.visual_odometry.config[kRlYaw] = true;
  cfg.visual_odometry.position_noise_m = 0.005;
  cfg.finalize();
  SimulationResult sim = simulate(sc, 4);
  sim.dataset.visual_odometry = fake_vo(sim.dataset.groundtruth, 0.0, Eigen::Isometry3d::Identity(), 4);
  const AteResult a = ate_of(sim.dataset.groundtruth, to_trajectory(run_fusion(sim.dataset, cfg).filtered));
  std::printf("absolute VO in the map frame (5 mm noise): ATE %.2f mm\n", a.translation_m.mean * 1e3);
  EXPECT_LT(a.translation_m.mean, 0.00054) << "measured 0.36 mm (the fake VO is exact)";
}

}  // namespace fusionmap::fusion
