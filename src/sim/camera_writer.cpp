#include "sim/camera_writer.hpp"

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "core/error.hpp"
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

void write_image(const fs::path& path, const cv::Mat& img, const std::vector<int>& jpeg_params) {
  if (jpeg_params.empty()) return write_png_fast(path.string(), img);
  if (!cv::imwrite(path.string(), img, jpeg_params)) throw Error(fmt::format("{}: could not write the image", path.string()));
}

std::string list_file(const char* what, const std::vector<double>& t, const std::vector<std::string>& names) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "# {} images (fusionmap simulate)\n# timestamp filename\n", what);
  for (std::size_t i = 0; i < t.size(); ++i) fmt::format_to(std::back_inserter(b), "{:.6f} {}\n", t[i], names[i]);
  return fmt::to_string(b);
}

}  // namespace

CameraWriteStats write_camera_stream(const Scenario& sc, uint64_t seed, const std::string& dir, int threads,
                                     const ProgressFn& progress, double render_from_s) {
  const fs::path root(dir);
  fs::create_directories(root / "rgb");
  fs::create_directories(root / "depth");
  const GroundTruth gt = scenario_ground_truth(sc, seed);
  const Scene scene(sc.world);
  const CameraIntrinsics& K = sc.robot.camera;
  const CameraSimOptions& opt = sc.camera;
  const std::vector<double> stamps = camera_stamps(sc);
  const int n = static_cast<int>(stamps.size());
  std::vector<std::string> rgb_names(n), depth_names(n);
  for (int k = 0; k < n; ++k) {
    rgb_names[k] = fmt::format("rgb/{:.6f}.{}", stamps[k], opt.rgb_format);
    depth_names[k] = fmt::format("depth/{:.6f}.png", stamps[k]);
  }
  // JPEG through OpenCV; PNG (empty parameters) through the fast libpng writer.
  const std::vector<int> rgb_params =
      opt.rgb_format == "jpg" ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, opt.jpeg_quality} : std::vector<int>{};
  const std::vector<int> depth_params{};
  const Eigen::Matrix3d R_camera_base = sc.robot.T_base_camera.linear().transpose();

  int first = 0;
  while (first < n && stamps[first] < render_from_s - 1e-9) ++first;
  for (int k = 0; k < first; ++k) {
    if (!fs::exists(root / rgb_names[k]) || !fs::exists(root / depth_names[k])) {
      throw Error(fmt::format("{}: continuing the camera stream from {:.3f} s, but frame {} ({}) was never rendered",
                              dir, render_from_s, k, rgb_names[k]));
    }
  }
  std::atomic<int> next{first}, done{0};
  std::vector<double> valid(n, 0.0);
  std::mutex mutex;
  std::exception_ptr failure;
  auto worker = [&]() {
    try {
      for (int k = next++; k < n; k = next++) {
        const KinematicState s = gt.at(stamps[k]);
        const Eigen::Isometry3d T_map_camera = T_map_base(s) * sc.robot.T_base_camera;
        const CleanRender clean = render_clean(scene, K, T_map_camera, opt);
        // The camera centre's velocity: base_link's forward speed plus the yaw rate times the lever arm.
        const Eigen::Vector3d omega_base(0, 0, s.w);
        const Eigen::Vector3d v_base = Eigen::Vector3d(s.v, 0, 0) + omega_base.cross(sc.robot.T_base_camera.translation());
        const CameraTwist twist{R_camera_base * v_base, R_camera_base * omega_base};
        const CameraFrame f = make_sensor_frame(clean, K, opt, twist, seed, k);
        write_image(root / rgb_names[k], f.bgr, rgb_params);
        write_image(root / depth_names[k], f.depth, depth_params);
        valid[k] = static_cast<double>(cv::countNonZero(f.depth)) / (f.depth.rows * f.depth.cols);
        const int d = ++done;
        if (progress && (d % 30 == 0 || d == n - first)) {
          std::lock_guard<std::mutex> lock(mutex);
          progress(d, n - first);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
      next = n;
    }
  };
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  write_text_file((root / "rgb.txt").string(), list_file("colour", stamps, rgb_names));
  write_text_file((root / "depth.txt").string(), list_file("depth", stamps, depth_names));
  CameraWriteStats st;
  st.frames = n - first;
  for (int k = first; k < n; ++k) st.valid_depth_fraction += valid[k] / std::max(1, n - first);
  return st;
}

}  // namespace fusionmap
