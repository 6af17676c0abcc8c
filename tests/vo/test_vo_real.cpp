// Visual odometry on real frames: Open3D's five RGB-D test frames with their reference camera
// trajectory, and bad input (missing, corrupt, mismatched and empty frames) counted and skipped.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "fusion/config.hpp"
#include "io/rgbd.hpp"
#include "vo/vo_runner.hpp"
#include "test_util.hpp"

namespace fusionmap {
namespace {

namespace fs = std::filesystem;
const std::string kOpen3d = std::string(FUSIONMAP_TEST_DATA_DIR) + "/open3d-rgbd";

double angle_deg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI; }

// Measured per pair: 0.66-2.60 mm and 0.015-0.074 deg; the bounds are 1.5x the worst pair.
TEST(VoReal, Open3dRelativeMotionsAgreeWithTheReferenceWithin39mmAnd011deg) {
  const RgbdSequence seq = read_rgbd_sequence(kOpen3d);
  ASSERT_EQ(seq.frames.size(), 5u);
  const std::vector<Eigen::Isometry3d> ref = read_open3d_log(kOpen3d + "/trajectory.log");
  ASSERT_EQ(ref.size(), 5u);
  const VoRun run = run_vo(seq, Calibration{}, {}, VoOptions{});  // Identity extrinsic: poses of the camera.
  ASSERT_EQ(run.steps.size(), 5u);
  EXPECT_EQ(run.losses, 0);
  for (std::size_t i = 0; i + 1 < 5; ++i) {
    SCOPED_TRACE(i);
    ASSERT_EQ(run.steps[i + 1].status, VoStatus::kTracked);
    const Eigen::Isometry3d d_vo = run.steps[i].T_odom_base.inverse() * run.steps[i + 1].T_odom_base;
    const Eigen::Isometry3d d_ref = ref[i].inverse() * ref[i + 1];
    const Eigen::Isometry3d e = d_ref.inverse() * d_vo;
    const double motion = d_ref.translation().norm();
    std::printf("pair %zu-%zu: reference motion %.1f mm %.2f deg, error %.2f mm %.3f deg\n", i, i + 1, 1e3 * motion,
                angle_deg(d_ref.linear()), 1e3 * e.translation().norm(), angle_deg(e.linear()));
    EXPECT_GT(motion, 0.01);  // The pairs do move: the check is not trivially passed.
    EXPECT_LT(e.translation().norm(), 0.0039) << "reference motion " << motion << " m";
    EXPECT_LT(angle_deg(e.linear()), 0.11);
    // The reported covariance is positive definite, with a position std in the mm range.
    const Eigen::SelfAdjointEigenSolver<Matrix6d> es(run.steps[i + 1].covariance);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
    EXPECT_LT(std::sqrt(run.steps[i + 1].covariance(0, 0)), 0.01);
    EXPECT_GT(run.steps[i + 1].inliers, 100);
  }
}

/// A TUM-layout copy of the Open3D frames in a temp directory, with frame `broken` damaged by `damage`.
template <typename F>
std::string tum_copy(const test::TempDir& dir, F damage) {
  const RgbdSequence seq = read_rgbd_sequence(kOpen3d);
  fs::create_directories(dir.file("rgb"));
  fs::create_directories(dir.file("depth"));
  std::string rgb_txt, depth_txt;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    const std::string rgb = fmt::format("rgb/{}.jpg", i), depth = fmt::format("depth/{}.png", i);
    fs::copy_file(seq.frames[i].rgb_path, dir.file(rgb));
    fs::copy_file(seq.frames[i].depth_path, dir.file(depth));
    rgb_txt += fmt::format("{}.0 {}\n", i, rgb);
    depth_txt += fmt::format("{}.0 {}\n", i, depth);
  }
  test::write_file(dir.file("rgb.txt"), rgb_txt);
  test::write_file(dir.file("depth.txt"), depth_txt);
  test::write_file(dir.file("calibration.yaml"),
                   "camera: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5, depth_scale: 1000}\n");
  damage(dir);
  return dir.str();
}

TEST(VoReal, BadFramesAreCountedAndSkippedWithTheirReason) {
  struct Case {
    const char* name;
    std::function<void(const test::TempDir&)> damage;
    const char* reason;
  };
  const std::vector<Case> cases{
      {"missing", [](const test::TempDir& d) { fs::remove(d.file("rgb/2.jpg")); }, "file not found"},
      {"corrupt", [](const test::TempDir& d) { test::write_file(d.file("depth/2.png"), "not a png"); }, "not a readable image"},
      {"size", [](const test::TempDir& d) {
         cv::imwrite(d.file("depth/2.png"), cv::Mat(240, 320, CV_16UC1, cv::Scalar(1000)));
       }, "sizes differ"},
      {"zero depth", [](const test::TempDir& d) {
         cv::imwrite(d.file("depth/2.png"), cv::Mat(480, 640, CV_16UC1, cv::Scalar(0)));
       }, "zero everywhere"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    test::TempDir dir;
    const RgbdSequence seq = read_rgbd_sequence(tum_copy(dir, c.damage));
    const VoRun run = run_vo(seq, Calibration{}, {}, VoOptions{});
    EXPECT_EQ(run.bad_frames, 1);
    ASSERT_EQ(run.bad_frame_reasons.size(), 1u);
    EXPECT_NE(run.bad_frame_reasons[0].find(c.reason), std::string::npos) << run.bad_frame_reasons[0];
    EXPECT_EQ(run.steps.size(), 4u);  // The other frames still run, and frame 3 tracks against frame 1.
    EXPECT_EQ(run.losses, 0);
  }
}

// The reference file documents the defaults: it must load and equal them.
TEST(VoReal, ReferenceConfigHoldsTheDefaults) {
  const VoOptions f = load_vo_options(fusion::builtin_config_path("visual_odometry.yaml"));
  const VoOptions d;
  EXPECT_EQ(f.max_features, d.max_features);
  EXPECT_EQ(f.pyramid_levels, d.pyramid_levels);
  EXPECT_EQ(f.fast_threshold, d.fast_threshold);
  EXPECT_EQ(f.ratio_test, d.ratio_test);
  EXPECT_EQ(f.max_hamming, d.max_hamming);
  EXPECT_EQ(f.search_radius_px, d.search_radius_px);
  EXPECT_EQ(f.use_gyro_prior, d.use_gyro_prior);
  EXPECT_EQ(f.max_gyro_disagreement_deg, d.max_gyro_disagreement_deg);
  EXPECT_EQ(f.gyro_bias_rest_s, d.gyro_bias_rest_s);
  EXPECT_EQ(f.min_depth_m, d.min_depth_m);
  EXPECT_EQ(f.max_depth_m, d.max_depth_m);
  EXPECT_EQ(f.ransac_reprojection_px, d.ransac_reprojection_px);
  EXPECT_EQ(f.ransac_iterations, d.ransac_iterations);
  EXPECT_EQ(f.ransac_confidence, d.ransac_confidence);
  EXPECT_EQ(f.min_inliers, d.min_inliers);
  EXPECT_EQ(f.keyframe_inlier_ratio, d.keyframe_inlier_ratio);
  EXPECT_EQ(f.max_rate_hz, d.max_rate_hz);
}

TEST(VoReal, AnUnknownConfigKeyIsAnErrorNamingIt) {
  test::TempDir dir;
  test::write_file(dir.file("vo.yaml"), "visual_odometry:\n  max_featurs: 500\n");
  const std::string msg = test::error_of<ConfigError>([&] { load_vo_options(dir.file("vo.yaml")); });
  EXPECT_NE(msg.find("max_featurs"), std::string::npos) << msg;
  test::write_file(dir.file("vo.yaml"), "visual_odometry:\n  min_inliers: 3\n");
  EXPECT_NE(test::error_of<ConfigError>([&] { load_vo_options(dir.file("vo.yaml")); }).find("min_inliers"), std::string::npos);
}

}  // namespace
}  // namespace fusionmap
