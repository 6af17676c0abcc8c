#include "sim/camera_writer.hpp"

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "io/csv.hpp"
#include "io/png_writer.hpp"
#include "sim/camera_sim.hpp"
#include "sim/pose_helpers.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

std::vector<double> camera_stamps(const Scenario& sc) {
  std::vector<double> t;
  const int n = static_cast<int>(std::floor(sc.duration_s * sc.camera.rate_hz + 1e-9)) + 1;
  for (int k = 0; k < n; ++k) t.push_back(k / sc.camera.rate_hz);
  return t;
}

namespace {

void write_image(const fs::path& path, const cv::Mat& img, const std::vector<int>& jpeg_params, PngCompression png) {
  if (jpeg_params.empty()) return write_png_fast(path.string(), img, png);
  if (!cv::imwrite(path.string(), img, jpeg_params)) throw Error(fmt::format("{}: could not write the image", path.string()));
}

std::string list_file(const char* what, const std::vector<double>& t, const std::vector<std::string>& names) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "# {} images (fusionmap simulate)\n# timestamp filename\n", what);
  for (std::size_t i = 0; i < t.size(); ++i) fmt::format_to(std::back_inserter(b), "{:.6f} {}\n", t[i], names[i]);
  return fmt::to_string(b);
}

}  // namespace

CameraStream::CameraStream(const Scenario& sc, uint64_t seed, const std::string& dir, bool in_memory, PngCompression png)
    : sc_(sc), seed_(seed), root_(dir), gt_(scenario_ground_truth(sc, seed)), scene_(sc.world),
      stamps_(camera_stamps(sc)), in_memory_(in_memory), png_(png) {
  fs::create_directories(root_ / "rgb");
  fs::create_directories(root_ / "depth");
  const CameraSimOptions& opt = sc_.camera;
  for (double t : stamps_) {
    rgb_names_.push_back(fmt::format("rgb/{:.6f}.{}", t, opt.rgb_format));
    depth_names_.push_back(fmt::format("depth/{:.6f}.png", t));
  }
  // JPEG through OpenCV; PNG (empty parameters) through the fast libpng writer.
  if (opt.rgb_format == "jpg") rgb_params_ = {cv::IMWRITE_JPEG_QUALITY, opt.jpeg_quality};
}

CameraFrame CameraStream::render_frame(int k) const {
  const CameraIntrinsics& K = sc_.robot.camera;
  const Eigen::Matrix3d R_camera_base = sc_.robot.T_base_camera.linear().transpose();
  const KinematicState s = gt_.at(stamps_[k]);
  const Eigen::Isometry3d T_map_camera = T_map_base(s) * sc_.robot.T_base_camera;
  const CleanRender clean = render_clean(scene_, K, T_map_camera, sc_.camera);
  // The camera centre's velocity: base_link's forward speed plus the yaw rate times the lever arm.
  const Eigen::Vector3d omega_base(0, 0, s.w);
  const Eigen::Vector3d v_base = Eigen::Vector3d(s.v, 0, 0) + omega_base.cross(sc_.robot.T_base_camera.translation());
  const CameraTwist twist{R_camera_base * v_base, R_camera_base * omega_base};
  return make_sensor_frame(clean, K, sc_.camera, twist, seed_, k);
}

double CameraStream::render(int k) const {
  const CameraFrame f = render_frame(k);
  write_image(rgb_path(k), f.bgr, rgb_params_, png_);
  write_image(depth_path(k), f.depth, {}, png_);
  return static_cast<double>(cv::countNonZero(f.depth)) / (f.depth.rows * f.depth.cols);
}

void CameraStream::write_lists() const {
  write_text_file((root_ / "rgb.txt").string(), list_file("colour", stamps_, rgb_names_));
  write_text_file((root_ / "depth.txt").string(), list_file("depth", stamps_, depth_names_));
}

void CameraStream::check_index(const RgbdEntry& e) const {
  if (e.index < 0 || e.index >= size()) {
    throw Error(fmt::format("{}: frame index {} is not in this camera stream ({} frames)", e.rgb_path, e.index, size()));
  }
}

void CameraStream::ensure(const RgbdEntry& e) const {
  check_index(e);
  std::lock_guard<std::mutex> lock(mutex_);
  if (fs::exists(rgb_path(e.index)) && fs::exists(depth_path(e.index))) return;
  render(e.index);
  ++on_demand_;
}

bool CameraStream::provide(const RgbdEntry& e, cv::Mat& bgr, cv::Mat& depth_raw) const {
  if (!in_memory_) return false;
  check_index(e);
  if (sc_.camera.rgb_format != "png") {
    throw Error(fmt::format("{}: frames in memory are lossless; this stream's colour is {}", e.rgb_path,
                            sc_.camera.rgb_format));
  }
  CameraFrame f = render_frame(e.index);
  bgr = std::move(f.bgr);
  depth_raw = std::move(f.depth);
  ++on_demand_;
  return true;
}

RgbdSequence on_demand_sequence(const std::shared_ptr<const CameraStream>& stream, const std::string& dir) {
  stream->write_lists();
  RgbdSequence seq = read_tum_rgbd(dir);
  if (static_cast<int>(seq.frames.size()) != stream->size()) {
    throw Error(fmt::format("{}: {} frames listed, but the camera stream has {}", dir, seq.frames.size(), stream->size()));
  }
  for (int k = 0; k < stream->size(); ++k) {
    seq.frames[k].provider = stream;
    seq.frames[k].index = k;
  }
  return seq;
}

std::vector<double> render_frames(const CameraStream& stream, const std::vector<int>& ks, int threads,
                                  const ProgressFn& progress) {
  const int n = static_cast<int>(ks.size());
  std::vector<double> valid(n, 0.0);
  std::atomic<int> done{0};
  std::mutex mutex;
  parallel_for(n, threads, [&](int i) {
    valid[i] = stream.render(ks[i]);
    const int d = ++done;
    if (progress && (d % 30 == 0 || d == n)) {
      std::lock_guard<std::mutex> lock(mutex);
      progress(d, n);
    }
  });
  return valid;
}

CameraWriteStats write_camera_stream(const Scenario& sc, uint64_t seed, const std::string& dir, int threads,
                                     const ProgressFn& progress, double render_from_s, PngCompression png) {
  const CameraStream stream(sc, seed, dir, false, png);
  const int n = stream.size();
  int first = 0;
  while (first < n && stream.stamp(first) < render_from_s - 1e-9) ++first;
  for (int k = 0; k < first; ++k) {
    if (!fs::exists(stream.rgb_path(k)) || !fs::exists(stream.depth_path(k))) {
      throw Error(fmt::format("{}: continuing the camera stream from {:.3f} s, but frame {} ({}) was never rendered",
                              dir, render_from_s, k, stream.rgb_path(k).string()));
    }
  }
  std::vector<int> ks;
  for (int k = first; k < n; ++k) ks.push_back(k);
  const std::vector<double> valid = render_frames(stream, ks, threads, progress);

  stream.write_lists();
  CameraWriteStats st;
  st.frames = n - first;
  for (double v : valid) st.valid_depth_fraction += v / std::max(1, n - first);
  return st;
}

}  // namespace fusionmap
