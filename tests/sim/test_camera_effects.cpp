// The camera effects that move a real camera's VO at rest (sim/camera_sim.hpp; docs/camera.md):
// auto-exposure gain steps, mains flicker and spatially correlated depth error. Each is off by
// default, seeded, and does what its key says.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "sim/camera_sim.hpp"
#include "sim/pose_helpers.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"

namespace fusionmap {
namespace {

TEST(CameraEffects, OffByDefaultTheBrightnessIsExactlyOne) {
  const CameraSimOptions opt;
  for (int k = 0; k < 100; ++k) EXPECT_EQ(opt.brightness(1, k), 1.0);
}

TEST(CameraEffects, GainIsHeldForAPeriodAndStepsBetweenPeriods) {
  CameraSimOptions opt;
  opt.rate_hz = 30.0;
  opt.gain_step_std = 0.05;
  opt.gain_period_s = 2.0;
  double sum = 0, sq = 0;
  int steps = 0;
  constexpr int kPeriods = 400;
  for (int p = 0; p < kPeriods; ++p) {
    const int first = p * 60;  // 60 frames per 2 s period at 30 Hz.
    const double b = opt.brightness(7, first);
    for (int k = first; k < first + 60; ++k) ASSERT_EQ(opt.brightness(7, k), b) << k;
    if (p > 0 && b != opt.brightness(7, first - 1)) ++steps;
    EXPECT_GE(b, 0.5);
    EXPECT_LE(b, 1.5);
    sum += b;
    sq += b * b;
  }
  const double mean = sum / kPeriods, std = std::sqrt(sq / kPeriods - mean * mean);
  EXPECT_EQ(steps, kPeriods - 1);
  EXPECT_NEAR(mean, 1.0, 0.01);
  EXPECT_NEAR(std, 0.05, 0.006);  // 400 periods: the std's own std is about 0.0018.
  EXPECT_NE(opt.brightness(7, 0), opt.brightness(8, 0)) << "seeded per run";
}

TEST(CameraEffects, FlickerIsTheLightIntegratedOverTheExposure) {
  CameraSimOptions opt;
  opt.rate_hz = 30.0;
  opt.flicker_amplitude = 0.2;
  opt.flicker_hz = 100.0;
  opt.exposure_s = 0.015;
  double lo = 2, hi = 0;
  for (int k = 0; k < 300; ++k) {
    const double b = opt.brightness(3, k);
    lo = std::min(lo, b);
    hi = std::max(hi, b);
  }
  // 1.5 flicker periods per exposure: what is left of the 20 % is at most 0.2 / (pi * 1.5) = 4.2 %,
  // and the 30 Hz frames sample it at beating phases.
  EXPECT_GT(hi - lo, 0.05);
  EXPECT_LT(hi, 1.0 + 0.2 / (M_PI * 1.5) + 1e-9);
  EXPECT_GT(lo, 1.0 - 0.2 / (M_PI * 1.5) - 1e-9);
  // An exposure of whole flicker periods averages it out: every frame is as bright.
  opt.exposure_s = 0.02;
  for (int k = 0; k < 50; ++k) EXPECT_NEAR(opt.brightness(3, k), 1.0, 1e-12) << k;
}

TEST(CameraEffects, CorrelatedDepthErrorIsSmoothAcrossPixels) {
  Scenario sc = load_scenario(resolve_scenario("stationary"));
  const Scene scene(sc.world);
  KinematicState s;
  s.x = 3.0;
  s.y = 2.5;
  const Eigen::Isometry3d T = T_map_base(s) * sc.robot.T_base_camera;
  const CameraIntrinsics& K = sc.robot.camera;
  const CleanRender clean = render_clean(scene, K, T, sc.camera);
  // Lag-1 correlation of the depth error along rows, over pixels with depth on both sides.
  const auto lag1 = [&](const CameraSimOptions& opt) {
    const CameraFrame f = make_sensor_frame(clean, K, opt, CameraTwist{}, 5, 0);
    double sxy = 0, sxx = 0;
    long n = 0;
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u + 1 < K.width; ++u) {
        const uint16_t a = f.depth.at<uint16_t>(v, u), b = f.depth.at<uint16_t>(v, u + 1);
        if (a == 0 || b == 0) continue;
        const double za = clean.depth_m.at<float>(v, u), zb = clean.depth_m.at<float>(v, u + 1);
        if (std::abs(za - zb) > 0.01 * za) continue;  // Not across a depth edge.
        const double ea = (a / K.depth_scale - za) / sc.camera.depth_sigma(za);
        const double eb = (b / K.depth_scale - zb) / sc.camera.depth_sigma(zb);
        sxy += ea * eb;
        sxx += 0.5 * (ea * ea + eb * eb);
        ++n;
      }
    }
    return sxy / sxx;
  };
  CameraSimOptions off = sc.camera, on = sc.camera;
  on.depth_correlated_ratio = 2.0;
  const double r_off = lag1(off), r_on = lag1(on);
  std::printf("lag-1 correlation of the depth error: %.3f off, %.3f with depth_correlated_ratio 2\n", r_off, r_on);
  EXPECT_LT(std::abs(r_off), 0.1);  // Independent per pixel (the 1 mm quantisation aside).
  EXPECT_GT(r_on, 0.5);
}

TEST(CameraEffects, OutOfRangeKeysAreNamed) {
  CameraSimOptions opt;
  opt.gain_step_std = 0.9;
  EXPECT_THROW(opt.validate("test"), ConfigError);
  opt = CameraSimOptions{};
  opt.depth_correlated_cell_px = 1;
  try {
    opt.validate("test");
    FAIL() << "a cell of 1 px was taken";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("depth_correlated_cell_px"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fusionmap
