#pragma once
// D435i colour + aligned depth, rendered by ray casting the room (sim/scene.hpp) from the colour
// camera's pose. Depth is registered to the colour camera, as librealsense's align-to-colour
// gives it, and carries the D435 stereo error model (SENSORS.md): sigma_Z = Z^2 s / (f b), with
// s the subpixel disparity error, f the depth focal length and b the baseline; 0 (no depth)
// outside [depth_min_m, depth_max_m], on the far side of depth edges (the stereo occlusion band)
// and at random dropouts. Colour is Lambertian-shaded albedo, blurred per pixel along the image
// motion that the camera's full twist (rotation and translation, at that pixel's depth) causes
// during the exposure, plus per-pixel sensor noise. The renderer uses the exact camera; the
// dataset's calibration.yaml gets a factory calibration with small errors (factory_camera()).
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "core/rng.hpp"
#include "io/calibration.hpp"
#include "sim/scene.hpp"

namespace fusionmap {

struct CameraSimOptions {
  bool enabled = false;              ///< Render images (large: `simulate --camera` also turns this on).
  double rate_hz = 30.0;             ///< Frame rate, Hz (the D435i's usual 30 fps).
  double exposure_s = 0.015;         ///< Exposure; motion blur spans the image motion during it, s.
  double depth_min_m = 0.2;          ///< Nearer surfaces give no depth, m.
  double depth_max_m = 6.0;          ///< Farther surfaces give no depth, m (sigma is 0.15 m there).
  double depth_subpixel = 0.08;      ///< Subpixel disparity error of the stereo matcher, px.
  double depth_focal_px = 383.0;     ///< Focal length of the IR stereo pair at 640x480, px.
  double stereo_baseline_m = 0.05;   ///< Stereo baseline, m.
  double edge_jump_ratio = 0.05;     ///< A depth step larger than this fraction of depth marks a depth edge.
  double edge_invalid_prob = 0.7;    ///< Chance that a pixel on the far side of a depth edge has no depth.
  double depth_dropout_prob = 0.002; ///< Chance of an isolated pixel with no depth.
  double rgb_noise_sigma = 0.012;    ///< Per-channel sensor noise std (near-Gaussian), fraction of full scale.
  double ambient = 0.45;             ///< Ambient share of the lighting.
  double diffuse = 0.65;             ///< Share of the ceiling light, times the cosine of incidence.
  std::string rgb_format = "png";    ///< Colour file format: png (lossless, as TUM) or jpg (smaller).
  int jpeg_quality = 95;             ///< Quality when rgb_format is jpg.
  /// What moves a real camera's VO at rest (docs/camera.md, "Effects of a real camera"); each is
  /// off at 0 and seeded per run and frame, so a frame does not depend on the others rendered.
  /// Auto-exposure and gain: the image's brightness is held for gain_period_s at a time, each
  /// period at a level 1 + gain_step_std * N(0, 1) (clamped to [0.5, 1.5]): a step at each change.
  double gain_step_std = 0.0;
  double gain_period_s = 2.0;        ///< How long the auto-exposure holds one level, s.
  /// Mains flicker: the light's intensity 1 + flicker_amplitude * sin(2 pi flicker_hz t + phase)
  /// (phase seeded), integrated over each frame's exposure. 0 = off.
  double flicker_amplitude = 0.0;
  double flicker_hz = 100.0;         ///< Twice the mains frequency (50 Hz mains), Hz.
  /// Spatially correlated depth error (a stereo matcher's wavy error): per frame, a field of
  /// N(0, 1) values on a grid every depth_correlated_cell_px pixels, interpolated bilinearly and
  /// scaled by this times depth_sigma(z), added to the per-pixel noise. 0 = off.
  double depth_correlated_ratio = 0.0;
  int depth_correlated_cell_px = 32;
  /// Factory-calibration errors written to calibration.yaml (the renderer stays exact). Each is a
  /// fixed magnitude with a seeded random sign or direction.
  double calib_focal_error = 0.005;           ///< fx and fy each off by this fraction (0.5 %).
  double calib_principal_error = 0.005;       ///< cx and cy each off by this fraction of fx, fy (about 3 px).
  double calib_rotation_error_deg = 0.5;      ///< T_base_camera rotated by this angle about a random axis, deg.
  double calib_translation_error_m = 0.005;   ///< T_base_camera moved by this distance in a random direction, m.

  void validate(const std::string& where) const;
  /// The image's brightness factor of frame k, from gain and flicker (1 when both are off).
  double brightness(uint64_t seed, int frame_index) const;
  /// RMS depth error at depth z, m.
  double depth_sigma(double z_m) const { return z_m * z_m * depth_subpixel / (depth_focal_px * stereo_baseline_m); }
};

/// The exact scene as the camera sees it: radiance (CV_32FC4: RGB, 0..1, and a fourth channel of 0 that lets the blur vectorise) and depth along the
/// optical axis (CV_32FC1, m, no invalid pixels).
struct CleanRender {
  cv::Mat radiance;
  cv::Mat depth_m;
};

CleanRender render_clean(const Scene& scene, const CameraIntrinsics& K, const Eigen::Isometry3d& T_map_camera,
                         const CameraSimOptions& opt);

/// A sensor frame: colour (CV_8UC3, BGR as OpenCV writes it) and depth (CV_16UC1, units of
/// 1 / depth_scale m, 0 = none).
struct CameraFrame {
  cv::Mat bgr;
  cv::Mat depth;
};

/// The camera's velocity in its own optical frame during the exposure.
struct CameraTwist {
  Eigen::Vector3d v_mps = Eigen::Vector3d::Zero();       ///< Linear velocity of the camera centre, m/s.
  Eigen::Vector3d omega_radps = Eigen::Vector3d::Zero(); ///< Angular velocity, rad/s.
};

/// Image velocity (du/dt, dv/dt) in px/s of a static point seen at pixel (u, v) with depth z_m,
/// while the camera moves with `twist`.
inline Eigen::Vector2d image_velocity(const CameraIntrinsics& K, const CameraTwist& twist, double u, double v, double z_m) {
  // The point, static in the world, moves in the camera frame at -v - omega x P; project that.
  const double x = (u - K.cx) / K.fx, y = (v - K.cy) / K.fy;
  const Eigen::Vector3d P(x * z_m, y * z_m, z_m);
  const Eigen::Vector3d dP = -twist.v_mps - twist.omega_radps.cross(P);
  return {K.fx * (dP.x() - x * dP.z()) / z_m, K.fy * (dP.y() - y * dP.z()) / z_m};
}

/// Applies blur, noise, quantisation and invalid depth to a clean render. Random numbers come from
/// streams keyed by (seed, frame_index, row), so a frame does not depend on which thread rendered it.
CameraFrame make_sensor_frame(const CleanRender& clean, const CameraIntrinsics& K, const CameraSimOptions& opt,
                              const CameraTwist& twist, uint64_t seed, int frame_index);

/// The calibration a D435i's factory gives: the exact intrinsics and extrinsic with the errors of
/// `opt` (seeded by `rng`).
void apply_factory_calibration_errors(const CameraSimOptions& opt, Rng& rng, CameraIntrinsics& K,
                                      Eigen::Isometry3d& T_base_camera);

}  // namespace fusionmap
