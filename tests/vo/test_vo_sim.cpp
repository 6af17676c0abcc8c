// Visual odometry on rendered paper scenarios: it tracks, its losses are counted, its ATE is
// measured against ground truth at the camera rate and at the paper computer's ~1 Hz, forced
// losses are counted and break the fused chain only where the keyframe moved, the gyro
// prior is what keeps the low-rate VO accurate through turns, and the fusion engine takes the VO.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "eval/metrics.hpp"
#include "fusion/runner.hpp"
#include "sim/camera_writer.hpp"
#include "sim/simulator.hpp"
#include "rendered_run.hpp"
#include "test_util.hpp"
#include "vo/vo_runner.hpp"
#include "io/vo_file.hpp"
#include "io/dataset.hpp"
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace fusionmap {
namespace {

struct Outcome {
  double ate_m = 0.0;  ///< Mean ATE after SE(3) alignment (the paper's measure).
  int losses = 0;
  int tracked = 0;
};

/// A rendered dataset of a paper scenario: 30 s at 10 Hz, or camera_hz (a shortened stream, so CI
/// stays quick).
class RenderedScenario {
 public:
  /// `shared`: rendered once per build into the cache several tests read (rendered_run.hpp).
  explicit RenderedScenario(const std::string& name, double camera_hz = 10.0, bool shared = false) {
    const test::RenderedRun run =
        shared ? test::rendered_run(name, 30.0, camera_hz, 3) : test::simulated_run(name, 30.0, camera_hz, 3, dir_.str());
    dataset_ = run.sim.dataset;
    seq_ = read_rgbd_sequence(run.dir);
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

/// What CI measures on each setting (30 s at 10 Hz, seed 3; printed by the test) and the bounds,
/// at about 1.5x of it: a 50 % regression fails.
struct VoBounds {
  std::string name;
  double ate_10hz_m, ate_1hz_m;  ///< Mean ATE bounds.
  int losses_10hz, losses_1hz;   ///< Loss-count bounds.
};

void PrintTo(const VoBounds& b, std::ostream* os) { *os << b.name; }

// One test per setting, so that ctest runs them side by side.
class VoSimSetting : public ::testing::TestWithParam<VoBounds> {};

TEST_P(VoSimSetting, AteAtTheCameraRateAndAt1Hz) {
  // Measured: 10 Hz 16.3, 21.5, 22.6, 33.3 mm (0, 0, 1, 0 losses); 1 Hz 12.5, 48.0, 84.3, 110.3 mm
  // (1, 1, 4, 2 losses). One seed's figure moves with the renders' noise: when the camera's noise
  // came to be drawn by table (the same statistics), 18.7 mm became 33.3 mm on the fastest
  // setting, while over seeds 1-8 (30 s, 10 Hz) the mean went from 21.9 to 24.8 mm (per seed
  // 12-37 mm).
  const VoBounds& b = GetParam();
  // The fastest setting's render is shared with the tests that use fastest().
  const RenderedScenario data(b.name, 10.0, b.name == "paper_v030_w078");
  const Outcome full = data.run(0.0, true), slow = data.run(1.0, true);
  std::printf("%s: 10 Hz ATE %.1f mm (%d losses, %d tracked); 1 Hz ATE %.1f mm (%d losses, %d tracked)\n", b.name.c_str(),
              1e3 * full.ate_m, full.losses, full.tracked, 1e3 * slow.ate_m, slow.losses, slow.tracked);
  // At the camera rate the VO tracks nearly every one of the 301 frames.
  EXPECT_GT(full.tracked, 295);
  EXPECT_LE(full.losses, b.losses_10hz);
  EXPECT_LT(full.ate_m, b.ate_10hz_m);
  // At 1 Hz (31 frames) it still tracks: the gyro bridges the turns.
  EXPECT_GE(slow.tracked, 25);
  EXPECT_LE(slow.losses, b.losses_1hz);
  EXPECT_LT(slow.ate_m, b.ate_1hz_m);
}

INSTANTIATE_TEST_SUITE_P(PaperScenarios, VoSimSetting,
                         ::testing::Values(VoBounds{"paper_v015_w039", 0.0245, 0.019, 1, 2},
                                           VoBounds{"paper_v015_w078", 0.0325, 0.072, 1, 2},
                                           VoBounds{"paper_v030_w039", 0.034, 0.127, 2, 6},
                                           VoBounds{"paper_v030_w078", 0.050, 0.166, 1, 3}),
                         [](const ::testing::TestParamInfo<VoBounds>& i) { return i.param.name; });

// The paper's finding: the low-rate base method's error grows with speed.
TEST(VoSim, TheLowRateErrorGrowsWithSpeed) {
  // Cameras at 1 Hz: only their 31 frames are rendered.
  const Outcome slow = RenderedScenario("paper_v015_w039", 1.0).run(0.0, true);
  const Outcome fast = RenderedScenario("paper_v030_w078", 1.0).run(0.0, true);
  std::printf("1 Hz camera: ATE %.1f mm at v 0.15 w 0.39, %.1f mm at v 0.3 w 0.78\n", 1e3 * slow.ate_m, 1e3 * fast.ate_m);
  EXPECT_GT(fast.ate_m, 2 * slow.ate_m);
}

/// The fastest setting, rendered once per build for the tests below and its own setting's test
/// (ctest runs each in a process of its own: rendered_run.hpp).
const RenderedScenario& fastest() {
  static const RenderedScenario data("paper_v030_w078", 10.0, true);
  return data;
}

TEST(VoSim, AStreamCopiedMidwayResumesExactlyAsOneRun) {
  Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  sc.duration_s = 8.0;
  sc.camera.rate_hz = 5.0;
  test::TempDir dir;
  const SimulationResult r = simulate(sc, 4);
  write_simulation(dir.str(), r, "paper_v030_w078", 4);
  write_camera_stream(sc, 4, dir.str(), 0);
  const RgbdSequence seq = read_rgbd_sequence(dir.str());
  VoOptions opt;
  opt.use_gyro_prior = true;
  const VoRun whole = run_vo(seq, r.dataset.calibration, r.dataset.imu, opt);
  const GyroPrior gyro = camera_gyro_prior(r.dataset.calibration, r.dataset.imu, opt);
  VoStream first(seq.intrinsics, r.dataset.calibration, opt);
  for (std::size_t k = 0; k < 20; ++k) first.process(seq.frames[k], seq.depth_scale, &gyro);
  VoStream resumed = first;  // The copy goes on; the original is left where it was.
  for (std::size_t k = 20; k < seq.frames.size(); ++k) resumed.process(seq.frames[k], seq.depth_scale, &gyro);
  ASSERT_EQ(first.run().steps.size(), 20u);
  ASSERT_EQ(resumed.run().steps.size(), whole.steps.size());
  for (std::size_t k = 0; k < whole.steps.size(); ++k) {
    EXPECT_EQ(resumed.run().steps[k].status, whole.steps[k].status) << k;
    EXPECT_EQ(resumed.run().steps[k].inliers, whole.steps[k].inliers) << k;
    EXPECT_TRUE(resumed.run().steps[k].T_odom_base.isApprox(whole.steps[k].T_odom_base, 1e-12)) << k;
  }
  EXPECT_EQ(resumed.run().losses, whole.losses);
  EXPECT_EQ(resumed.run().keyframes, whole.keyframes);
}

TEST(VoSim, GyroPriorMakesTheLowRateVoAccurateThroughTurns) {
  const RenderedScenario& data = fastest();
  const Outcome with = data.run(1.0, true), without = data.run(1.0, false);
  std::printf("1 Hz, v 0.3, w 0.78: with the gyro prior %.1f mm, %d losses; without %.1f mm, %d losses\n",
              1e3 * with.ate_m, with.losses, 1e3 * without.ate_m, without.losses);
  EXPECT_LE(with.losses, without.losses);
  EXPECT_LT(with.ate_m, 0.5 * without.ate_m);
}

// Forced losses: the first three frames and a run of five are blacked out (no features, as in
// the dark or facing a bare wall), and one frame is mirrored (plenty of features, none of which
// fits the scene). Each is counted where it belongs; the blackout leaves the keyframe alone, so
// tracking resumes from it; the mirrored frame becomes a keyframe at a dead-reckoned pose, which
// vo.csv records, and fusion then takes no motion across that loss.
TEST(VoSim, ForcedLossesAreCountedAndBreakTheChainOnlyWhereTheKeyframeMoved) {
  const std::string name = "paper_v015_w039";
  Scenario sc = load_scenario(resolve_scenario(name));
  sc.duration_s = 8.0;
  sc.camera.rate_hz = 10.0;
  test::TempDir dir;
  const SimulationResult sim = simulate(sc, 3);
  write_simulation(dir.str(), sim, name, 3);
  write_camera_stream(sc, 3, dir.str(), 0);
  RgbdSequence seq = read_rgbd_sequence(dir.str());
  ASSERT_EQ(seq.frames.size(), 81u);
  const cv::Mat black = cv::Mat::zeros(sc.robot.camera.height, sc.robot.camera.width, CV_8UC3);
  for (int k : {0, 1, 2, 30, 31, 32, 33, 34}) ASSERT_TRUE(cv::imwrite(seq.frames[k].rgb_path, black));
  for (const std::string& path : {seq.frames[50].rgb_path, seq.frames[50].depth_path}) {
    cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED), flipped;
    cv::flip(img, flipped, 1);
    ASSERT_TRUE(cv::imwrite(path, flipped));
  }
  VoOptions opt;
  const VoRun run = run_vo(seq, sim.dataset.calibration, sim.dataset.imu, opt);
  int tracked_after_blackout = 0, tracked_after_mirror = 0;
  for (const VoStep& st : run.steps) {
    if (st.status != VoStatus::kTracked) continue;
    if (st.t > seq.frames[34].t && st.t < seq.frames[50].t) ++tracked_after_blackout;
    if (st.t > seq.frames[50].t) ++tracked_after_mirror;
  }
  std::printf("forced losses: %d before the first pose, %d after it; %d of 15 tracked after the blackout, "
              "%d of 30 after the mirrored frame\n",
              run.lost_before_init, run.losses, tracked_after_blackout, tracked_after_mirror);
  EXPECT_EQ(run.lost_before_init, 3);
  EXPECT_EQ(run.steps.front().status, VoStatus::kLost);
  EXPECT_EQ(run.steps[3].status, VoStatus::kInitialised);
  // Five blacked-out frames, the mirrored one, and the frame after it (the mirrored keyframe fits nothing).
  EXPECT_EQ(run.losses, 7);
  EXPECT_EQ(tracked_after_blackout, 15);  // Frame 35 is measured from the keyframe before the blackout.
  EXPECT_EQ(tracked_after_mirror, 29);    // Frame 51 is lost; 52 onward track from 51.

  const std::string tum = dir.file("vo.tum");
  write_vo(tum, run);
  const std::vector<double> starts = read_vo_chain_starts(tum);
  ASSERT_EQ(starts.size(), 1u);
  EXPECT_NEAR(starts[0], seq.frames[52].t, 1e-6);

  // Fusion reads vo.csv with vo.tum and skips the one step across the moved keyframe.
  const Dataset d = read_dataset(dir.str());
  ASSERT_EQ(d.visual_odometry_chain_starts.size(), 1u);
  fusion::FusionConfig cfg = fusion::default_fusion_config();
  cfg.visual_odometry.enabled = true;
  cfg.finalize();
  EXPECT_EQ(fusion::run_fusion(d, cfg).preprocess.vo_chain_breaks, 1);
  Dataset unbroken = d;
  unbroken.visual_odometry_chain_starts.clear();
  EXPECT_EQ(fusion::run_fusion(unbroken, cfg).preprocess.vo_chain_breaks, 0);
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
  // Started at the true pose (nothing else fixes the map frame), heading included: the paper
  // scenarios start each seed off the path's heading.
  cfg.initial_state = {sc.start.x(), sc.start.y(), sc.start.z() + start_yaw_offset(sc, 3), 0, 0, 0, 0, 0, 0, 0};
  cfg.heading_hypotheses = 1;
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
  EXPECT_LT(with, 0.0145) << "measured 9.6 mm (18.0 mm without the VO)";
}

}  // namespace
}  // namespace fusionmap
