// The mapper on the paper's scan (rotating in place at 0.2 rad/s), against the simulator's true
// room: the density experiment (base: 1 Hz visual odometry; proposed: 10 Hz fused odometry), and
// the heading problem (the robot set down 30 degrees away from the filter's yaw prior).
#include <gtest/gtest.h>

#include <cstdio>

#include "core/angles.hpp"
#include "eval/align.hpp"
#include "eval/metrics.hpp"
#include "fusion/runner.hpp"
#include "io/csv.hpp"
#include "mapping/mapper.hpp"
#include "sim/camera_writer.hpp"
#include "sim/map_truth.hpp"
#include "sim/simulator.hpp"
#include "test_util.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::mapping {
namespace {

/// The scan scenario rendered at 10 Hz; `start_yaw_deg` is where the robot is set down (the
/// filter's prior stays at 0).
class Scan {
 public:
  Scan(double duration_s, double start_yaw_deg, uint64_t seed) {
    sc_ = load_scenario(resolve_scenario("scan"));
    sc_.duration_s = duration_s;
    sc_.camera.rate_hz = 10.0;
    sc_.start.z() = start_yaw_deg;
    sim_ = simulate(sc_, seed);
    write_simulation(dir_.str(), sim_, "scan", seed);
    write_camera_stream(sc_, seed, dir_.str(), 0);
    seq_ = read_rgbd_sequence(dir_.str());
    fusion::RunOptions ro;
    ro.relative_motion = true;
    ro.smooth = true;
    fused_ = fusion::run_fusion(sim_.dataset, fusion::default_fusion_config(), ro);
  }
  /// The fused odometry with its covariance, as `fusionmap fuse` writes it (filtered or smoothed).
  OdometrySource fused(bool smoothed) const {
    const auto& s = smoothed ? fused_.smoothed : fused_.filtered;
    OdometrySource odom(fusion::to_trajectory(s), smoothed ? "fused.smoothed.tum" : "fused.tum");
    const std::string csv = dir_.file(smoothed ? "fused.smoothed.csv" : "fused.csv");
    write_text_file(csv, fusion::format_diagnostics(s));
    odom.set_covariances(read_odometry_covariance(csv, true));
    return odom;
  }
  const Scenario& scenario() const { return sc_; }
  const SimulationResult& sim() const { return sim_; }
  const RgbdSequence& seq() const { return seq_; }
  const fusion::FusionRun& fusion_run() const { return fused_; }

 private:
  test::TempDir dir_;
  Scenario sc_;
  SimulationResult sim_;
  RgbdSequence seq_;
  fusion::FusionRun fused_;
};

std::vector<Eigen::Vector3d> points_of(const Cloud& c) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(c.size());
  for (const ColouredPoint& p : c) out.push_back(p.p.cast<double>());
  return out;
}

struct MapFigures {
  std::size_t nodes = 0;
  long raw = 0, voxel = 0, covered_cells = 0;
  CloudAccuracy accuracy;
  std::vector<WallFit> walls;
  double worst_wall_m = 0.0;
};

/// The poses moved rigidly (in the plane) onto the truth: the nodes' mean heading error taken
/// out, about their mean position. What is left is the map's own shape, not its placement.
std::vector<Eigen::Isometry3d> rigidly_aligned(const MapRun& run, std::vector<Eigen::Isometry3d> poses,
                                               const Trajectory& gt) {
  double s = 0, c = 0;
  Eigen::Vector3d mean_est = Eigen::Vector3d::Zero(), mean_true = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const StampedPose& g = gt[std::min<std::size_t>(std::lround(run.nodes[i].t * 100.0), gt.size() - 1)];
    const double e = yaw_from_quat(Eigen::Quaterniond(poses[i].linear())) - yaw_from_quat(g.q);
    s += std::sin(e);
    c += std::cos(e);
    mean_est += poses[i].translation() / poses.size();
    mean_true += g.p / poses.size();
  }
  const Eigen::AngleAxisd undo(-std::atan2(s, c), Eigen::Vector3d::UnitZ());
  for (Eigen::Isometry3d& T : poses) {
    T.translation() = undo * (T.translation() - mean_est) + mean_true;
    T.linear() = undo.toRotationMatrix() * T.linear();
  }
  return poses;
}

enum class Poses { kNode, kOptimised, kOptimisedAligned };

MapFigures figures(const MapRun& run, const MapperOptions& opt, const Scene& scene, const WorldOptions& world,
                   Poses which, const Trajectory& gt) {
  MapFigures f;
  f.nodes = run.nodes.size();
  f.raw = run.raw_points();
  std::vector<Eigen::Isometry3d> poses = which == Poses::kNode ? node_poses(run.nodes) : optimized_poses(run);
  if (which == Poses::kOptimisedAligned) poses = rigidly_aligned(run, poses, gt);
  const Cloud cloud = assemble_cloud(run.nodes, poses, opt.cloud);
  const std::vector<Eigen::Vector3d> pts = points_of(cloud);
  f.voxel = static_cast<long>(pts.size());
  f.accuracy = cloud_accuracy(scene, pts);
  f.covered_cells = covered_surface_cells(scene, pts);
  f.walls = fit_room_walls(scene, world, pts);
  for (const WallFit& w : f.walls) f.worst_wall_m = std::max(f.worst_wall_m, w.worst_m);
  return f;
}

void print(const char* what, const MapFigures& f) {
  std::printf("%-28s %3zu nodes, %8ld raw, %7ld after the 1 cm voxel filter, %6ld surface cells covered; to the true "
              "surfaces mean %.1f mm, p95 %.1f mm; walls:",
              what, f.nodes, f.raw, f.voxel, f.covered_cells, 1e3 * f.accuracy.mean_m, 1e3 * f.accuracy.p95_m);
  for (const WallFit& w : f.walls) {
    std::printf(" %s %+.0f mm %+.2f deg (worst %.0f mm, %ld pts)", w.name.c_str(), 1e3 * w.offset_m,
                w.tilt_rad * 180 / kPi, 1e3 * w.worst_m, w.points);
  }
  std::printf("\n");
}

// The scan, the robot set down 30 degrees away from the filter's yaw prior (the heading
// problem). Turning in place, the heading is seen only through the IPS beacon's lever arm, and
// after 30 s its std is still 5.1 degrees: at the walls, 2.5-3.5 m from the robot, that is 22 cm
// or more at one sigma. So "walls within 2 cm of the true planes" cannot be reached on this
// scan, by any mapper fed this odometry; the test proves it from the filter's own covariance.
// What the mapper can give is a map whose shape is right, placed as well as the heading allows:
// measured (seed 7331), every wall's fitted line within 25 mm of the true one once the map's mean
// heading error (a rigid rotation) is taken out, with the smoothed odometry (offline, `fuse
// --smooth`); with the filtered one the first nodes keep the start's heading error (worst 99 mm
// after the same alignment). The figures, wall by wall, are printed.
TEST(MapperScan, SetDownThirtyDegreesOffTheFilterPrior) {
  const Scan scan(30.0, 30.0, 7331);
  const Scene scene(scan.scenario().world);
  const Calibration& calib = scan.sim().dataset.calibration;
  const MapperOptions opt;
  const MapRun truth = run_mapper(scan.seq(), calib, OdometrySource(scan.sim().dataset.groundtruth, "gt"), opt);
  const MapRun filtered = run_mapper(scan.seq(), calib, scan.fused(false), opt);
  const MapRun smoothed = run_mapper(scan.seq(), calib, scan.fused(true), opt);
  const WorldOptions& world = scan.scenario().world;
  const Trajectory& gt = scan.sim().dataset.groundtruth;
  const MapFigures t = figures(truth, opt, scene, world, Poses::kNode, gt);
  const MapFigures f = figures(filtered, opt, scene, world, Poses::kOptimised, gt);
  const MapFigures fa = figures(filtered, opt, scene, world, Poses::kOptimisedAligned, gt);
  const MapFigures sm = figures(smoothed, opt, scene, world, Poses::kOptimised, gt);
  const MapFigures sa = figures(smoothed, opt, scene, world, Poses::kOptimisedAligned, gt);
  print("true poses", t);
  print("filtered, optimised", f);
  print("filtered, optimised, aligned", fa);
  print("smoothed, optimised", sm);
  print("smoothed, optimised, aligned", sa);
  const double yaw_std = std::sqrt(scan.fusion_run().filtered.back().P(2, 2));
  std::printf("final yaw std %.2f deg: %.0f mm at the nearest wall (2.5 m)\n", yaw_std * 180 / kPi, 1e3 * yaw_std * 2.5);
  // The measure itself: with the true poses every wall is found, and within 3 mm (measured 1-2 mm).
  ASSERT_EQ(t.walls.size(), 4u);
  EXPECT_LT(t.worst_wall_m, 0.003);
  // The floor: one sigma of the final heading moves the nearest wall by far more than 2 cm, and
  // the maps are off by more than 2 cm (measured 103 mm filtered, 106 mm smoothed).
  EXPECT_GT(yaw_std * 2.5, 0.1);
  EXPECT_GT(f.worst_wall_m, 0.02);
  EXPECT_GT(sm.worst_wall_m, 0.02);
  // The map's shape (smoothed, rigid heading error out): every wall found and within 3.75 cm
  // (measured 25 mm), the points as near the true surfaces as with the true poses (21.9 against
  // 20.4 mm mean).
  ASSERT_EQ(sa.walls.size(), 4u);
  EXPECT_LT(sa.worst_wall_m, 0.0375);
  EXPECT_LT(sa.accuracy.mean_m, 1.2 * t.accuracy.mean_m);
  // Smoothed beats filtered in place as well (mean 40.6 against 54.1 mm to the true surfaces).
  EXPECT_LT(sm.accuracy.mean_m, f.accuracy.mean_m);
}

/// The frames of seq from t0 to t1.
RgbdSequence window(RgbdSequence seq, double t0, double t1) {
  std::erase_if(seq.frames, [&](const RgbdEntry& e) { return e.t < t0 - 1e-6 || e.t > t1 + 1e-6; });
  return seq;
}


// The paper's map-density experiment (Section III-C, Fig. 4): 2 s of the scan at 0.2 rad/s,
// from 2 s to 4 s. Base: visual odometry with the gyro prior at 1 Hz (started at the true pose,
// a favour, so that its map can be held against the room), the mapper at its auto
// rate (1 Hz); proposed: the fused odometry, auto rate (10 Hz). Both at the mapper's defaults
// (RGBD/LinearUpdate 0.1 m, AngularUpdate 0.1 rad, decimation 4, 4 m, 1 cm voxel), then both
// with the update thresholds off, as the RTAB-Map table has it. Counted: the points as
// RTAB-Map's assembled cloud counts them (after decimation and the voxel filter), the distinct
// 1 cm cells of the true surfaces within 1 cm of a point, and the points' distance to the truth.
// Measured (seed 7331):
//   base 1 Hz, defaults:         3 nodes,  47,034 points, 18,938 cells, mean 21.0 mm, p95 61.7 mm
//   proposed 10 Hz, defaults:    5 nodes,  74,915 points, 22,604 cells, mean 53.5 mm, p95 187.2 mm
//   base 1 Hz, thresholds 0:     the same 3 nodes (at 1 Hz every node has turned 0.1 rad)
//   proposed 10 Hz, thresholds 0: 21 nodes, 251,183 points, 53,430 cells, mean 53.4 mm
// So: 1.59x the points at the defaults (the paper: 2.24x), but only 1.19x the covered surface:
// most of the gain is surface seen again. The thresholds, not the rate, decide the density
// (5.4x the points with them off). And the proposed map is the less accurate one here: in these
// first 2 s of the turn the fused heading is still being acquired (6-8 degrees off), while the
// visual odometry, started at the true pose, turns accurately for 2 s.
TEST(MapperScan, DensityBaseAt1HzAgainstProposedAt10Hz) {
  const Scan scan(5.0, 0.0, 7331);
  const Scene scene(scan.scenario().world);
  const Calibration& calib = scan.sim().dataset.calibration;
  const Trajectory& gt = scan.sim().dataset.groundtruth;
  const WorldOptions& world = scan.scenario().world;
  VoOptions vo;
  vo.max_rate_hz = 1.0;
  vo.use_gyro_prior = true;
  const VoRun vr = run_vo(scan.seq(), calib, scan.sim().dataset.imu, vo);
  const OdometrySource base_odom(started_at_truth(vo_trajectory(vr), gt), "vo.tum");
  const OdometrySource fused = scan.fused(false);
  const RgbdSequence seq = window(scan.seq(), 2.0, 4.0);
  MapperOptions defaults, every;
  every.nodes.linear_update_m = every.nodes.angular_update_rad = 0.0;
  const MapRun base = run_mapper(seq, calib, base_odom, defaults);
  const MapRun proposed = run_mapper(seq, calib, fused, defaults);
  const MapRun base_every = run_mapper(seq, calib, base_odom, every);
  const MapRun proposed_every = run_mapper(seq, calib, fused, every);
  std::printf("rates: base %.2f Hz (VO %zu poses), proposed %.2f Hz\n", base.detection_rate_hz, vr.steps.size(),
              proposed.detection_rate_hz);
  const MapFigures b = figures(base, defaults, scene, world, Poses::kOptimised, gt);
  const MapFigures p = figures(proposed, defaults, scene, world, Poses::kOptimised, gt);
  const MapFigures be = figures(base_every, every, scene, world, Poses::kOptimised, gt);
  const MapFigures pe = figures(proposed_every, every, scene, world, Poses::kOptimised, gt);
  print("base 1 Hz, defaults", b);
  print("proposed 10 Hz, defaults", p);
  print("base 1 Hz, thresholds 0", be);
  print("proposed 10 Hz, thresholds 0", pe);
  EXPECT_NEAR(base.detection_rate_hz, 1.0, 0.05);
  EXPECT_NEAR(proposed.detection_rate_hz, 10.0, 0.05);
  EXPECT_GT(p.nodes, b.nodes);
  EXPECT_GT(p.voxel, 1.3 * b.voxel);
  EXPECT_GT(p.covered_cells, b.covered_cells);
  // Much of the gain is re-observed surface: the covered surface grows less than the points.
  EXPECT_LT(static_cast<double>(p.covered_cells) / b.covered_cells, static_cast<double>(p.voxel) / b.voxel);
  EXPECT_EQ(be.nodes, b.nodes);
  EXPECT_GE(pe.nodes, 19u);
  EXPECT_GT(pe.voxel, 3 * p.voxel);
  // Accuracy bounds at 1.5x of the measured means.
  EXPECT_LT(b.accuracy.mean_m, 0.0315);
  EXPECT_LT(p.accuracy.mean_m, 0.080);
}

}  // namespace
}  // namespace fusionmap::mapping
