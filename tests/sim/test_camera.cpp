// The rendered D435i stream: geometry of the ray caster, the depth noise model (statistically),
// invalid depth, motion blur from the camera's full twist (turns and forward driving), the
// factory calibration's errors, sensor noise, determinism and the
// TUM RGB-D layout.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "io/rgbd.hpp"
#include "sim/camera_sim.hpp"
#include "sim/camera_writer.hpp"
#include "sim/pose_helpers.hpp"
#include "sim/simulator.hpp"
#include "test_util.hpp"

namespace fusionmap {
namespace {

Scenario paper_scenario() { return load_scenario(resolve_scenario("paper_v030_w078")); }

Eigen::Isometry3d camera_pose(const Scenario& sc, double x, double y, double yaw) {
  KinematicState s;
  s.x = x;
  s.y = y;
  s.yaw = yaw;
  return T_map_base(s) * sc.robot.T_base_camera;
}

TEST(Scene, RaysHitTheWallsFloorAndFurnitureWhereGeometrySays) {
  const Scenario sc = paper_scenario();
  const Scene scene(sc.world);
  SurfaceHit hit;
  // From (1, 2, 1) along +x: the wall x = 6 at t = 5, its normal facing back at us.
  ASSERT_TRUE(scene.intersect(Eigen::Vector3d(1, 2, 1), Eigen::Vector3d(1, 0, 0), hit));
  EXPECT_NEAR(hit.t, 5.0, 1e-12);
  EXPECT_NEAR(hit.n_in_map.x(), -1.0, 1e-12);
  EXPECT_NEAR(hit.uv_m.x(), 2.0, 1e-12);  // Wall coordinates are map y, z.
  EXPECT_NEAR(hit.uv_m.y(), 1.0, 1e-12);
  // Straight down from 1 m: the floor; the direction need not be unit length.
  ASSERT_TRUE(scene.intersect(Eigen::Vector3d(1, 2, 1), Eigen::Vector3d(0, 0, -2), hit));
  EXPECT_NEAR(hit.t, 0.5, 1e-12);
  EXPECT_NEAR(hit.n_in_map.z(), 1.0, 1e-12);
  // Towards +y at the sofa (centre x 3, front face at y = 4.75 - 0.225): the sofa, not the wall.
  ASSERT_TRUE(scene.intersect(Eigen::Vector3d(3, 2, 0.4), Eigen::Vector3d(0, 1, 0), hit));
  EXPECT_NEAR(hit.t, 4.75 - 0.225 - 2.0, 1e-12);
  EXPECT_NEAR(hit.n_in_map.y(), -1.0, 1e-12);
  // Above the sofa (0.8 m high) the ray goes on to the wall y = 5.
  ASSERT_TRUE(scene.intersect(Eigen::Vector3d(3, 2, 1.0), Eigen::Vector3d(0, 1, 0), hit));
  EXPECT_NEAR(hit.t, 3.0, 1e-12);
  // The rotated box (yaw 0.4 rad, 0.4 x 0.3 x 0.45 at (2.2, 0.25)): along its own y axis, from
  // 1 m away on the room's side, it is hit on its +y face, 0.15 m from its centre.
  const Eigen::Vector3d axis_y(-std::sin(0.4), std::cos(0.4), 0.0);
  ASSERT_TRUE(scene.intersect(Eigen::Vector3d(2.2, 0.25, 0.2) + 1.0 * axis_y, -axis_y, hit));
  EXPECT_NEAR(hit.t, 1.0 - 0.15, 1e-12);
  EXPECT_NEAR(hit.n_in_map.dot(axis_y), 1.0, 1e-12);
  // Outside the room nothing is seen.
  EXPECT_FALSE(scene.intersect(Eigen::Vector3d(-1, 2, 1), Eigen::Vector3d(1, 0, 0), hit));
}

TEST(Scene, AFrustumsEyeLeavesOutFurnitureNoRayOfItCanHit) {
  // Camera poses all over the room, every 8th pixel of the image and its border: the eye with the
  // frustum gives the same hit as the eye with every box, and it does leave boxes out.
  const Scenario sc = paper_scenario();
  const Scene scene(sc.world);
  const CameraIntrinsics& K = sc.robot.camera;
  Rng rng(5, "frustum");
  int left_out = 0, rays = 0;
  for (int pose = 0; pose < 40; ++pose) {
    const Eigen::Isometry3d T = camera_pose(sc, rng.uniform(0.3, 5.7), rng.uniform(0.3, 4.7), rng.uniform(-M_PI, M_PI));
    Scene::Frustum f;
    f.R_map_camera = T.linear();
    f.x_min = (-1.0 - K.cx) / K.fx;
    f.x_max = (K.width - K.cx) / K.fx;
    f.y_min = (-1.0 - K.cy) / K.fy;
    f.y_max = (K.height - K.cy) / K.fy;
    const Scene::Eye all = scene.eye(T.translation()), culled = scene.eye(T.translation(), f);
    left_out += static_cast<int>(all.boxes.size() - culled.boxes.size());
    for (int v = 0; v < K.height; v += (v == 0 || v + 8 >= K.height ? 1 : 8)) {
      for (int u = 0; u < K.width; u += 8) {
        const Eigen::Vector3d d = T.linear() * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        SurfaceHit a, b;
        ASSERT_EQ(scene.intersect(all, d, a), scene.intersect(culled, d, b));
        ASSERT_EQ(a.t, b.t) << "pose " << pose << " pixel " << u << ", " << v;
        ASSERT_EQ(a.texture, b.texture);
        ASSERT_EQ(a.uv_m, b.uv_m);
        ++rays;
      }
    }
  }
  EXPECT_GT(rays, 100000);
  EXPECT_GT(left_out, 40);  // More than one box a view, on average.
}

TEST(Camera, CleanDepthIsTheOpticalAxisDistance) {
  const Scenario sc = paper_scenario();
  const Scene scene(sc.world);
  // Facing the wall x = 6 from x = 2: the camera is 0.12 m ahead of base_link, so the centre pixel
  // sees the wall 3.88 m away; its neighbours too (depth is along the axis, not the ray).
  const CleanRender r = render_clean(scene, sc.robot.camera, camera_pose(sc, 2.0, 2.5, 0.0), sc.camera);
  const CameraIntrinsics& K = sc.robot.camera;
  EXPECT_NEAR(r.depth_m.at<float>(static_cast<int>(K.cy) - 100, static_cast<int>(K.cx)), 3.88, 1e-5);
  EXPECT_NEAR(r.depth_m.at<float>(static_cast<int>(K.cy) - 100, 200), 3.88, 1e-5);
  // Below the horizon the floor: at row v, Z = h fy / (v - cy) for a camera h = 0.2 m up.
  const int v = 400;
  EXPECT_NEAR(r.depth_m.at<float>(v, 320), 0.2 * K.fy / (v - K.cy), 1e-4);
}

struct DepthStats {
  double mean_z = 0, std_z = 0, within_1sigma = 0;
  int valid = 0, in_range = 0, far_invalid = 0, far = 0;
};

DepthStats depth_stats(const CleanRender& clean, const CameraFrame& f, const CameraSimOptions& opt, double scale) {
  DepthStats s;
  double sum = 0, sum2 = 0, inside = 0;
  for (int v = 0; v < f.depth.rows; ++v) {
    for (int u = 0; u < f.depth.cols; ++u) {
      const double z = clean.depth_m.at<float>(v, u);
      const uint16_t d = f.depth.at<uint16_t>(v, u);
      if (z > opt.depth_max_m) {
        ++s.far;
        s.far_invalid += d == 0;
        continue;
      }
      if (z < opt.depth_min_m) continue;
      ++s.in_range;
      if (d == 0) continue;
      // Expected spread: the stereo error plus the rounding to 1 / scale.
      const double sigma = std::sqrt(std::pow(opt.depth_sigma(z), 2) + 1.0 / (12.0 * scale * scale));
      const double e = (d / scale - z) / sigma;
      sum += e;
      sum2 += e * e;
      inside += std::abs(e) < 1.0;
      ++s.valid;
    }
  }
  s.mean_z = sum / s.valid;
  s.std_z = std::sqrt(sum2 / s.valid - s.mean_z * s.mean_z);
  s.within_1sigma = inside / s.valid;
  return s;
}

TEST(Camera, DepthErrorFollowsTheD435ModelStatistically) {
  const Scenario sc = paper_scenario();
  const Scene scene(sc.world);
  CameraSimOptions opt = sc.camera;
  opt.depth_max_m = 4.0;  // So that part of this view is out of range.
  // Three views: a far wall with floor, the sofa and table, a corner.
  const std::vector<Eigen::Vector3d> poses{{1.0, 1.2, 0.0}, {3.0, 2.5, 1.5708}, {4.5, 1.0, -0.6}};
  for (std::size_t i = 0; i < poses.size(); ++i) {
    SCOPED_TRACE(i);
    const CleanRender clean = render_clean(scene, sc.robot.camera, camera_pose(sc, poses[i].x(), poses[i].y(), poses[i].z()), opt);
    const CameraFrame f = make_sensor_frame(clean, sc.robot.camera, opt, CameraTwist{}, 7, static_cast<int>(i));
    const DepthStats s = depth_stats(clean, f, opt, sc.robot.camera.depth_scale);
    ASSERT_GT(s.valid, 100000);
    // ~2e5 samples: the mean of unit normals is within 0.01 and the std within 1 % (> 4 sigma).
    EXPECT_NEAR(s.mean_z, 0.0, 0.01);
    EXPECT_NEAR(s.std_z, 1.0, 0.01);
    EXPECT_NEAR(s.within_1sigma, 0.6827, 0.01);
    // Beyond range every pixel is invalid; in range few are (dropouts and depth edges).
    if (s.far > 0) {
      EXPECT_EQ(s.far_invalid, s.far);
    }
    EXPECT_GT(static_cast<double>(s.valid) / s.in_range, 0.98);
  }
}

TEST(Camera, NoDepthOnTheFarSideOfDepthEdges) {
  const Scenario sc = paper_scenario();
  const Scene scene(sc.world);
  CameraSimOptions opt = sc.camera;
  opt.depth_dropout_prob = 0.0;
  const CleanRender clean = render_clean(scene, sc.robot.camera, camera_pose(sc, 3.0, 2.5, 1.5708), opt);
  const CameraFrame f = make_sensor_frame(clean, sc.robot.camera, opt, CameraTwist{}, 3, 0);
  int far_side = 0, far_side_invalid = 0, near_side_invalid = 0;
  for (int v = 1; v + 1 < clean.depth_m.rows; ++v) {
    for (int u = 1; u + 1 < clean.depth_m.cols; ++u) {
      const float c = clean.depth_m.at<float>(v, u);
      const float l = clean.depth_m.at<float>(v, u - 1), r = clean.depth_m.at<float>(v, u + 1);
      if (c - std::min(l, r) > 0.1f * c) {
        ++far_side;
        far_side_invalid += f.depth.at<uint16_t>(v, u) == 0;
      } else if (std::max(l, r) - c > 0.1f * c) {
        near_side_invalid += f.depth.at<uint16_t>(v, u) == 0;
      }
    }
  }
  ASSERT_GT(far_side, 200);  // The sofa's and the table's outlines.
  EXPECT_NEAR(static_cast<double>(far_side_invalid) / far_side, opt.edge_invalid_prob, 0.08);
  // The near side keeps its depth (a corner pixel can be on the far side of a vertical step).
  EXPECT_LE(near_side_invalid, far_side / 50);
}

/// Variance of the second derivative along image rows (a yaw turn blurs sideways): the usual
/// variance-of-Laplacian blur measure, restricted to the blur's direction.
double sharpness(const cv::Mat& bgr) {
  cv::Mat grey, lap;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Sobel(grey, lap, CV_32F, 2, 0);
  cv::Scalar mean, std;
  cv::meanStdDev(lap, mean, std);
  return std[0] * std[0];
}

TEST(Camera, MotionBlurGrowsWithTheTurnRate) {
  const Scenario sc = paper_scenario();
  const Scene scene(sc.world);
  CameraSimOptions opt = sc.camera;
  opt.rgb_noise_sigma = 0.0;  // Noise would add gradient of its own.
  const CleanRender clean = render_clean(scene, sc.robot.camera, camera_pose(sc, 1.5, 1.2, 0.0), opt);
  const Eigen::Matrix3d R_cam_base = sc.robot.T_base_camera.linear().transpose();
  std::vector<double> s;
  for (double w : {0.0, 0.39, 0.78}) {
    s.push_back(sharpness(make_sensor_frame(clean, sc.robot.camera, opt, CameraTwist{Eigen::Vector3d::Zero(), R_cam_base * Eigen::Vector3d(0, 0, w)}, 1, 0).bgr));
  }
  EXPECT_LT(s[1], 0.7 * s[0]);
  EXPECT_LT(s[2], 0.8 * s[1]);
}

/// Vertical sharpness (variance of the second y derivative) of the bottom `rows` rows.
double bottom_sharpness(const cv::Mat& bgr, int rows) {
  cv::Mat grey, d2;
  cv::cvtColor(bgr(cv::Rect(0, bgr.rows - rows, bgr.cols, rows)), grey, cv::COLOR_BGR2GRAY);
  cv::Sobel(grey, d2, CV_32F, 0, 2);
  cv::Scalar mean, std;
  cv::meanStdDev(d2, mean, std);
  return std[0] * std[0];
}

TEST(Camera, ImageVelocityIsTheDerivativeOfTheProjection) {
  // A static point seen by a camera moving with a twist: project it at -h and +h and difference.
  const CameraIntrinsics K;
  const CameraTwist tw{Eigen::Vector3d(0.1, -0.05, 0.3), Eigen::Vector3d(0.2, -0.78, 0.1)};
  for (const Eigen::Vector3d& P : {Eigen::Vector3d(0.3, 0.4, 0.8), Eigen::Vector3d(-1.0, 0.2, 3.0)}) {
    auto project_at = [&](double t) {
      // Camera pose at t: T(t) = exp(t [omega, v]) to first order, good for tiny t.
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(tw.omega_radps.norm() * t, tw.omega_radps.normalized()).toRotationMatrix();
      T.translation() = tw.v_mps * t;
      const Eigen::Vector3d Pc = T.inverse() * P;
      return Eigen::Vector2d(K.fx * Pc.x() / Pc.z() + K.cx, K.fy * Pc.y() / Pc.z() + K.cy);
    };
    const double h = 1e-6;
    const Eigen::Vector2d numeric = (project_at(h) - project_at(-h)) / (2 * h);
    const Eigen::Vector2d uv = project_at(0);
    const Eigen::Vector2d analytic = image_velocity(K, tw, uv.x(), uv.y(), P.z());
    EXPECT_NEAR((analytic - numeric).norm(), 0.0, 1e-4 * numeric.norm()) << analytic.transpose() << " vs " << numeric.transpose();
  }
}

TEST(Camera, DrivingForwardBlursTheNearFloorByAboutTwoPixels) {
  const Scenario sc = paper_scenario();
  const Scene scene(sc.world);
  CameraSimOptions opt = sc.camera;
  opt.rgb_noise_sigma = 0.0;
  const CleanRender clean = render_clean(scene, sc.robot.camera, camera_pose(sc, 1.5, 1.2, 0.0), opt);
  const Eigen::Matrix3d R_cam_base = sc.robot.T_base_camera.linear().transpose();
  auto twist = [&](double v) { return CameraTwist{R_cam_base * Eigen::Vector3d(v, 0, 0), Eigen::Vector3d::Zero()}; };
  // The smear of the bottom-centre pixel (the floor) during the exposure at 0.3 m/s.
  const int v_px = sc.robot.camera.height - 1, u_px = sc.robot.camera.width / 2;
  const double z = clean.depth_m.at<float>(v_px, u_px);
  const double smear = image_velocity(sc.robot.camera, twist(0.3), u_px, v_px, z).norm() * opt.exposure_s;
  std::printf("floor at the bottom of the image: depth %.2f m, smear %.2f px at 0.3 m/s\n", z, smear);
  EXPECT_GT(smear, 1.0);
  EXPECT_LT(smear, 3.0);
  // Without any turn, forward motion alone blurs the bottom rows, more at 0.3 than at 0.15 m/s.
  std::vector<double> s;
  for (double v : {0.0, 0.15, 0.3}) s.push_back(bottom_sharpness(make_sensor_frame(clean, sc.robot.camera, opt, twist(v), 1, 0).bgr, 30));
  std::printf("bottom-row sharpness at 0, 0.15, 0.3 m/s: %.1f %.1f %.1f\n", s[0], s[1], s[2]);
  EXPECT_LT(s[1], 0.95 * s[0]);
  EXPECT_LT(s[2], 0.95 * s[1]);
}

TEST(Camera, TheDatasetGetsAFactoryCalibrationWithTheConfiguredErrors) {
  const Scenario sc = paper_scenario();
  const SimulationResult r = simulate(sc, 4);
  const Calibration& c = r.dataset.calibration;
  const CameraIntrinsics& K = r.true_camera;
  EXPECT_NEAR(std::abs(c.camera.fx / K.fx - 1.0), sc.camera.calib_focal_error, 1e-12);
  EXPECT_NEAR(std::abs(c.camera.fy / K.fy - 1.0), sc.camera.calib_focal_error, 1e-12);
  EXPECT_NEAR(std::abs(c.camera.cx - K.cx), sc.camera.calib_principal_error * K.fx, 1e-9);
  EXPECT_NEAR(std::abs(c.camera.cy - K.cy), sc.camera.calib_principal_error * K.fy, 1e-9);
  const Eigen::AngleAxisd dR(r.true_T_base_camera.linear().transpose() * c.T_base_camera.linear());
  EXPECT_NEAR(dR.angle() * 180.0 / M_PI, sc.camera.calib_rotation_error_deg, 1e-6);
  EXPECT_NEAR((c.T_base_camera.translation() - r.true_T_base_camera.translation()).norm(), sc.camera.calib_translation_error_m, 1e-12);
  // The truth is the scenario's camera, and the errors are seeded: another seed, another error.
  EXPECT_EQ(K.fx, sc.robot.camera.fx);
  EXPECT_TRUE(r.true_T_base_camera.isApprox(sc.robot.T_base_camera));
  const SimulationResult again = simulate(sc, 4), other = simulate(sc, 5);
  EXPECT_EQ(again.dataset.calibration.camera.cx, c.camera.cx);
  EXPECT_FALSE(other.dataset.calibration.T_base_camera.isApprox(c.T_base_camera, 1e-9));
}

TEST(Camera, ColourNoiseHasTheConfiguredSpread) {
  const Scenario sc = paper_scenario();
  const Scene scene(sc.world);
  const CleanRender clean = render_clean(scene, sc.robot.camera, camera_pose(sc, 1.5, 1.2, 0.3), sc.camera);
  const CameraFrame f = make_sensor_frame(clean, sc.robot.camera, sc.camera, CameraTwist{}, 1, 0);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int v = 0; v < f.bgr.rows; ++v) {
    for (int u = 0; u < f.bgr.cols; ++u) {
      const double truth = clean.radiance.at<cv::Vec4f>(v, u)[0] * 255.0;  // Red, stored last in BGR.
      if (truth < 20 || truth > 235) continue;  // Away from clipping.
      const double e = f.bgr.at<cv::Vec3b>(v, u)[2] - truth;
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 100000);
  const double sigma = sc.camera.rgb_noise_sigma * 255.0;
  EXPECT_NEAR(sum / n, 0.0, 0.05);
  // Rounding to integers adds 1/12 to the variance.
  EXPECT_NEAR(std::sqrt(sum2 / n), std::sqrt(sigma * sigma + 1.0 / 12.0), 0.03 * sigma);
}

TEST(Camera, StreamIsDeterministicForAnyThreadCountAndReadsBackAsTumRgbd) {
  Scenario sc = paper_scenario();
  sc.duration_s = 0.5;
  sc.camera.rate_hz = 10.0;
  test::TempDir a, b;
  const CameraWriteStats sa = write_camera_stream(sc, 5, a.str(), 1);
  write_camera_stream(sc, 5, b.str(), 2);
  ASSERT_EQ(sa.frames, 6);
  const RgbdSequence seq_a = read_tum_rgbd(a.str());
  ASSERT_EQ(seq_a.frames.size(), 6u);
  for (const RgbdEntry& e : seq_a.frames) {
    const std::string rel_rgb = e.rgb_path.substr(a.str().size());
    const std::string rel_depth = e.depth_path.substr(a.str().size());
    EXPECT_EQ(test::read_file(e.rgb_path), test::read_file(b.str() + rel_rgb));
    EXPECT_EQ(test::read_file(e.depth_path), test::read_file(b.str() + rel_depth));
  }
  EXPECT_NEAR(seq_a.frames[3].t, 0.3, 1e-9);
  RgbdFrame f;
  ASSERT_TRUE(load_frame(seq_a.frames[0], 1000.0, f).ok);
  EXPECT_EQ(f.rgb.cols, 640);
  EXPECT_EQ(f.depth.rows, 480);
  // Another seed changes the noise.
  test::TempDir c;
  write_camera_stream(sc, 6, c.str(), 2);
  EXPECT_NE(test::read_file(seq_a.frames[0].depth_path), test::read_file(c.str() + seq_a.frames[0].depth_path.substr(a.str().size())));
}

/// The paper scenario's first 0.5 s with the camera at 10 Hz: 6 frames.
Scenario short_stream() {
  Scenario sc = paper_scenario();
  sc.camera.rate_hz = 10.0;
  sc.duration_s = 0.5;
  return sc;
}

TEST(Camera, FramesRenderedOnDemandAreTheWholeRendersAndOnlyThoseLoaded) {
  Scenario sc = short_stream();
  test::TempDir whole, lazy;
  write_camera_stream(sc, 5, whole.str(), 2);
  const auto stream = std::make_shared<const CameraStream>(sc, 5, lazy.str());
  const RgbdSequence seq = on_demand_sequence(stream, lazy.str());
  const RgbdSequence ref = read_tum_rgbd(whole.str());
  ASSERT_EQ(seq.frames.size(), 6u);
  EXPECT_EQ(test::read_file(whole.file("rgb.txt")), test::read_file(lazy.file("rgb.txt")));
  RgbdFrame f;
  for (int k : {4, 1, 4}) ASSERT_TRUE(load_frame(seq.frames[k], seq.depth_scale, f).ok) << k;
  EXPECT_EQ(stream->rendered_on_demand(), 2) << "frame 4, loaded twice, is rendered once";
  for (int k : {1, 4}) {
    EXPECT_EQ(test::read_file(seq.frames[k].rgb_path), test::read_file(ref.frames[k].rgb_path)) << k;
    EXPECT_EQ(test::read_file(seq.frames[k].depth_path), test::read_file(ref.frames[k].depth_path)) << k;
  }
  for (int k : {0, 2, 3, 5}) EXPECT_FALSE(std::filesystem::exists(seq.frames[k].rgb_path)) << k << " was never loaded";
  // An entry whose index is outside the stream is an error naming it.
  RgbdEntry bad = seq.frames[0];
  bad.index = 6;
  EXPECT_THROW(load_frame(bad, seq.depth_scale, f), Error);
}

TEST(Camera, FramesHandedOverInMemoryEqualTheirFilesAndWriteNone) {
  Scenario sc = short_stream();
  test::TempDir whole, memory;
  write_camera_stream(sc, 5, whole.str(), 2);
  const auto stream = std::make_shared<const CameraStream>(sc, 5, memory.str(), true);
  const RgbdSequence seq = on_demand_sequence(stream, memory.str());
  const RgbdSequence ref = read_tum_rgbd(whole.str());
  ASSERT_EQ(seq.frames.size(), 6u);
  for (int k : {3, 0, 3}) {
    RgbdFrame a, b;
    ASSERT_TRUE(load_frame(seq.frames[k], seq.depth_scale, a).ok) << k;
    ASSERT_TRUE(load_frame(ref.frames[k], ref.depth_scale, b).ok) << k;
    EXPECT_EQ(a.t, b.t) << k;
    EXPECT_EQ(cv::norm(a.rgb, b.rgb, cv::NORM_INF), 0.0) << k;
    EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0) << k;
    EXPECT_GT(cv::countNonZero(a.depth), 100000) << k;
  }
  EXPECT_EQ(stream->rendered_on_demand(), 3) << "in memory, every load renders";
  for (const RgbdEntry& e : seq.frames) EXPECT_FALSE(std::filesystem::exists(e.rgb_path)) << e.rgb_path;
  // A lossy colour format would not match its files: refused, naming the frame.
  sc.camera.rgb_format = "jpg";
  const auto jpg = std::make_shared<const CameraStream>(sc, 5, memory.str(), true);
  RgbdFrame f;
  EXPECT_THROW(load_frame(on_demand_sequence(jpg, memory.str()).frames[0], seq.depth_scale, f), Error);
}

TEST(Camera, AStreamContinuedFromATimeEqualsOneRenderedWhole) {
  Scenario sc = paper_scenario();
  sc.camera.rate_hz = 5.0;
  sc.duration_s = 1.0;
  test::TempDir whole, parts;
  write_camera_stream(sc, 5, whole.str(), 2);
  Scenario first = sc;
  first.duration_s = 0.5;
  EXPECT_EQ(write_camera_stream(first, 5, parts.str(), 2).frames, 3);
  EXPECT_EQ(write_camera_stream(sc, 5, parts.str(), 2, {}, 0.5).frames, 3);  // 0.6 to 1.0 s.
  const RgbdSequence a = read_tum_rgbd(whole.str()), b = read_tum_rgbd(parts.str());
  ASSERT_EQ(a.frames.size(), 6u);
  ASSERT_EQ(b.frames.size(), 6u);
  for (std::size_t k = 0; k < a.frames.size(); ++k) {
    EXPECT_EQ(test::read_file(a.frames[k].rgb_path), test::read_file(b.frames[k].rgb_path)) << k;
    EXPECT_EQ(test::read_file(a.frames[k].depth_path), test::read_file(b.frames[k].depth_path)) << k;
  }
  EXPECT_EQ(test::read_file(whole.file("rgb.txt")), test::read_file(parts.file("rgb.txt")));
  // Continuing a stream whose earlier frames are not there is an error naming the frame.
  test::TempDir empty;
  try {
    write_camera_stream(sc, 5, empty.str(), 2, {}, 0.5);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("was never rendered"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fusionmap
