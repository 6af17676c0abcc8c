#include "sim/camera_sim.hpp"

#include <fmt/format.h>

#include <algorithm>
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
  auto small = [&](double v, double max, const char* key) {
    if (!(v >= 0 && v <= max)) throw ConfigError(where, fmt::format("sensors.camera.{}", key), fmt::format("must be in [0, {}]", max));
  };
  small(calib_focal_error, 0.1, "calib_focal_error");
  small(calib_principal_error, 0.1, "calib_principal_error");
  small(calib_rotation_error_deg, 10.0, "calib_rotation_error_deg");
  small(calib_translation_error_m, 0.1, "calib_translation_error_m");
  small(gain_step_std, 0.5, "gain_step_std");
  positive(gain_period_s, "gain_period_s");
  small(flicker_amplitude, 1.0, "flicker_amplitude");
  positive(flicker_hz, "flicker_hz");
  small(depth_correlated_ratio, 10.0, "depth_correlated_ratio");
  if (depth_correlated_cell_px < 2) throw ConfigError(where, "sensors.camera.depth_correlated_cell_px", "must be >= 2");
}

double CameraSimOptions::brightness(uint64_t seed, int frame_index) const {
  const double t0 = frame_index / rate_hz;  // The exposure starts at the frame's stamp.
  double b = 1.0;
  if (gain_step_std > 0) {
    Rng rng(seed, fmt::format("camera/gain/{}", static_cast<long>(std::floor(t0 / gain_period_s))));
    b *= std::clamp(1.0 + gain_step_std * rng.normal(), 0.5, 1.5);
  }
  if (flicker_amplitude > 0) {
    Rng rng(seed, "camera/flicker");
    const double phase = 2 * M_PI * rng.uniform(), w = 2 * M_PI * flicker_hz;
    // The mean of 1 + a sin(w t + phase) over [t0, t0 + exposure] (its value at t0 without one).
    const double mean = exposure_s > 0 ? (std::cos(w * t0 + phase) - std::cos(w * (t0 + exposure_s) + phase)) / (w * exposure_s)
                                       : std::sin(w * t0 + phase);
    b *= 1.0 + flicker_amplitude * mean;
  }
  return b;
}

CleanRender render_clean(const Scene& scene, const CameraIntrinsics& K, const Eigen::Isometry3d& T_map_camera,
                         const CameraSimOptions& opt) {
  CleanRender out;
  out.radiance.create(K.height, K.width, CV_32FC4);
  out.depth_m.create(K.height, K.width, CV_32FC1);
  const Eigen::Matrix3d R = T_map_camera.linear();
  const Eigen::Vector3d o = T_map_camera.translation();
  const std::vector<TextureSampler>& tex = scene.textures();
  // The frame's rays, a pixel's margin around the image.
  Scene::Frustum frustum;
  frustum.R_map_camera = R;
  frustum.x_min = (-1.0 - K.cx) / K.fx;
  frustum.x_max = (K.width - K.cx) / K.fx;
  frustum.y_min = (-1.0 - K.cy) / K.fy;
  frustum.y_max = (K.height - K.cy) / K.fy;
  const Scene::Eye eye = scene.eye(o, frustum);
  TextureSampler::LatticeCache lattice;
  for (int v = 0; v < K.height; ++v) {
    auto* rad = out.radiance.ptr<cv::Vec4f>(v);
    auto* dep = out.depth_m.ptr<float>(v);
    for (int u = 0; u < K.width; ++u) {
      // A ray with unit z in the optical frame: its parameter t at the hit is the depth Z.
      const Eigen::Vector3d ray_cam((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d d = R * ray_cam;
      SurfaceHit hit;
      if (!scene.intersect(eye, d, hit)) {
        rad[u] = cv::Vec4f(0, 0, 0, 0);
        dep[u] = 0.0f;
        continue;
      }
      const Eigen::Vector3d p = o + hit.t * d;
      const double d_norm = d.norm();
      const double range = hit.t * d_norm;
      const double cos_view = std::max(0.05, std::abs(hit.n_in_map.dot(d)) / d_norm);
      const double footprint = range / (K.fx * cos_view);
      const Eigen::Vector3f a = tex[hit.texture].albedo(hit.uv_m.x(), hit.uv_m.y(), footprint, &lattice);
      const Eigen::Vector3d to_light = scene.light_in_map() - p;
      const double cos_light = std::max(0.0, hit.n_in_map.dot(to_light) / to_light.norm());
      const auto light = static_cast<float>(opt.ambient + opt.diffuse * cos_light);
      rad[u] = cv::Vec4f(a.x() * light, a.y() * light, a.z() * light, 0.0f);
      dep[u] = static_cast<float>(hit.t);
    }
  }
  return out;
}

namespace {

/// Adds the bilinear sample of a CV_32FC4 image at (x, y) to sum[4]; (x, y) must lie in
/// [0, cols - 1] x [0, rows - 1]. Four lanes (the fourth is padding), so that it vectorises.
inline void add_bilinear(const cv::Mat& img, float x, float y, float* sum) {
  const int x0 = std::min(static_cast<int>(x), img.cols - 2), y0 = std::min(static_cast<int>(y), img.rows - 2);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const float* r0 = img.ptr<float>(y0) + 4 * x0;
  const float* r1 = img.ptr<float>(y0 + 1) + 4 * x0;
  const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  for (int c = 0; c < 4; ++c) sum[c] += w00 * r0[c] + w01 * r0[4 + c] + w10 * r1[c] + w11 * r1[4 + c];
}

/// Motion blur: each pixel averages the clean radiance along the segment its scene point sweeps
/// during the exposure (centred on the pixel), sampled at least once per pixel of length.
cv::Mat motion_blur(const CleanRender& clean, const CameraIntrinsics& K, const CameraTwist& twist, double exposure_s) {
  cv::Mat out(clean.radiance.size(), CV_32FC4);
  const float x_max = static_cast<float>(out.cols - 1), y_max = static_cast<float>(out.rows - 1);
  for (int v = 0; v < out.rows; ++v) {
    const auto* z = clean.depth_m.ptr<float>(v);
    const auto* src = clean.radiance.ptr<cv::Vec4f>(v);
    auto* dst = out.ptr<cv::Vec4f>(v);
    for (int u = 0; u < out.cols; ++u) {
      const Eigen::Vector2d d = image_velocity(K, twist, u, v, z[u]) * exposure_s;
      const double len = d.norm();
      if (!(len >= 0.5)) {
        dst[u] = src[u];
        continue;
      }
      const int n = static_cast<int>(std::ceil(len)) + 1;
      const auto dx = static_cast<float>(d.x() / (n - 1)), dy = static_cast<float>(d.y() / (n - 1));
      const float x0 = u - 0.5f * static_cast<float>(d.x()), y0 = v - 0.5f * static_cast<float>(d.y());
      alignas(16) float sum[4] = {0, 0, 0, 0};
      const float x1 = x0 + (n - 1) * dx, y1 = y0 + (n - 1) * dy;
      if (std::min(x0, x1) >= 0 && std::max(x0, x1) <= x_max && std::min(y0, y1) >= 0 && std::max(y0, y1) <= y_max) {
        for (int i = 0; i < n; ++i) add_bilinear(clean.radiance, x0 + i * dx, y0 + i * dy, sum);  // Inside: no clamps.
      } else {
        for (int i = 0; i < n; ++i) {
          const float x = std::clamp(x0 + i * dx, 0.0f, x_max), y = std::clamp(y0 + i * dy, 0.0f, y_max);
          add_bilinear(clean.radiance, x, y, sum);
        }
      }
      const float inv = 1.0f / static_cast<float>(n);
      dst[u] = cv::Vec4f(sum[0] * inv, sum[1] * inv, sum[2] * inv, 0.0f);
    }
  }
  return out;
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

}  // namespace

void apply_factory_calibration_errors(const CameraSimOptions& opt, Rng& rng, CameraIntrinsics& K,
                                      Eigen::Isometry3d& T_base_camera) {
  auto sign = [&]() { return rng.uniform() < 0.5 ? -1.0 : 1.0; };
  auto direction = [&]() {
    Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
    return Eigen::Vector3d(d / std::max(d.norm(), 1e-12));
  };
  const double fx = K.fx, fy = K.fy;
  K.fx *= 1.0 + sign() * opt.calib_focal_error;
  K.fy *= 1.0 + sign() * opt.calib_focal_error;
  K.cx += sign() * opt.calib_principal_error * fx;
  K.cy += sign() * opt.calib_principal_error * fy;
  const Eigen::AngleAxisd dR(opt.calib_rotation_error_deg * M_PI / 180.0, direction());
  T_base_camera.linear() = T_base_camera.linear() * dR.toRotationMatrix();
  T_base_camera.translation() += opt.calib_translation_error_m * direction();
}

namespace {
/// The frame's correlated depth error in units of depth_sigma (empty when off): N(0, 1) on a grid
/// every cell pixels, interpolated bilinearly.
cv::Mat correlated_depth_field(const CameraIntrinsics& K, const CameraSimOptions& opt, uint64_t seed, int frame_index) {
  if (!(opt.depth_correlated_ratio > 0)) return {};
  const int cell = opt.depth_correlated_cell_px;
  const int gw = (K.width + cell - 1) / cell + 1, gh = (K.height + cell - 1) / cell + 1;
  cv::Mat grid(gh, gw, CV_64FC1);
  Rng rng(seed, fmt::format("camera/{}/depth_field", frame_index));
  for (int j = 0; j < gh; ++j) {
    for (int i = 0; i < gw; ++i) grid.at<double>(j, i) = rng.normal();
  }
  cv::Mat field(K.height, K.width, CV_64FC1);
  for (int v = 0; v < K.height; ++v) {
    const double gy = static_cast<double>(v) / cell;
    const int j = static_cast<int>(gy);
    const double fy = gy - j;
    for (int u = 0; u < K.width; ++u) {
      const double gx = static_cast<double>(u) / cell;
      const int i = static_cast<int>(gx);
      const double fx = gx - i;
      field.at<double>(v, u) = (1 - fy) * ((1 - fx) * grid.at<double>(j, i) + fx * grid.at<double>(j, i + 1)) +
                               fy * ((1 - fx) * grid.at<double>(j + 1, i) + fx * grid.at<double>(j + 1, i + 1));
    }
  }
  return field;
}
}  // namespace

CameraFrame make_sensor_frame(const CleanRender& clean, const CameraIntrinsics& K, const CameraSimOptions& opt,
                              const CameraTwist& twist, uint64_t seed, int frame_index) {
  cv::Mat radiance = motion_blur(clean, K, twist, opt.exposure_s);
  if (const double b = opt.brightness(seed, frame_index); b != 1.0) radiance *= b;
  const cv::Mat field = correlated_depth_field(K, opt, seed, frame_index);

  CameraFrame f;
  f.bgr.create(K.height, K.width, CV_8UC3);
  f.depth.create(K.height, K.width, CV_16UC1);
  const double max_units = 65535.0;
  // Per pixel two 64-bit draws: four normals (three colour channels, depth) from 16 bits each,
  // by table, and two 32-bit uniforms (dropout, edge).
  const std::array<float, 65536>& normal = normal_table_u16();
  const double depth_k = opt.depth_subpixel / (opt.depth_focal_px * opt.stereo_baseline_m);  // depth_sigma = k z^2.
  const auto to_unit = [](uint64_t bits32) { return static_cast<double>(bits32) * 0x1.0p-32; };
  for (int v = 0; v < K.height; ++v) {
    Rng rng(seed, fmt::format("camera/{}/{}", frame_index, v));
    const auto* rad = radiance.ptr<cv::Vec4f>(v);
    const auto* z = clean.depth_m.ptr<float>(v);
    auto* bgr = f.bgr.ptr<cv::Vec3b>(v);
    auto* dep = f.depth.ptr<uint16_t>(v);
    for (int u = 0; u < K.width; ++u) {
      const uint64_t normals = rng.next_u64(), uniforms = rng.next_u64();
      for (int c = 0; c < 3; ++c) {
        const double x = rad[u][2 - c] + opt.rgb_noise_sigma * normal[(normals >> (16 * c)) & 0xffff];
        bgr[u][c] = static_cast<uint8_t>(std::clamp(x, 0.0, 1.0) * 255.0 + 0.5);  // Rounded: x >= 0.
      }
      const double zt = z[u];
      const double noise = normal[normals >> 48];
      const bool dropout = to_unit(uniforms >> 32) < opt.depth_dropout_prob;
      const bool edge =
          far_side_of_edge(clean.depth_m, v, u, opt.edge_jump_ratio) && to_unit(uniforms & 0xffffffffULL) < opt.edge_invalid_prob;
      const double shared = field.empty() ? 0.0 : opt.depth_correlated_ratio * field.at<double>(v, u);
      const double zm = zt + depth_k * zt * zt * (noise + shared);
      const double units = std::floor(zm * K.depth_scale + 0.5);
      const bool valid = zt >= opt.depth_min_m && zt <= opt.depth_max_m && !dropout && !edge && units >= 1 && units <= max_units;
      dep[u] = valid ? static_cast<uint16_t>(units) : 0;
    }
  }
  return f;
}

}  // namespace fusionmap
