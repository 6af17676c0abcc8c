#include "sim/camera_sim.hpp"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace fusionmap {

void CameraSimOptions::validate(const std::string& where) const {
  auto positive = [&](double v, const char* key) {
    if (!(v > 0)) throw ConfigError(where, fmt::format("sensors.camera.{}", key), "must be > 0");
  };
  auto probability = [&](double v, const char* key) {
    if (!(v >= 0 && v <= 1)) throw ConfigError(where, fmt::format("sensors.camera.{}", key), "must be in [0, 1]");
  };
  positive(rate_hz, "rate_hz");
  if (!(exposure_s >= 0 && exposure_s < 1.0 / rate_hz)) {
    throw ConfigError(where, "sensors.camera.exposure_s", "must be >= 0 and shorter than the frame period");
  }
  positive(depth_min_m, "depth_min_m");
  if (!(depth_max_m > depth_min_m)) throw ConfigError(where, "sensors.camera.depth_max_m", "must exceed depth_min_m");
  if (!(depth_subpixel >= 0)) throw ConfigError(where, "sensors.camera.depth_subpixel", "must be >= 0");
  positive(depth_focal_px, "depth_focal_px");
  positive(stereo_baseline_m, "stereo_baseline_m");
  positive(edge_jump_ratio, "edge_jump_ratio");
  probability(edge_invalid_prob, "edge_invalid_prob");
  probability(depth_dropout_prob, "depth_dropout_prob");
  if (!(rgb_noise_sigma >= 0)) throw ConfigError(where, "sensors.camera.rgb_noise_sigma", "must be >= 0");
  if (!(ambient >= 0 && diffuse >= 0)) throw ConfigError(where, "sensors.camera.ambient", "lighting shares must be >= 0");
  if (rgb_format != "png" && rgb_format != "jpg") throw ConfigError(where, "sensors.camera.rgb_format", "must be png or jpg");
  if (jpeg_quality < 1 || jpeg_quality > 100) throw ConfigError(where, "sensors.camera.jpeg_quality", "must be in [1, 100]");
}

CleanRender render_clean(const Scene& scene, const CameraIntrinsics& K, const Eigen::Isometry3d& T_map_camera,
                         const CameraSimOptions& opt) {
  CleanRender out;
  out.radiance.create(K.height, K.width, CV_32FC3);
  out.depth_m.create(K.height, K.width, CV_32FC1);
  const Eigen::Matrix3d R = T_map_camera.linear();
  const Eigen::Vector3d o = T_map_camera.translation();
  const std::vector<TextureSampler>& tex = scene.textures();
  const Scene::Eye eye = scene.eye(o);
  for (int v = 0; v < K.height; ++v) {
    auto* rad = out.radiance.ptr<cv::Vec3f>(v);
    auto* dep = out.depth_m.ptr<float>(v);
    for (int u = 0; u < K.width; ++u) {
      // A ray with unit z in the optical frame: its parameter t at the hit is the depth Z.
      const Eigen::Vector3d ray_cam((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d d = R * ray_cam;
      SurfaceHit hit;
      if (!scene.intersect(eye, d, hit)) {
        rad[u] = cv::Vec3f(0, 0, 0);
        dep[u] = 0.0f;
        continue;
      }
      const Eigen::Vector3d p = o + hit.t * d;
      const double d_norm = d.norm();
      const double range = hit.t * d_norm;
      const double cos_view = std::max(0.05, std::abs(hit.n_in_map.dot(d)) / d_norm);
      const double footprint = range / (K.fx * cos_view);
      const Eigen::Vector3f a = tex[hit.texture].albedo(hit.uv_m.x(), hit.uv_m.y(), footprint);
      const Eigen::Vector3d to_light = scene.light_in_map() - p;
      const double cos_light = std::max(0.0, hit.n_in_map.dot(to_light) / to_light.norm());
      const auto light = static_cast<float>(opt.ambient + opt.diffuse * cos_light);
      rad[u] = cv::Vec3f(a.x() * light, a.y() * light, a.z() * light);
      dep[u] = static_cast<float>(hit.t);
    }
  }
  return out;
}

namespace {

/// Box blur along one image axis over a fractional length, in place.
void motion_blur(cv::Mat& img, double length_px, bool horizontal) {
  if (length_px < 0.5) return;
  const int half = static_cast<int>(std::ceil((length_px - 1.0) / 2.0));
  const int n = 2 * half + 1;
  cv::Mat k(1, n, CV_32F, cv::Scalar(1.0f));
  const double edge = (length_px - (n - 2)) / 2.0;  // Weight of each end tap, so the taps sum to the length.
  if (n > 1) {
    k.at<float>(0, 0) = static_cast<float>(edge);
    k.at<float>(0, n - 1) = static_cast<float>(edge);
  }
  k /= cv::sum(k)[0];
  cv::Mat out;
  cv::filter2D(img, out, -1, horizontal ? k : k.t(), cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  img = out;
}

/// True when a 4-neighbour is nearer by more than `ratio` of its depth: this pixel is then on the
/// far side of a depth edge, where one of the stereo pair's views is occluded.
bool far_side_of_edge(const cv::Mat& z, int v, int u, double ratio) {
  const float* row = z.ptr<float>(v);
  const float c = row[u];
  auto nearer = [&](float n) { return c - n > ratio * n; };
  if (u > 0 && nearer(row[u - 1])) return true;
  if (u + 1 < z.cols && nearer(row[u + 1])) return true;
  if (v > 0 && nearer(z.ptr<float>(v - 1)[u])) return true;
  if (v + 1 < z.rows && nearer(z.ptr<float>(v + 1)[u])) return true;
  return false;
}

/// Approximately standard normal from 16 random bits x 4 (Irwin-Hall sum of four uniforms,
/// rescaled to unit variance): cheap enough for 10^6 colour samples per frame.
double approx_normal(uint64_t bits) {
  const double sum = static_cast<double>(bits & 0xffff) + static_cast<double>((bits >> 16) & 0xffff) +
                     static_cast<double>((bits >> 32) & 0xffff) + static_cast<double>(bits >> 48);
  return (sum / 65536.0 - 2.0) * 1.7320508075688772;
}

}  // namespace

CameraFrame make_sensor_frame(const CleanRender& clean, const CameraIntrinsics& K, const CameraSimOptions& opt,
                              const Eigen::Vector3d& omega_cam, uint64_t seed, int frame_index) {
  // Rotation about the optical y axis moves the image sideways at fx * omega, about x vertically.
  cv::Mat radiance = clean.radiance.clone();
  motion_blur(radiance, std::abs(omega_cam.y()) * K.fx * opt.exposure_s, true);
  motion_blur(radiance, std::abs(omega_cam.x()) * K.fy * opt.exposure_s, false);

  CameraFrame f;
  f.bgr.create(K.height, K.width, CV_8UC3);
  f.depth.create(K.height, K.width, CV_16UC1);
  const double max_units = 65535.0;
  for (int v = 0; v < K.height; ++v) {
    Rng rng(seed, fmt::format("camera/{}/{}", frame_index, v));
    const auto* rad = radiance.ptr<cv::Vec3f>(v);
    const auto* z = clean.depth_m.ptr<float>(v);
    auto* bgr = f.bgr.ptr<cv::Vec3b>(v);
    auto* dep = f.depth.ptr<uint16_t>(v);
    for (int u = 0; u < K.width; ++u) {
      for (int c = 0; c < 3; ++c) {
        const double x = rad[u][2 - c] + opt.rgb_noise_sigma * approx_normal(rng.next_u64());
        bgr[u][c] = static_cast<uint8_t>(std::clamp(x, 0.0, 1.0) * 255.0 + 0.5);  // Rounded: x >= 0.
      }
      const double zt = z[u];
      const double noise = rng.normal();
      const bool dropout = rng.uniform() < opt.depth_dropout_prob;
      const bool edge = far_side_of_edge(clean.depth_m, v, u, opt.edge_jump_ratio) && rng.uniform() < opt.edge_invalid_prob;
      const double zm = zt + opt.depth_sigma(zt) * noise;
      const double units = std::floor(zm * K.depth_scale + 0.5);
      const bool valid = zt >= opt.depth_min_m && zt <= opt.depth_max_m && !dropout && !edge && units >= 1 && units <= max_units;
      dep[u] = valid ? static_cast<uint16_t>(units) : 0;
    }
  }
  return f;
}

}  // namespace fusionmap
