// Visual odometry at 640x480: our tracker (ORB, guided matching, PnP) against OpenCV contrib's dense
// rgbd::RgbdOdometry, on rendered frames of a paper scenario held in memory (decoding excluded; the
// `fusionmap vo` summary reports decoding separately). Goal: 30 fps or more.
//
// The comparison is kept fair: both get the same rotation prior, the dataset's noisy gyro turned
// into a frame-to-frame rotation exactly as `fusionmap vo` does it (never the true rotation, which
// would also turn our 2-degree gyro gate into an outlier filter fed by the truth); both use the same
// depth range (VoOptions); both carry state from frame to frame (our keyframe, OpenCV's previous
// OdometryFrame with its pyramids); both are timed on the same clip in the same benchmark
// iteration, so the VM's drifting speed hits both alike. Every pair of the clip is scored, and a
// lost pair is counted, never dropped from the tally silently.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "sim/camera_sim.hpp"
#include "sim/camera_writer.hpp"
#include "sim/simulator.hpp"
#include "vo/gyro_prior.hpp"
#include "vo/rgbd_odometry.hpp"

namespace fusionmap {

namespace {

constexpr std::size_t kClipFrames = 60;
constexpr std::size_t kLeadFrames = 24;  ///< The clip starts 0.8 s before the robot first drives into an arc.
constexpr double kFrameRate_hz = 30.0;
constexpr std::size_t kTruthPerFrame = 10;  ///< Ground-truth samples per frame: frame stamps are sample stamps.
constexpr uint64_t kSeed = 1;

/// The scenario with its ground truth sampled at the frame stamps (a multiple of 30 Hz).
Scenario clip_scenario() {
  Scenario sc = load_scenario(resolve_scenario("paper_v030_w078"));
  sc.groundtruth_rate_hz = kFrameRate_hz * kTruthPerFrame;
  return sc;
}

/// The first frame at which the robot drives along an arc (turning while moving, not in place).
/// The clip is anchored to it rather than to a time, so it stays in a turn if the path's timing
/// changes (10 s in, as in the scenario today).
std::size_t first_arc_frame(const Dataset& d) {
  for (std::size_t i = 0; i < d.groundtruth_twist.size(); i += kTruthPerFrame) {
    const BodyTwist& tw = d.groundtruth_twist[i];
    if (std::abs(tw.wz) >= 0.1 && tw.vx >= 0.03) return i / kTruthPerFrame;
  }
  throw Error("bench_vo: the scenario never drives an arc");
}

/// The camera's rotation between consecutive frame stamps from the simulated (noisy, biased) gyro,
/// the way vo_runner.cpp does it: GyroPrior over the whole IMU stream (its bias is the mean over
/// the opening rest), rotated into the camera frame by the calibration's extrinsics.
std::vector<Eigen::Matrix3d> gyro_rotations(const Dataset& d, const std::vector<double>& stamps) {
  const Calibration& c = d.calibration;
  const Eigen::Matrix3d R_camera_imu = c.T_base_camera.linear().transpose() * c.T_base_imu.linear();
  const GyroPrior gyro(d.imu, R_camera_imu, VoOptions{}.gyro_bias_rest_s);
  std::vector<Eigen::Matrix3d> R(stamps.size(), Eigen::Matrix3d::Identity());
  for (std::size_t k = 1; k < stamps.size(); ++k) {
    if (!gyro.rotation(stamps[k - 1], stamps[k], R[k])) throw Error("bench_vo: the gyro does not cover the clip");
  }
  return R;
}

/// One sensor frame (colour, depth in metres, motion blur from the camera's twist) at a pose,
/// rendered with the exact camera.
RgbdFrame render_frame(const Scenario& sc, const Scene& scene, const Eigen::Isometry3d& T_map_camera,
                       const CameraTwist& twist, double t, int index) {
  const CleanRender clean = render_clean(scene, sc.robot.camera, T_map_camera, sc.camera);
  const CameraFrame f = make_sensor_frame(clean, sc.robot.camera, sc.camera, twist, kSeed, index);
  RgbdFrame rf;
  rf.t = t;
  rf.rgb = f.bgr;
  f.depth.convertTo(rf.depth, CV_32F, 1.0 / sc.robot.camera.depth_scale);
  return rf;
}

/// Two seconds of the v = 0.3, omega = 0.78 scenario, 30 Hz, in memory: the end of the first
/// straight and the start of the first arc. The poses come from the simulated dataset's own ground
/// truth, so the frames, the gyro and the truth are one run of the robot.
struct RenderedClip {
  Scenario sc = clip_scenario();
  Calibration calib;                            ///< The dataset's (factory) calibration: what both methods get.
  std::vector<RgbdFrame> frames;
  std::vector<Eigen::Matrix3d> R_gyro;          ///< [k]: camera k in camera k-1 from the gyro ([0] unused).
  std::vector<Eigen::Isometry3d> T_map_camera;  ///< Ground truth.
  RenderedClip() {
    const Dataset d = simulate(sc, kSeed).dataset;
    calib = d.calibration;
    const Scene scene(sc.world);
    const Eigen::Isometry3d& T_bc = sc.robot.T_base_camera;  // The true extrinsic renders.
    const std::size_t first = std::max(first_arc_frame(d), kLeadFrames) - kLeadFrames;
    std::vector<double> stamps;
    for (std::size_t k = 0; k < kClipFrames; ++k) {
      const std::size_t i = (first + k) * kTruthPerFrame;
      T_map_camera.push_back(d.groundtruth.at(i).T() * T_bc);
      stamps.push_back(d.groundtruth[i].t);
      const Eigen::Vector3d w_base(0, 0, d.groundtruth_twist.at(i).wz);
      const Eigen::Vector3d v_base = Eigen::Vector3d(d.groundtruth_twist[i].vx, 0, 0) + w_base.cross(T_bc.translation());
      const Eigen::Matrix3d R_camera_base = T_bc.linear().transpose();
      const CameraTwist twist{R_camera_base * v_base, R_camera_base * w_base};
      frames.push_back(render_frame(sc, scene, T_map_camera.back(), twist, stamps.back(), static_cast<int>(k)));
    }
    R_gyro = gyro_rotations(d, stamps);
  }
};

const RenderedClip& clip() {
  static const RenderedClip c;  // Rendered once, shared by every benchmark here.
  return c;
}

/// Accuracy and time of one method over whole clips.
struct Tally {
  int pairs = 0, lost = 0;
  double t_err_sum_m = 0.0, r_err_sum_rad = 0.0;
  int frames = 0;
  double wall_s = 0.0, cpu_s = 0.0;

  /// `d_vo`: the estimated motion of camera k in camera k-1; `ok` false when the method lost it.
  void add_pair(const RenderedClip& c, std::size_t k, bool ok, const Eigen::Isometry3d& d_vo) {
    ++pairs;
    if (!ok) {
      ++lost;
      return;
    }
    const Eigen::Isometry3d d_gt = c.T_map_camera[k - 1].inverse() * c.T_map_camera[k];
    const Eigen::Isometry3d e = d_gt.inverse() * d_vo;
    t_err_sum_m += e.translation().norm();
    r_err_sum_rad += Eigen::AngleAxisd(e.linear()).angle();
  }
};

/// Wall and process CPU time (all threads) of a stretch of work, added to a Tally when it ends. CPU
/// time too, because on a shared machine the wall clock also counts waiting for a core.
class Stopwatch {
 public:
  explicit Stopwatch(Tally& t) : tally_(t), wall0_(std::chrono::steady_clock::now()), cpu0_(cpu_now()) {}
  ~Stopwatch() {
    tally_.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    tally_.cpu_s += cpu_now() - cpu0_;
  }

 private:
  static double cpu_now() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  Tally& tally_;
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_;
};

/// OpenCV's thread count for one benchmark (1, or <= 0 for OpenCV's default: every core), restored
/// after. Both methods run on it: ours through ORB, cvtColor and solvePnPRansac.
class CvThreads {
 public:
  explicit CvThreads(int n) : saved_(cv::getNumThreads()) { cv::setNumThreads(n >= 1 ? n : -1); }
  ~CvThreads() { cv::setNumThreads(saved_); }

 private:
  int saved_;
};

/// Ours over the whole clip, from a fresh tracker, with the gyro rotation as `fusionmap vo` gives it.
void run_ours(const RenderedClip& c, const VoOptions& opt, Tally& tally) {
  const Eigen::Isometry3d& T_bc = c.calib.T_base_camera;
  RgbdOdometry odo(c.calib.camera, T_bc, opt);
  Eigen::Isometry3d T_odom_base_prev = Eigen::Isometry3d::Identity();
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    VoStep s;
    {
      const Stopwatch sw(tally);
      s = odo.track(c.frames[k], k ? &c.R_gyro[k] : nullptr);
    }
    // After a loss the tracker restarts from the predicted pose it returned, so that pose is the
    // reference of the next pair.
    const Eigen::Isometry3d d_vo = (T_odom_base_prev * T_bc).inverse() * s.T_odom_base * T_bc;
    if (k > 0) tally.add_pair(c, k, s.status == VoStatus::kTracked, d_vo);
    T_odom_base_prev = s.T_odom_base;
  }
  tally.frames += static_cast<int>(c.frames.size());
}

/// Rt maps points of the source (previous) camera into the destination (current) one: T_cur_prev
/// (checked on this clip: Rt agrees with the true T_cur_prev to about 1 mm, its inverse does not).
/// Rotation only: the gyro is the sensor both share; our translation prediction (constant
/// velocity) is part of our tracker, not an input.
cv::Mat init_rt_from_gyro(const Eigen::Matrix3d& R_prev_cur) {
  cv::Mat Rt = cv::Mat::eye(4, 4, CV_64F);
  const Eigen::Matrix3d R_cur_prev = R_prev_cur.transpose();
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) Rt.at<double>(r, col) = R_cur_prev(r, col);
  }
  return Rt;
}

Eigen::Isometry3d isometry_from_rt(const cv::Mat& Rt) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) M(r, col) = Rt.at<double>(r, col);
  }
  return Eigen::Isometry3d(M);
}

cv::Ptr<cv::rgbd::RgbdOdometry> make_opencv_odometry(const CameraIntrinsics& K, const VoOptions& opt) {
  const cv::Mat Kcv = (cv::Mat_<float>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  return cv::rgbd::RgbdOdometry::create(Kcv, static_cast<float>(opt.min_depth_m), static_cast<float>(opt.max_depth_m));
}

/// OpenCV's RgbdOdometry over the whole clip, frame to frame, seeded with the gyro rotation. The
/// previous OdometryFrame is kept, so each call builds only the new frame's pyramids (as a tracker
/// would run); the grey conversion is timed, as it is inside our track().
void run_opencv(const RenderedClip& c, const VoOptions& opt, Tally& tally) {
  const cv::Ptr<cv::rgbd::RgbdOdometry> odo = make_opencv_odometry(c.calib.camera, opt);
  cv::Ptr<cv::rgbd::OdometryFrame> prev;
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    bool ok = false;
    cv::Mat Rt;
    {
      const Stopwatch sw(tally);
      cv::Mat grey;
      cv::cvtColor(c.frames[k].rgb, grey, cv::COLOR_BGR2GRAY);
      cv::Ptr<cv::rgbd::OdometryFrame> cur = cv::rgbd::OdometryFrame::create(grey, c.frames[k].depth);
      if (k == 0) {
        odo->prepareFrameCache(cur, cv::rgbd::OdometryFrame::CACHE_SRC);
      } else {
        ok = odo->compute(prev, cur, Rt, init_rt_from_gyro(c.R_gyro[k]));
      }
      prev = cur;
    }
    if (k > 0) tally.add_pair(c, k, ok, ok ? isometry_from_rt(Rt).inverse() : Eigen::Isometry3d::Identity());
  }
  tally.frames += static_cast<int>(c.frames.size());
}

/// Counters of one method, prefixed: fps and ms per frame (wall clock), CPU ms per frame (all
/// threads), mean translation and rotation error per tracked pair, and lost pairs per clip.
void report(benchmark::State& state, const std::string& prefix, const Tally& t) {
  const double tracked = std::max(1, t.pairs - t.lost);
  state.counters[prefix + "fps"] = t.frames / t.wall_s;
  state.counters[prefix + "ms"] = 1e3 * t.wall_s / t.frames;
  state.counters[prefix + "cpu_ms"] = 1e3 * t.cpu_s / t.frames;
  state.counters[prefix + "t_err_mm"] = 1e3 * t.t_err_sum_m / tracked;
  state.counters[prefix + "r_err_deg"] = t.r_err_sum_rad / tracked * 180.0 / M_PI;
  state.counters[prefix + "lost"] = static_cast<double>(t.lost) / static_cast<double>(state.iterations());
}

}  // namespace

/// Ours against OpenCV, each iteration both over the whole clip (59 pairs), back to back. Arg:
/// OpenCV threads, 1 (one core) or 0 (OpenCV's default, every core). The time column is both
/// methods together; the per-method figures are the counters (ours_*, cv_*).
static void BM_VoOursVsOpenCv(benchmark::State& state) {
  const RenderedClip& c = clip();
  const CvThreads threads(static_cast<int>(state.range(0)));
  const VoOptions opt;
  Tally ours, cv;
  for (auto _ : state) {
    run_ours(c, opt, ours);
    run_opencv(c, opt, cv);
  }
  report(state, "ours_", ours);
  report(state, "cv_", cv);
  state.counters["pairs"] = static_cast<double>(ours.pairs) / static_cast<double>(state.iterations());
  state.SetLabel(state.range(0) == 1 ? "one core" : "all cores");
}
BENCHMARK(BM_VoOursVsOpenCv)->ArgName("threads")->Arg(1)->Arg(0)->Iterations(3)->Unit(benchmark::kMillisecond);

/// Ours alone, by ORB features per frame, on one core (the same clip, prior and scoring).
static void BM_VoTrackFrame(benchmark::State& state) {
  const RenderedClip& c = clip();
  const CvThreads threads(1);
  VoOptions opt;
  opt.max_features = static_cast<int>(state.range(0));
  Tally ours;
  for (auto _ : state) run_ours(c, opt, ours);
  report(state, "", ours);
}
BENCHMARK(BM_VoTrackFrame)->Arg(500)->Arg(1000)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace fusionmap
