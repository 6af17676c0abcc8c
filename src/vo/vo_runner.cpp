#include "vo/vo_runner.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <filesystem>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/trajectory_io.hpp"
#include "io/vo_file.hpp"
#include "vo/gyro_prior.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

RgbdSequence read_rgbd_sequence(const std::string& dir) {
  if (fs::exists(fs::path(dir) / "rgb.txt")) return read_tum_rgbd(dir);
  if (fs::exists(fs::path(dir) / "rgbd.match")) return read_open3d_rgbd(dir);
  throw Error(fmt::format("{}: no RGB-D sequence (expected rgb.txt and depth.txt, or rgbd.match)", dir));
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

VoStream::VoStream(const CameraIntrinsics& K, const Calibration& calib, const VoOptions& opt)
    : K_(K), odo_(K, calib.T_base_camera, opt), min_gap_(opt.max_rate_hz > 0 ? 1.0 / opt.max_rate_hz : 0.0) {}

void VoStream::process(const RgbdEntry& e, double depth_scale, const GyroPrior* gyro) {
  ++run_.frames;
  if (have_prev_ && e.t - t_prev_ < min_gap_ - 1e-9) {
    ++run_.skipped_for_rate;
    return;
  }
  auto t0 = std::chrono::steady_clock::now();
  RgbdFrame f;
  const FrameLoad load = load_frame(e, depth_scale, f);
  run_.load_seconds += seconds_since(t0);
  if (!load.ok) {
    ++run_.bad_frames;
    if (run_.bad_frame_reasons.size() < 20) run_.bad_frame_reasons.push_back(load.reason);
    return;
  }
  if (f.rgb.cols != K_.width || f.rgb.rows != K_.height) {
    ++run_.bad_frames;
    if (run_.bad_frame_reasons.size() < 20) {
      run_.bad_frame_reasons.push_back(
          fmt::format("{}: {}x{} but the intrinsics are for {}x{}", e.rgb_path, f.rgb.cols, f.rgb.rows, K_.width, K_.height));
    }
    return;
  }
  Eigen::Matrix3d R_prev_cur;
  const bool prior = gyro && !gyro->empty() && have_prev_ && gyro->rotation(t_prev_, e.t, R_prev_cur);
  t0 = std::chrono::steady_clock::now();
  VoStep step = odo_.track(f, prior ? &R_prev_cur : nullptr);
  run_.track_seconds += seconds_since(t0);
  if (step.status == VoStatus::kLost) ++(have_prev_ ? run_.losses : run_.lost_before_init);
  if (step.new_keyframe) ++run_.keyframes;
  if (step.status != VoStatus::kLost || have_prev_) {
    have_prev_ = true;
    t_prev_ = e.t;
  }
  run_.steps.push_back(step);
}

GyroPrior camera_gyro_prior(const Calibration& calib, const std::vector<ImuSample>& imu, const VoOptions& opt) {
  const Eigen::Matrix3d R_camera_imu = calib.T_base_camera.linear().transpose() * calib.T_base_imu.linear();
  return GyroPrior(imu, R_camera_imu, opt.gyro_bias_rest_s);
}

VoRun run_vo(const RgbdSequence& seq, const Calibration& calib, const std::vector<ImuSample>& imu,
             const VoOptions& opt, const std::function<void(int, int)>& progress) {
  const GyroPrior gyro = camera_gyro_prior(calib, imu, opt);
  const bool use_gyro = opt.use_gyro_prior && !gyro.empty();
  VoStream stream(seq.intrinsics, calib, opt);
  const int n = static_cast<int>(seq.frames.size());
  for (int k = 0; k < n; ++k) {
    stream.process(seq.frames[k], seq.depth_scale, use_gyro ? &gyro : nullptr);
    if (progress && (k % 100 == 0 || k + 1 == n)) progress(k + 1, n);
  }
  VoRun run = std::move(stream.run());
  run.gyro_prior = use_gyro;
  return run;
}

Trajectory vo_trajectory(const VoRun& run) {
  Trajectory traj;
  for (const VoStep& s : run.steps) {
    if (s.status == VoStatus::kLost) continue;
    traj.push_back(StampedPose::at(s.t, s.T_odom_base));
  }
  return traj;
}

void write_vo(const std::string& tum_path, const VoRun& run) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "{}\n", fmt::join(vo_csv_columns(), ","));
  for (const VoStep& s : run.steps) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{},{},{},{},{:.3f},{},{}", s.t, vo_status_name(s.status), s.features,
                   s.matches, s.inliers, s.rmse_px, s.keyframe_id, s.new_keyframe ? 1 : 0);
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) fmt::format_to(std::back_inserter(b), ",{:.6e}", s.covariance(i, j));
    }
    fmt::format_to(std::back_inserter(b), "\n");
  }
  write_tum(tum_path, vo_trajectory(run));
  write_text_file(vo_csv_path(tum_path), fmt::to_string(b));
}

}  // namespace fusionmap
