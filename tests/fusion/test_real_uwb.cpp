// Ranges as UWB systems give them: one anchor per stamp in turn, biased, with a non-line-of-sight
// tail, on a robot that spins in place and has no IMU. On the real libRSF Indoor UWB recording
// (tests/data/labyrinth-uwb) and on the scenario made after it (scenarios/uwb_spins.yaml), with
// config/uwb_wheels.yaml.
#include <gtest/gtest.h>

#include <cstdio>

#include "eval/metrics.hpp"
#include "fusion/config.hpp"
#include "fusion/runner.hpp"
#include "fusion_test_util.hpp"
#include "io/dataset.hpp"
#include "io/librsf.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {
namespace {

const std::string kDir = std::string(FUSIONMAP_TEST_DATA_DIR) + "/labyrinth-uwb";

/// The recording, imported as `fusionmap import-rsf` does and read back as `fuse` reads it.
Dataset labyrinth(test::TempDir& tmp) {
  RsfImportOptions opt;
  opt.truth = kDir + "/Indoor_UWB_GT.txt";
  import_librsf(kDir + "/Indoor_UWB_Input.txt", tmp.file("labyrinth"), opt);
  DatasetReadOptions ro;
  ro.ranges = ro.require_ranges = true;
  ro.ips = false;
  ro.wheel_input = WheelInput::kSpeeds;
  ro.imu = false;
  return read_dataset(tmp.file("labyrinth"), ro);
}

FusionConfig uwb_config() { return load_fusion_config(builtin_config_path("uwb_wheels.yaml")); }

FusionConfig gaussian(FusionConfig c) {
  c.ips.mixture.enabled = false;
  return c;
}

struct Figures {
  double filter_rmse = 0, smoother_rmse = 0;
  bool healthy = true;
};

/// Position RMSE against the truth, unaligned (the anchors fix the frame). The truth has the
/// recording's 0.128 s stamps: each output is matched to the nearest within half of that.
Figures figures(const Dataset& d, const FusionConfig& cfg) {
  RunOptions ro;
  ro.smooth = true;
  const FusionRun run = run_fusion(d, cfg, ro);
  AteOptions o;
  o.align = AlignMode::kNone;
  o.association.max_diff_s = 0.065;
  Figures f;
  f.filter_rmse = compute_ate(d.groundtruth, to_trajectory(run.filtered), o).translation_m.rmse;
  f.smoother_rmse = compute_ate(d.groundtruth, to_trajectory(run.smoothed), o).translation_m.rmse;
  f.healthy = run.health.ok();
  return f;
}

TEST(RealUwb, TheLabyrinthRecordingStartsFromItsRangesAndTheMixtureBeatsTheGaussian) {
  test::TempDir tmp;
  const Dataset d = labyrinth(tmp);
  const FusionConfig cfg = uwb_config();
  const FusionRun run = run_fusion(d, cfg);
  std::printf("%s\n%s\n%s\n", run.start.c_str(), run.range_mixture.c_str(), run.process_noise_note.c_str());
  EXPECT_NE(run.start.find("ranges to 4 anchors"), std::string::npos) << run.start;
  EXPECT_LT(run.t_init, 1.0) << "the first window of single ranges starts it";
  EXPECT_EQ(run.heading_hypotheses_left, 1);

  const Figures mix = figures(d, cfg), gauss = figures(d, gaussian(cfg));
  FusionConfig cauchy = gaussian(cfg);
  cauchy.ips.robust_loss = RobustLoss::kCauchy;
  cauchy.ips.robust_scale = 2.385;
  const Figures cau = figures(d, cauchy);
  std::printf("Labyrinth UWB, position RMSE filter / smoother: mixture %.3f / %.3f m, Gaussian %.3f / %.3f m, "
              "Cauchy %.3f / %.3f m\n",
              mix.filter_rmse, mix.smoother_rmse, gauss.filter_rmse, gauss.smoother_rmse, cau.filter_rmse,
              cau.smoother_rmse);
  // Measured: mixture 0.130 / 0.087 m, Gaussian 0.170 / 0.127 m, Cauchy 0.155 / 0.119 m. (A peer
  // robust factor graph library reported 0.163 / 0.100 m Gaussian, 0.125 / 0.040 m with an EM-tuned
  // mixture; ranges-only multilateration 0.21 m.)
  EXPECT_TRUE(mix.healthy);
  EXPECT_LT(mix.filter_rmse, 0.15);
  EXPECT_LT(mix.smoother_rmse, 0.10);
  EXPECT_LT(mix.filter_rmse, 0.85 * gauss.filter_rmse);
  EXPECT_LT(mix.smoother_rmse, 0.75 * gauss.smoother_rmse);
  EXPECT_LT(cau.smoother_rmse, gauss.smoother_rmse);
}

// Without a gyro, the default yaw-rate process noise (set for a robot with one) gates the wheels
// in the spins; derived from the wheels' own yaw-rate changes, it does not.
TEST(RealUwb, TheYawRateNoiseDerivedFromTheWheelsStopsTheGatingInSpins) {
  test::TempDir tmp;
  const Dataset d = labyrinth(tmp);
  FusionConfig cfg = uwb_config();
  cfg.process_noise_covariance[PlanarState::kVyaw] = 0.5;  // config/paper_robot.yaml's value.
  FusionConfig fixed = cfg;
  fixed.wheels.derive_yaw_rate_noise = false;
  const FusionRun derived_run = run_fusion(d, cfg), fixed_run = run_fusion(d, fixed);
  const SensorStats& wd = derived_run.stats[kSensorWheels];
  const SensorStats& wf = fixed_run.stats[kSensorWheels];
  const Figures fd = figures(d, cfg), ff = figures(d, fixed);
  std::printf("%s\nwheels gated: %ld of %ld derived, %ld of %ld with 0.5; RMSE %.3f vs %.3f m\n",
              derived_run.process_noise_note.c_str(), wd.rejected_gate, wd.accepted + wd.rejected_gate,
              wf.rejected_gate, wf.accepted + wf.rejected_gate, fd.filter_rmse, ff.filter_rmse);
  // Measured: 0 of 228 derived (7.18 rad^2/s^3), 35 of 228 with 0.5; RMSE 0.130 vs 0.305 m.
  EXPECT_NE(derived_run.process_noise_note.find("raised"), std::string::npos);
  EXPECT_LE(wd.rejected_gate, 2);
  EXPECT_GT(wf.rejected_gate, 20);
  EXPECT_LT(fd.filter_rmse, 0.6 * ff.filter_rmse);
}

// The swing: started from a guess instead of the ranges, at (0, 0) or at the anchors'
// centroid, the filter was 0.40 m or 1.23 m off (RMSE). From either guess it now converges to the
// same trajectory, or the health check says it did not.
TEST(RealUwb, AStartGuessDoesNotDecideTheResult) {
  test::TempDir tmp;
  const Dataset d = labyrinth(tmp);
  for (const auto& [name, x, y] : {std::tuple{"(0, 0)", 0.0, 0.0}, std::tuple{"the anchors' centroid", 1.18, 1.18}}) {
    FusionConfig cfg = uwb_config();
    cfg.initialize_from_ips = false;
    cfg.initial_state[PlanarState::kX] = x;
    cfg.initial_state[PlanarState::kY] = y;
    const Figures f = figures(d, cfg);
    std::printf("started at %s: RMSE %.3f / %.3f m, %s\n", name, f.filter_rmse, f.smoother_rmse,
                f.healthy ? "healthy" : "health failure reported");
    // Measured: 0.154 / 0.098 m from (0, 0), 0.136 / 0.088 m from the centroid, both healthy.
    EXPECT_TRUE(f.filter_rmse < 0.2 || !f.healthy) << name;
  }
}

struct SimFigures {
  double mix_filter = 0, mix_smoother = 0, gauss_filter = 0, gauss_smoother = 0;
};

TEST(RealUwb, OnTheScenarioMadeAfterItTheMixtureBeatsTheGaussian) {
  constexpr int kSeeds = 5;
  FusionConfig cfg = uwb_config();
  cfg.wheels.input = "ticks";  // The simulator gives encoder ticks.
  SimFigures f;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const SimulationResult sim = simulate(test::builtin("uwb_spins"), seed);
    RunOptions ro;
    ro.smooth = true;
    for (const bool mixture : {true, false}) {
      FusionConfig c = cfg;
      c.ips.mixture.enabled = mixture;
      const FusionRun run = run_fusion(sim.dataset, c, ro);
      EXPECT_TRUE(run.health.ok()) << "seed " << seed << (mixture ? " mixture" : " Gaussian");
      const double a = test::ate_of(sim.dataset.groundtruth, to_trajectory(run.filtered)).translation_m.rmse / kSeeds;
      const double s = test::ate_of(sim.dataset.groundtruth, to_trajectory(run.smoothed)).translation_m.rmse / kSeeds;
      (mixture ? f.mix_filter : f.gauss_filter) += a;
      (mixture ? f.mix_smoother : f.gauss_smoother) += s;
    }
  }
  std::printf("uwb_spins, seeds 1-%d, RMSE filter / smoother: mixture %.1f / %.1f mm, Gaussian %.1f / %.1f mm "
              "(filter %.2fx, smoother %.2fx)\n",
              kSeeds, f.mix_filter * 1e3, f.mix_smoother * 1e3, f.gauss_filter * 1e3, f.gauss_smoother * 1e3,
              f.gauss_filter / f.mix_filter, f.gauss_smoother / f.mix_smoother);
  // Measured: mixture 79.5 / 52.2 mm, Gaussian 80.7 / 61.3 mm: the filter gains 1 %, the smoother
  // 17 % (its NLOS ranges are 15 % of all, exponential with a 0.2 m mean: a milder tail than the
  // real recording's).
  EXPECT_LT(f.mix_filter, f.gauss_filter);
  EXPECT_LT(f.mix_smoother, 0.9 * f.gauss_smoother);
}

}  // namespace
}  // namespace fusionmap::fusion
