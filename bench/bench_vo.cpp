// Visual odometry speed at 640x480 on one core: frames per second of the tracking step (ORB,
// matching, PnP), on rendered frames of a paper scenario held in memory (decoding excluded; the
// `fusionmap vo` summary reports decoding separately). Goal: 30 fps or more.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>

#include "sim/camera_sim.hpp"
#include "sim/camera_writer.hpp"
#include "sim/pose_helpers.hpp"
#include "vo/gyro_prior.hpp"
#include "vo/rgbd_odometry.hpp"

namespace fusionmap {

namespace {

/// Two seconds of the v = 0.3, omega = 0.78 scenario from its first turn, at 30 Hz, in memory.
struct RenderedClip {
  Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  std::vector<RgbdFrame> frames;
  std::vector<Eigen::Matrix3d> R_prev_cur;
  std::vector<Eigen::Isometry3d> T_map_camera;  ///< Ground truth.
  RenderedClip() {
    const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
    const Scene scene(sc.world);
    const Eigen::Matrix3d R_cam_base = sc.robot.T_base_camera.linear().transpose();
    Eigen::Matrix3d R_prev = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 60; ++k) {
      const KinematicState s = gt.at(10.0 + k / 30.0);
      const Eigen::Isometry3d T = T_map_base(s) * sc.robot.T_base_camera;
      const CleanRender clean = render_clean(scene, sc.robot.camera, T, sc.camera);
      const CameraFrame f = make_sensor_frame(clean, sc.robot.camera, sc.camera, R_cam_base * Eigen::Vector3d(0, 0, s.w), 1, k);
      RgbdFrame rf;
      rf.t = s.t;
      rf.rgb = f.bgr;
      f.depth.convertTo(rf.depth, CV_32F, 1.0 / sc.robot.camera.depth_scale);
      frames.push_back(rf);
      R_prev_cur.push_back(R_prev.transpose() * T.linear());  // The exact rotation stands in for the gyro.
      T_map_camera.push_back(T);
      R_prev = T.linear();
    }
  }
};

}  // namespace

static void BM_VoTrackFrame(benchmark::State& state) {
  static const RenderedClip clip;
  VoOptions opt;
  opt.max_features = static_cast<int>(state.range(0));
  std::size_t k = 0;
  auto odo = std::make_unique<RgbdOdometry>(clip.sc.robot.camera, clip.sc.robot.T_base_camera, opt);
  int inliers = 0, lost = 0, pairs = 0;
  double err_sum = 0.0;
  Eigen::Isometry3d T_prev = Eigen::Isometry3d::Identity();
  for (auto _ : state) {
    if (k == clip.frames.size()) {
      state.PauseTiming();
      odo = std::make_unique<RgbdOdometry>(clip.sc.robot.camera, clip.sc.robot.T_base_camera, opt);
      k = 0;
      state.ResumeTiming();
    }
    const VoStep s = odo->track(clip.frames[k], k ? &clip.R_prev_cur[k] : nullptr);
    inliers += s.inliers;
    lost += s.status == VoStatus::kLost;
    if (k > 0 && s.status == VoStatus::kTracked) {
      // Frame-to-frame motion error against the truth, camera frames.
      const Eigen::Isometry3d& T_bc = clip.sc.robot.T_base_camera;
      const Eigen::Isometry3d d_vo = T_bc.inverse() * T_prev.inverse() * s.T_odom_base * T_bc;
      const Eigen::Isometry3d d_gt = clip.T_map_camera[k - 1].inverse() * clip.T_map_camera[k];
      err_sum += (d_gt.inverse() * d_vo).translation().norm();
      ++pairs;
    }
    T_prev = s.T_odom_base;
    ++k;
  }
  state.counters["pair_error_mm"] = pairs ? 1e3 * err_sum / pairs : 0.0;
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["mean_inliers"] = static_cast<double>(inliers) / state.iterations();
  state.counters["lost"] = lost;
}
/// Arg: ORB features per frame.
BENCHMARK(BM_VoTrackFrame)->Arg(500)->Arg(1000)->Unit(benchmark::kMillisecond);

/// The alternative we measured before choosing: OpenCV contrib's dense RgbdOdometry, frame to frame.
static void BM_VoOpenCvRgbdOdometry(benchmark::State& state) {
  static const RenderedClip clip;
  const CameraIntrinsics& K = clip.sc.robot.camera;
  const cv::Mat Kcv = (cv::Mat_<float>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  cv::Ptr<cv::rgbd::RgbdOdometry> odo = cv::rgbd::RgbdOdometry::create(Kcv);
  std::vector<cv::Mat> grey(clip.frames.size());
  for (std::size_t i = 0; i < grey.size(); ++i) cv::cvtColor(clip.frames[i].rgb, grey[i], cv::COLOR_BGR2GRAY);
  std::size_t k = 1;
  int pairs = 0, failed = 0;
  double err_sum = 0.0;
  for (auto _ : state) {
    if (k == clip.frames.size()) k = 1;
    cv::Mat Rt;
    const bool ok = odo->compute(grey[k - 1], clip.frames[k - 1].depth, cv::Mat(), grey[k], clip.frames[k].depth, cv::Mat(), Rt);
    if (ok) {
      // Rt maps points of the source (previous) frame into the destination: T_cur_prev.
      Eigen::Matrix4d M;
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) M(r, c) = Rt.at<double>(r, c);
      }
      const Eigen::Isometry3d d_vo(M.inverse());
      const Eigen::Isometry3d d_gt = clip.T_map_camera[k - 1].inverse() * clip.T_map_camera[k];
      err_sum += (d_gt.inverse() * d_vo).translation().norm();
      ++pairs;
    } else {
      ++failed;
    }
    ++k;
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["pair_error_mm"] = pairs ? 1e3 * err_sum / pairs : 0.0;
  state.counters["failed"] = failed;
}
BENCHMARK(BM_VoOpenCvRgbdOdometry)->Unit(benchmark::kMillisecond);

}  // namespace fusionmap
