// The mapper over real and rendered frames: neighbouring views of the real Open3D frames agree;
// on the rendered scan the cloud lies on the simulator's true surfaces and the grid's obstacles
// on its walls and furniture; bad frames and missing poses are counted, not fatal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "io/trajectory_io.hpp"
#include "mapping/mapper.hpp"
#include "mapping/ply.hpp"
#include "sim/camera_writer.hpp"
#include "sim/scene.hpp"
#include "sim/simulator.hpp"
#include "rendered_run.hpp"
#include "test_util.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::mapping {
namespace {

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1.0 : v[static_cast<std::size_t>(q * (v.size() - 1))];
}

// The five real frames with their reference trajectory as odometry: every frame makes a node, and
// in the overlap of neighbouring views (points with a neighbour within 5 cm) the median distance
// to the nearest point of the other view is at most 2 cm.
TEST(MapperReal, NeighbouringViewsOfTheOpen3dFramesAgree) {
  const std::string dir = std::string(FUSIONMAP_TEST_DATA_DIR) + "/open3d-rgbd";
  const RgbdSequence seq = read_rgbd_sequence(dir);
  const std::vector<Eigen::Isometry3d> ref = read_open3d_log(dir + "/trajectory.log");
  Trajectory odom;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    StampedPose p;
    p.t = seq.frames[i].t;
    p.p = ref[i].translation();
    p.q = Eigen::Quaterniond(ref[i].linear());
    odom.push_back(p);
  }
  MapperOptions opt;
  opt.nodes.linear_update_m = opt.nodes.angular_update_rad = 0.0;
  const MapRun run = run_mapper(seq, Calibration{}, OdometrySource(odom, "trajectory.log"), opt);
  ASSERT_EQ(run.nodes.size(), 5u);
  for (std::size_t i = 0; i + 1 < run.nodes.size(); ++i) {
    Cloud a, b;
    append_transformed(run.nodes[i].cloud_in_base, run.nodes[i].T_map_base, a);
    append_transformed(run.nodes[i + 1].cloud_in_base, run.nodes[i + 1].T_map_base, b);
    const NeighbourIndex index(b, 0.05);
    std::vector<double> d;
    for (const ColouredPoint& p : a) {
      const double n = index.nearest(p.p);
      if (n >= 0) d.push_back(n);
    }
    const double overlap = static_cast<double>(d.size()) / a.size();
    std::printf("views %zu-%zu: %zu and %zu points, %.0f %% overlap, median distance %.2f mm, p95 %.2f mm\n", i, i + 1,
                a.size(), b.size(), 100 * overlap, 1e3 * quantile(d, 0.5), 1e3 * quantile(d, 0.95));
    // Measured: 100 % overlap, medians 7.9-8.6 mm (the bound is 2 cm; 1.5x of the worst here).
    EXPECT_GT(overlap, 0.5);
    EXPECT_LE(quantile(d, 0.5), 0.013);
  }
}

/// 12 s of the scan scenario (rotating in place at 0.2 rad/s after 2 s), rendered at 10 Hz, once
/// per build (rendered_run.hpp: two tests here share it).
class RenderedScan {
 public:
  RenderedScan() : run_(test::rendered_run("scan", 12.0, 10.0, 1)) {}
  const Scenario& scenario() const { return run_.sc; }
  const SimulationResult& sim() const { return run_.sim; }
  /// Shared between processes: read only.
  std::string dir() const { return run_.dir; }

 private:
  test::RenderedRun run_;
};

const RenderedScan& scan() {
  static const RenderedScan data;
  return data;
}

struct CloudTruth {
  double mean_m = 0, p95_m = 0;
};

CloudTruth distance_to_truth(const Cloud& cloud, const Scene& scene) {
  std::vector<double> d;
  d.reserve(cloud.size());
  for (const ColouredPoint& p : cloud) d.push_back(scene.distance_to_surface(p.p.cast<double>()));
  CloudTruth t;
  for (double v : d) t.mean_m += v / d.size();
  t.p95_m = quantile(d, 0.95);
  return t;
}

// With the true poses and the true camera, the map's points lie on the true surfaces to the
// depth noise; with the dataset's factory calibration (0.5 deg, 5 mm, 0.5 % off) they lie
// farther off. The grid's occupied cells are at walls and furniture.
TEST(MapperSim, TheScanMapLiesOnTheTrueSurfaces) {
  const RenderedScan& data = scan();
  const Scene scene(data.scenario().world);
  RgbdSequence seq = read_rgbd_sequence(data.dir());
  const OdometrySource odom(data.sim().dataset.groundtruth, "groundtruth.txt");
  MapperOptions opt;
  opt.nodes.detection_rate_hz = 10.0;
  const MapRun factory = run_mapper(seq, data.sim().dataset.calibration, odom, opt);
  Calibration exact = data.sim().dataset.calibration;
  exact.T_base_camera = data.sim().true_T_base_camera;
  seq.intrinsics = data.sim().true_camera;
  const MapRun run = run_mapper(seq, exact, odom, opt);
  ASSERT_GT(run.nodes.size(), 10u);
  const Cloud cloud = assemble_cloud(run.nodes, node_poses(run.nodes), opt.cloud);
  const Cloud cloud_f = assemble_cloud(factory.nodes, node_poses(factory.nodes), opt.cloud);
  const CloudTruth t = distance_to_truth(cloud, scene), tf = distance_to_truth(cloud_f, scene);
  std::printf("scan, true poses: %zu nodes, %ld raw points, %zu after the voxel filter; distance to the true "
              "surfaces mean %.1f mm, p95 %.1f mm (factory calibration: mean %.1f mm, p95 %.1f mm)\n",
              run.nodes.size(), run.raw_points(), cloud.size(), 1e3 * t.mean_m, 1e3 * t.p95_m, 1e3 * tf.mean_m,
              1e3 * tf.p95_m);
  // Measured: mean 15.5 mm, p95 50.6 mm (the D435's depth noise: 38 mm at 3 m, 67 mm at 4 m).
  EXPECT_LT(t.mean_m, 0.0233);
  EXPECT_LT(t.p95_m, 0.076);
  EXPECT_GT(tf.mean_m, t.mean_m);

  std::vector<LocalGrid> locals;
  for (const MapNode& n : run.nodes) locals.push_back(n.grid);
  const GlobalGrid grid = assemble_grid(locals, node_poses(run.nodes), opt.grid);
  int occupied = 0, near_surface = 0;
  for (int iy = 0; iy < grid.height; ++iy) {
    for (int ix = 0; ix < grid.width; ++ix) {
      if (grid.at(ix, iy) <= 0.619f) continue;
      ++occupied;
      const Eigen::Vector2d c = grid.origin_m + grid.cell_size_m * Eigen::Vector2d(ix + 0.5, iy + 0.5);
      double best = 1e9;
      for (double z : {0.1, 0.3, 0.6, 1.0, 1.4}) best = std::min(best, scene.distance_to_surface({c.x(), c.y(), z}));
      near_surface += best <= 0.1;
    }
  }
  std::printf("grid: %d x %d cells, %d occupied (%.1f %% within 0.1 m of a true surface), %d free\n", grid.width,
              grid.height, occupied, 100.0 * near_surface / std::max(occupied, 1), grid.free());
  EXPECT_GT(occupied, 100);
  EXPECT_GT(static_cast<double>(near_surface) / occupied, 0.9) << "measured 95.4 %";
  EXPECT_GT(grid.free(), 10 * occupied);
}

// The grid's cells are aligned to the map frame: the same map point falls in the same cell (same
// map coordinates) whatever else the map holds, so the cells of two maps of a room coincide.
TEST(MapperGrid, CellsAreAlignedToTheMapFrameWhateverTheExtent) {
  GridOptions opt;
  const Eigen::Vector2d wall(1.02, 2.03);
  auto cell_of_wall = [&](const Eigen::Vector2f& other) {
    LocalGrid g;
    g.sensor = Eigen::Vector2f(0.0f, 0.0f);
    g.obstacles = {Eigen::Vector2f(0.52f, 0.03f), other};
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.5, 2.0, 0.0);
    const GlobalGrid grid = assemble_grid({g}, {T}, opt);
    const Eigen::Vector2d k = grid.origin_m / grid.cell_size_m;
    EXPECT_NEAR(k.x(), std::round(k.x()), 1e-9);
    EXPECT_NEAR(k.y(), std::round(k.y()), 1e-9);
    const Eigen::Vector2d idx = ((wall - grid.origin_m) / grid.cell_size_m).array().floor().matrix();
    EXPECT_GT(grid.at(static_cast<int>(idx.x()), static_cast<int>(idx.y())), 0.5f);  // The wall's cell is occupied.
    return Eigen::Vector2d(grid.origin_m + grid.cell_size_m * idx);
  };
  const Eigen::Vector2d a = cell_of_wall(Eigen::Vector2f(-0.313f, 0.77f)), b = cell_of_wall(Eigen::Vector2f(-1.9871f, -0.4429f));
  EXPECT_NEAR((a - b).norm(), 0.0, 1e-9);
  EXPECT_NEAR(a.x(), 1.0, 1e-9);  // The cell [1.00, 1.05) x [2.00, 2.05).
  EXPECT_NEAR(a.y(), 2.0, 1e-9);
}

// A corrupt image is counted and skipped; frames with no odometry pose make no node and are
// counted; the run goes on.
TEST(MapperSim, BadFramesAndMissingPosesAreCountedNotFatal) {
  const RenderedScan& data = scan();
  test::TempDir copy;
  std::filesystem::copy(data.dir(), copy.str(), std::filesystem::copy_options::recursive);
  RgbdSequence seq = read_rgbd_sequence(copy.str());
  test::write_file(seq.frames[80].rgb_path, "not a png");
  Trajectory odom;
  for (const StampedPose& p : data.sim().dataset.groundtruth) {
    if (p.t >= 5.0) odom.push_back(p);  // Nothing before 5 s.
  }
  MapperOptions opt;
  opt.nodes.detection_rate_hz = 10.0;
  opt.nodes.linear_update_m = opt.nodes.angular_update_rad = 0.0;
  const MapRun run = run_mapper(seq, data.sim().dataset.calibration, OdometrySource(odom, "late.tum"), opt);
  EXPECT_EQ(run.no_pose, 48);  // Frames at 0.0 .. 4.7 s (within 0.2 s of 5 s: 4.8 and 4.9 get the first pose).
  EXPECT_EQ(run.bad_frames, 1);
  ASSERT_EQ(run.bad_frame_reasons.size(), 1u);
  EXPECT_NE(run.bad_frame_reasons[0].find(seq.frames[80].rgb_path), std::string::npos) << run.bad_frame_reasons[0];
  EXPECT_EQ(run.nodes.size(), 121u - 48u - 1u);
}

}  // namespace
}  // namespace fusionmap::mapping
