// Visual odometry on rendered paper scenarios: it tracks, its losses are counted, its ATE is
// measured against ground truth at the camera rate and at the paper computer's ~1 Hz, the gyro
// prior is what keeps the low-rate VO accurate through turns, and the fusion engine takes the VO.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "eval/metrics.hpp"
#include "fusion/runner.hpp"
#include "sim/camera_writer.hpp"
#include "sim/simulator.hpp"
#include "test_util.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap {
namespace {

struct Outcome {
  double ate_m = 0.0;  ///< Mean ATE after SE(3) alignment (the paper's measure).
  int losses = 0;
  int tracked = 0;
};

/// A rendered dataset of a paper scenario: 30 s at 10 Hz (a shortened stream, so CI stays quick).
class RenderedScenario {
 public:
  explicit RenderedScenario(const std::string& name) {
    Scenario sc = load_scenario(resolve_scenario(name));
    sc.duration_s = 30.0;
    sc.camera.rate_hz = 10.0;
    const SimulationResult r = simulate(sc, 3);
    write_simulation(dir_.str(), r, name, 3);
    write_camera_stream(sc, 3, dir_.str(), 0);
    dataset_ = r.dataset;
    seq_ = read_rgbd_sequence(dir_.str());
  }
  VoRun vo(double max_rate_hz, bool gyro) const {
    VoOptions opt;
    opt.max_rate_hz = max_rate_hz;
    opt.use_gyro_prior = gyro;
    return run_vo(seq_, dataset_.calibration, dataset_.imu, opt);
  }
  Outcome run(double max_rate_hz, bool gyro) const {
    const VoRun run = vo(max_rate_hz, gyro);
    Outcome o;
    o.losses = run.losses;
    const Trajectory est = vo_trajectory(run);
    o.tracked = static_cast<int>(est.size());
    o.ate_m = compute_ate(dataset_.groundtruth, est).translation_m.mean;
    return o;
  }
  const Dataset& dataset() const { return dataset_; }

 private:
  test::TempDir dir_;
  Dataset dataset_;
  RgbdSequence seq_;
};

TEST(VoSim, PaperScenariosAteAtTheCameraRateAndAt1Hz) {
  const std::vector<std::string> names{"paper_v015_w039", "paper_v015_w078", "paper_v030_w039", "paper_v030_w078"};
  std::map<std::string, Outcome> full, slow;
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const RenderedScenario data(name);
    full[name] = data.run(0.0, true);
    slow[name] = data.run(1.0, true);
    std::printf("%s: 10 Hz ATE %.1f mm (%d losses, %d tracked); 1 Hz ATE %.1f mm (%d losses, %d tracked)\n", name.c_str(),
                1e3 * full[name].ate_m, full[name].losses, full[name].tracked, 1e3 * slow[name].ate_m, slow[name].losses,
                slow[name].tracked);
    // At the camera rate the VO tracks nearly every frame, within a few centimetres.
    EXPECT_GT(full[name].tracked, 290);
    EXPECT_LT(full[name].ate_m, 0.06);
    // At 1 Hz it still tracks (the gyro bridges the turns), but less accurately.
    EXPECT_GE(slow[name].tracked, 25);
    EXPECT_LT(slow[name].ate_m, 0.5);
  }
  // The paper's finding: the low-rate base method's error grows with speed.
  EXPECT_GT(slow["paper_v030_w078"].ate_m, slow["paper_v015_w039"].ate_m);
}

/// The fastest setting, rendered on first use. (ctest runs each test in its own process, so each
/// test below renders it once; a direct run of test_vo renders it once for both.)
const RenderedScenario& fastest() {
  static const RenderedScenario data("paper_v030_w078");
  return data;
}

TEST(VoSim, GyroPriorMakesTheLowRateVoAccurateThroughTurns) {
  const RenderedScenario& data = fastest();
  const Outcome with = data.run(1.0, true), without = data.run(1.0, false);
  std::printf("1 Hz, v 0.3, w 0.78: with the gyro prior %.1f mm, %d losses; without %.1f mm, %d losses\n",
              1e3 * with.ate_m, with.losses, 1e3 * without.ate_m, without.losses);
  EXPECT_LE(with.losses, without.losses);
  EXPECT_LT(with.ate_m, 0.5 * without.ate_m);
}

// The fusion engine takes the VO as one more input: without the IPS, wheels + IMU dead-reckon and
// drift; the rendered images' VO, fused differentially, holds the drift down.
TEST(VoSim, FusingTheVoWithWheelsAndImuReducesDriftWithoutTheIps) {
  const RenderedScenario& data = fastest();
  Dataset d = data.dataset();
  d.visual_odometry = vo_trajectory(data.vo(0.0, true));
  using namespace fusion;
  FusionConfig cfg = default_fusion_config();
  cfg.ips.enabled = false;
  cfg.initialize_from_ips = false;
  const Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  cfg.initial_state = {sc.start.x(), sc.start.y(), sc.start.z(), 0, 0, 0, 0, 0, 0, 0};
  cfg.initial_estimate_covariance = {1e-6, 1e-6, 1e-6, 0.01, 0.01, 0.01, 0.1, 0.1, 1e-5, 1e-3};
  cfg.finalize();
  auto ate = [&](const FusionRun& r) {
    AteOptions o;
    o.align = AlignMode::kNone;
    return compute_ate(d.groundtruth, to_trajectory(r.filtered), o).translation_m.mean;
  };
  const double without = ate(run_fusion(d, cfg));
  cfg.visual_odometry.enabled = true;
  const FusionRun run = run_fusion(d, cfg);
  const double with = ate(run);
  std::printf("no IPS, 30 s: wheels + IMU %.1f mm; + rendered VO %.1f mm (%ld VO twists accepted)\n", 1e3 * without,
              1e3 * with, run.stats[kSensorVo].accepted);
  EXPECT_GT(run.stats[kSensorVo].accepted, 250);
  EXPECT_LT(with, without);
}

}  // namespace
}  // namespace fusionmap
