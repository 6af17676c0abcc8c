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

VoRun run_vo(const RgbdSequence& seq, const Calibration& calib, const std::vector<ImuSample>& imu,
             const VoOptions& opt, const std::function<void(int, int)>& progress) {
  VoRun run;
  run.frames = static_cast<int>(seq.frames.size());
  const Eigen::Matrix3d R_camera_imu = calib.T_base_camera.linear().transpose() * calib.T_base_imu.linear();
  const GyroPrior gyro(imu, R_camera_imu, opt.gyro_bias_rest_s);
  run.gyro_prior = opt.use_gyro_prior && !gyro.empty();
  RgbdOdometry odo(seq.intrinsics, calib.T_base_camera, opt);
  const double min_gap = opt.max_rate_hz > 0 ? 1.0 / opt.max_rate_hz : 0.0;
  bool have_prev = false;
  double t_prev = 0.0;
  for (int k = 0; k < run.frames; ++k) {
    const RgbdEntry& e = seq.frames[k];
    if (have_prev && e.t - t_prev < min_gap - 1e-9) {
      ++run.skipped_for_rate;
      continue;
    }
    auto t0 = std::chrono::steady_clock::now();
    RgbdFrame f;
    const FrameLoad load = load_frame(e, seq.depth_scale, f);
    run.load_seconds += seconds_since(t0);
    if (!load.ok) {
      ++run.bad_frames;
      if (run.bad_frame_reasons.size() < 20) run.bad_frame_reasons.push_back(load.reason);
      continue;
    }
    if (f.rgb.cols != seq.intrinsics.width || f.rgb.rows != seq.intrinsics.height) {
      ++run.bad_frames;
      if (run.bad_frame_reasons.size() < 20) {
        run.bad_frame_reasons.push_back(fmt::format("{}: {}x{} but the intrinsics are for {}x{}", e.rgb_path, f.rgb.cols,
                                                    f.rgb.rows, seq.intrinsics.width, seq.intrinsics.height));
      }
      continue;
    }
    Eigen::Matrix3d R_prev_cur;
    const bool prior = run.gyro_prior && have_prev && gyro.rotation(t_prev, e.t, R_prev_cur);
    t0 = std::chrono::steady_clock::now();
    VoStep step = odo.track(f, prior ? &R_prev_cur : nullptr);
    run.track_seconds += seconds_since(t0);
    if (step.status == VoStatus::kLost) ++(have_prev ? run.losses : run.lost_before_init);
    if (step.new_keyframe) ++run.keyframes;
    if (step.status != VoStatus::kLost || have_prev) {
      have_prev = true;
      t_prev = e.t;
    }
    run.steps.push_back(step);
    if (progress && (k % 100 == 0 || k + 1 == run.frames)) progress(k + 1, run.frames);
  }
  return run;
}

Trajectory vo_trajectory(const VoRun& run) {
  Trajectory traj;
  for (const VoStep& s : run.steps) {
    if (s.status == VoStatus::kLost) continue;
    StampedPose p;
    p.t = s.t;
    p.p = s.T_odom_base.translation();
    p.q = Eigen::Quaterniond(s.T_odom_base.linear()).normalized();
    traj.push_back(p);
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
