// Loop closure on a rendered run with drifting odometry: wheels and IMU without the IPS, on the
// v 0.3, w 0.78 path, which comes back to its start after one lap. Proximity detection finds the
// places seen again, PnP verifies them, and the optimised trajectory is better than the
// odometry it was given; a wrong link planted by hand is rejected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <cstdio>
#include <thread>

#include "eval/metrics.hpp"
#include "fusion/runner.hpp"
#include "io/csv.hpp"
#include "mapping/loop_closure.hpp"
#include "mapping/mapper.hpp"
#include "sim/camera_writer.hpp"
#include "sim/simulator.hpp"
#include "rendered_run.hpp"
#include "test_util.hpp"
#include "vo/vo_runner.hpp"

namespace fusionmap::mapping {
namespace {

Trajectory as_trajectory(const NodeList& nodes, const std::vector<Eigen::Isometry3d>& poses) {
  Trajectory t;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    StampedPose p;
    p.t = nodes[i].t;
    p.p = poses[i].translation();
    p.q = Eigen::Quaterniond(poses[i].linear()).normalized();
    t.push_back(p);
  }
  return t;
}

double ate(const Trajectory& gt, const Trajectory& est) {
  AteOptions o;
  o.align = AlignMode::kNone;
  return compute_ate(gt, est, o).translation_m.mean;
}

/// 50 s of the v 0.3, w 0.78 path (one lap and a bit) rendered at 10 Hz, once per build
/// (rendered_run.hpp: the four tests here share it).
using Lap = test::RenderedRun;

const Lap& lap() {
  static const Lap l = test::rendered_run("paper_v030_w078", 50.0, 10.0, 2);
  return l;
}

/// The lap dead-reckoned: wheels and IMU only, started at the true pose and heading.
Trajectory dead_reckoning(const Lap& l) {
  fusion::FusionConfig cfg = fusion::default_fusion_config();
  cfg.ips.enabled = false;
  cfg.initialize_from_ips = false;
  cfg.heading_hypotheses = 1;
  cfg.initial_state = {l.sc.start.x(), l.sc.start.y(), l.sc.start.z() + start_yaw_offset(l.sc, 2), 0, 0, 0, 0, 0, 0, 0};
  cfg.initial_estimate_covariance = {1e-6, 1e-6, 1e-6, 0.01, 0.01, 0.01, 0.1, 0.1, 1e-5, 1e-3};
  return fusion::to_trajectory(fusion::run_fusion(l.sim.dataset, cfg).filtered);
}

TEST(MapperLoop, ProximityLinksTakeOutTheDeadReckoningDrift) {
  const Lap& l = lap();
  const SimulationResult& sim = l.sim;
  const std::string& dir = l.dir;
  const Trajectory odom = dead_reckoning(l);
  const RgbdSequence seq = read_rgbd_sequence(dir);
  const MapperOptions opt;
  const MapRun run = run_mapper(seq, sim.dataset.calibration, OdometrySource(odom, "dead reckoning"), opt);
  const Trajectory& gt = sim.dataset.groundtruth;
  const double before = ate(gt, as_trajectory(run.nodes, node_poses(run.nodes)));
  const double after = ate(gt, as_trajectory(run.nodes, optimized_poses(run)));
  std::printf("loop: %zu nodes, %d proximity links (%d verified, %d rejected); odometry ATE %.1f mm, optimised %.1f mm\n",
              run.nodes.size(), run.links_of(LinkType::kProximity), run.proximity_tried, run.graph.rejected_links,
              1e3 * before, 1e3 * after);
  EXPECT_GT(run.links_of(LinkType::kProximity), 0) << "the loop was not found";
  // Measured: 3 proximity links (1 rejected) beside the visual words' loop links; ATE 112.8 ->
  // 60.7 mm. (With two candidates per node and no words: 5 links, each within 7 mm and 0.003 rad
  // of the true relative pose, 59.4 mm.)
  EXPECT_LT(after, 0.7 * before);
  EXPECT_LT(after, 0.0891);

  // A wrong link planted by hand: node 5 claimed to be 1 m ahead of the last node, facing back.
  std::vector<Link> links = run.links;
  const int last = static_cast<int>(run.nodes.size()) - 1;
  links.push_back({last, 5, LinkType::kLoop, {1.0, 0.0, 3.0}, Eigen::Matrix3d(Eigen::Vector3d(2500, 2500, 2500).asDiagonal())});
  std::vector<Pose2> initial;
  for (const MapNode& n : run.nodes) initial.push_back(planar(n.T_map_base));
  const GraphResult planted = optimize_graph(initial, links, GraphOptions{});
  ASSERT_GE(planted.rejected_links, 1);
  EXPECT_EQ(planted.rejected.front(), static_cast<int>(links.size()) - 1);
}

// Appearance: the same lap with the dead-reckoned odometry pulled 3 cm/s off along x (1.5 m by
// the end), and proximity detection off: the visual words alone find places seen before, without
// the odometry's position; PnP verifies them, and the optimised trajectory is far better than the
// odometry.
TEST(MapperLoop, VisualWordsFindALoopTheOdometryHasDriftedFarFrom) {
  const Lap& l = lap();
  Trajectory odom = dead_reckoning(l);
  for (StampedPose& p : odom) p.p.x() += 0.03 * p.t;
  const RgbdSequence seq = read_rgbd_sequence(l.dir);
  MapperOptions words_only;
  words_only.graph.proximity_radius_m = 0.0;
  const MapRun run = run_mapper(seq, l.sim.dataset.calibration, OdometrySource(odom, "drifting"), words_only);
  MapperOptions proximity_only;
  proximity_only.graph.loop_min_score = 0.0;
  const MapRun prox = run_mapper(seq, l.sim.dataset.calibration, OdometrySource(odom, "drifting"), proximity_only);
  const Trajectory& gt = l.sim.dataset.groundtruth;
  const double before = ate(gt, as_trajectory(run.nodes, node_poses(run.nodes)));
  const double after = ate(gt, as_trajectory(run.nodes, optimized_poses(run)));
  std::printf("words: %d hypotheses verified, %d loop links (%d rejected), %d words; odometry ATE %.1f mm, optimised "
              "%.1f mm; proximity alone: %d links\n",
              run.loop_tried, run.links_of(LinkType::kLoop), run.graph.rejected_links, run.vocabulary_words,
              1e3 * before, 1e3 * after, prox.links_of(LinkType::kProximity));
  // Measured: 4 loop links (1 rejected), 745.6 -> 290.6 mm; proximity alone (radius 1 m, on
  // the drifted positions): 2 links.
  EXPECT_GT(run.links_of(LinkType::kLoop), 0) << "the visual words did not find the loop";
  EXPECT_LT(after, 0.7 * before);
  EXPECT_LT(after, 0.436);
}

// Long-term memory on the drifting lap: with every update over the time budget, the nodes outside
// short-term memory leave working memory for the database, 20 per update, so working memory
// stays bounded; at the loop, the proximity candidate is brought back from the database,
// verified, and the loop still closes. The cloud rebuilt from the database for the nodes in
// long-term memory matches the one kept in RAM (to the stored images' JPEG and 1 mm depth).
TEST(MapperLoop, LongTermMemoryBoundsWorkingMemoryAndRetrievesAtTheLoop) {
  const Lap& l = lap();
  const Trajectory odom = dead_reckoning(l);
  const RgbdSequence seq = read_rgbd_sequence(l.dir);
  const Calibration& calib = l.sim.dataset.calibration;
  MapperOptions opt;
  opt.memory.time_threshold_ms = 1e-6;
  test::TempDir dir;
  MapDatabase db(dir.file("map.db"));
  const MapRun run = run_mapper(seq, calib, OdometrySource(odom, "dead reckoning"), opt, {}, &db);
  const MapRun all = run_mapper(seq, calib, OdometrySource(odom, "dead reckoning"), opt);  // No database: no LTM.
  const Trajectory& gt = l.sim.dataset.groundtruth;
  const double before = ate(gt, as_trajectory(run.nodes, node_poses(run.nodes)));
  const double after = ate(gt, as_trajectory(run.nodes, optimized_poses(run)));
  const int wm_max = *std::max_element(run.working_memory.begin(), run.working_memory.end());
  int in_ltm = 0;
  long ram_points = 0;
  for (const MapNode& n : run.nodes) {
    in_ltm += !n.in_working_memory;
    ram_points += static_cast<long>(n.cloud_in_base.size());
  }
  const Cloud from_db = assemble_cloud(run.nodes, node_poses(run.nodes), opt.cloud, db, seq.intrinsics, calib.T_base_camera);
  const Cloud in_ram = assemble_cloud(all.nodes, node_poses(all.nodes), opt.cloud);
  std::printf("LTM: %zu nodes, working memory at most %d (%d at the end), %d in LTM; %d moved out, %d brought back; "
              "%d proximity and %d loop links (all in RAM: %d and %d); ATE %.1f -> %.1f mm; cloud %zu points from "
              "the database, %zu kept in RAM; points in RAM %ld of %ld\n",
              run.nodes.size(), wm_max, run.working_memory.back(), in_ltm, run.transferred, run.retrieved,
              run.links_of(LinkType::kProximity), run.links_of(LinkType::kLoop), all.links_of(LinkType::kProximity),
              all.links_of(LinkType::kLoop), 1e3 * before, 1e3 * after, from_db.size(), in_ram.size(), ram_points,
              run.raw_points());
  EXPECT_EQ(run.nodes.size(), all.nodes.size());
  EXPECT_EQ(run.raw_points(), all.raw_points());
  EXPECT_GT(run.transferred, 0);
  EXPECT_GT(in_ltm, static_cast<int>(run.nodes.size()) / 2);
  // Short-term memory (5 s, a node every 0.1 m or 0.1 rad) and what was brought back.
  EXPECT_LT(wm_max, 60);
  EXPECT_GT(run.retrieved, 0);
  EXPECT_GT(run.links_of(LinkType::kProximity) + run.links_of(LinkType::kLoop), 0) << "the loop was not closed";
  EXPECT_LT(after, 0.8 * before);
  EXPECT_LT(ram_points, run.raw_points() / 2);
  EXPECT_NEAR(static_cast<double>(from_db.size()), static_cast<double>(in_ram.size()), 0.01 * in_ram.size());
  // The database holds every node's words and grid, and per-update statistics.
  EXPECT_EQ(db.statistics().size(), run.nodes.size());
  const StoredNode first = db.load_node(1);
  EXPECT_TRUE(first.has_words && first.has_grid);
  EXPECT_EQ(first.grid.obstacles.size(), run.nodes[0].grid.obstacles.size());
}

// The fused odometry (IPS, wheels, IMU) with the filter's covariance as absolute priors and its
// relative-motion covariance on the odometry links: the optimised map is never worse than the
// odometry it was given (at most 1.1x its ATE), and with the heading gate on, no node is made
// before the fused heading is known to 2 degrees.
TEST(MapperLoop, WithFusedOdometryTheOptimisedMapIsNoWorseThanItsOdometry) {
  const Lap& l = lap();
  fusion::RunOptions ro;
  ro.relative_motion = true;
  const fusion::FusionRun fused = fusion::run_fusion(l.sim.dataset, fusion::default_fusion_config(), ro);
  OdometrySource odom(fusion::to_trajectory(fused.filtered), "fused");
  test::TempDir out;
  write_text_file(out.file("fused.csv"), fusion::format_diagnostics(fused.filtered));
  odom.set_covariances(read_odometry_covariance(out.file("fused.csv"), true));
  ASSERT_TRUE(odom.has_relative_covariance());
  const RgbdSequence seq = read_rgbd_sequence(l.dir);
  const MapRun run = run_mapper(seq, l.sim.dataset.calibration, odom, MapperOptions{});
  const Trajectory& gt = l.sim.dataset.groundtruth;
  const double before = ate(gt, as_trajectory(run.nodes, node_poses(run.nodes)));
  const double after = ate(gt, as_trajectory(run.nodes, optimized_poses(run)));
  // The same without the relative-motion columns: the links get the configured stand-in.
  OdometrySource plain(fusion::to_trajectory(fused.filtered), "fused");
  std::vector<StampedCovariance> absolute = odom.covariances();
  for (StampedCovariance& c : absolute) c.has_relative = false;
  plain.set_covariances(absolute);
  const MapRun stand_in = run_mapper(seq, l.sim.dataset.calibration, plain, MapperOptions{});
  const double after_stand_in = ate(gt, as_trajectory(stand_in.nodes, optimized_poses(stand_in)));
  std::printf("fused: %zu nodes, %d priors, %d links with the relative covariance (%d of unknown motion), %d proximity links (%d rejected); "
              "odometry ATE %.1f mm, optimised %.1f mm (%.1f mm with the stand-in link weights)\n",
              run.nodes.size(), run.priors, run.relative_links, run.unknown_motion_links, run.links_of(LinkType::kProximity),
              run.graph.rejected_links, 1e3 * before, 1e3 * after, 1e3 * after_stand_in);
  EXPECT_EQ(run.priors, static_cast<int>(run.nodes.size()));
  EXPECT_EQ(run.relative_links, static_cast<int>(run.nodes.size()) - 1);
  EXPECT_LT(run.unknown_motion_links, run.relative_links / 4);
  EXPECT_LE(after, 1.1 * before);

  MapperOptions gated;
  gated.nodes.max_heading_std_rad = 2.0 * M_PI / 180.0;
  const MapRun g = run_mapper(seq, l.sim.dataset.calibration, odom, gated);
  ASSERT_FALSE(g.nodes.empty());
  const double first = g.nodes.front().t;
  double t_known = -1;
  for (const auto& s : fused.filtered) {
    if (std::sqrt(s.P(2, 2)) <= gated.nodes.max_heading_std_rad) {
      t_known = s.t;
      break;
    }
  }
  std::printf("heading gate: %d frames held back, first node at %.1f s (heading std <= 2 deg from %.1f s)\n",
              g.heading_unknown, first, t_known);
  EXPECT_GT(g.heading_unknown, 0);
  EXPECT_GE(first, t_known - 0.1);
}

// The other three paper scenarios, 30 s each rendered at 10 Hz, with the fused odometry and its
// covariances: the optimised map is not much worse than the odometry (at most 1.15x its ATE).
// It is not better either: measured 12.0 -> 12.3, 11.9 -> 12.1, 11.6 -> 12.9 mm (1.11x; 1.09x on
// the renders before the camera's noise was drawn by table, with the same mapper). Loop and
// proximity links carry a fixed 2 cm / 0.02 rad and the priors come from the same filter as the
// odometry links (issue 28, point 2).
TEST(MapperLoop, OnTheOtherPaperScenariosTheOptimisedMapIsNoWorseThanTheFused) {
  for (const char* name : {"paper_v015_w039", "paper_v015_w078", "paper_v030_w039"}) {
    test::TempDir dir;
    const SimulationResult sim = test::simulated_run(name, 30.0, 10.0, 5, dir.str()).sim;
    fusion::RunOptions ro;
    ro.relative_motion = true;
    const fusion::FusionRun fused = fusion::run_fusion(sim.dataset, fusion::default_fusion_config(), ro);
    OdometrySource odom(fusion::to_trajectory(fused.filtered), "fused");
    write_text_file(dir.file("fused.csv"), fusion::format_diagnostics(fused.filtered));
    odom.set_covariances(read_odometry_covariance(dir.file("fused.csv"), true));
    const MapRun run = run_mapper(read_rgbd_sequence(dir.str()), sim.dataset.calibration, odom, MapperOptions{});
    const double before = ate(sim.dataset.groundtruth, as_trajectory(run.nodes, node_poses(run.nodes)));
    const double after = ate(sim.dataset.groundtruth, as_trajectory(run.nodes, optimized_poses(run)));
    std::printf("%s: %zu nodes, %d proximity and %d loop links (%d rejected); fused ATE %.1f mm, optimised %.1f mm\n",
                name, run.nodes.size(), run.links_of(LinkType::kProximity), run.links_of(LinkType::kLoop),
                run.graph.rejected_links, 1e3 * before, 1e3 * after);
    EXPECT_LE(after, 1.15 * before) << name;
  }
}

}  // namespace
}  // namespace fusionmap::mapping

namespace fusionmap::mapping {
namespace {

/// Keeps every core busy (twice over) for its lifetime: the competing load of a loaded robot.
/// It holds the test machine's lock exclusively meanwhile, so that the real-time ROS tests
/// (tests/ros/ros_test_env.sh) do not run beside it.
class CompetingLoad {
 public:
  CompetingLoad() : lock_fd_(machine_lock()) {
    const unsigned n = 2 * std::max(1u, std::thread::hardware_concurrency());
    for (unsigned i = 0; i < n; ++i) {
      threads_.emplace_back([this, i] {
        volatile double x = 1.0 + i;
        while (!stop_.load(std::memory_order_relaxed)) x = std::sqrt(x * x + 1.0);
      });
    }
  }
  ~CompetingLoad() {
    stop_ = true;
    for (std::thread& t : threads_) t.join();
    if (lock_fd_ >= 0) {
      ::flock(lock_fd_, LOCK_UN);
      ::close(lock_fd_);
    }
  }

 private:
  static int machine_lock() {
    std::filesystem::create_directories(FUSIONMAP_TEST_CACHE_DIR);
    const std::string path = std::string(FUSIONMAP_TEST_CACHE_DIR) + "/machine.lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd >= 0) ::flock(fd, LOCK_EX);
    return fd;
  }
  int lock_fd_;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

struct MappedOnce {
  MapRun run;
  Cloud cloud;
  GlobalGrid grid;
  double median_update_ms = 0.0;
};

MappedOnce map_once(const RgbdSequence& seq, const Calibration& calib, const Trajectory& odom, const MapperOptions& opt,
                    MapDatabase& db) {
  MappedOnce m;
  m.run = run_mapper(seq, calib, OdometrySource(odom, "dead reckoning"), opt, {}, &db);
  const std::vector<Eigen::Isometry3d> poses = optimized_poses(m.run);
  m.cloud = assemble_cloud(m.run.nodes, poses, opt.cloud, db, seq.intrinsics, calib.T_base_camera);
  std::vector<LocalGrid> locals;
  for (const MapNode& n : m.run.nodes) locals.push_back(n.grid);
  m.grid = assemble_grid(locals, poses, opt.grid);
  std::vector<double> u = m.run.update_ms;
  std::nth_element(u.begin(), u.begin() + u.size() / 2, u.end());
  m.median_update_ms = u[u.size() / 2];
  return m;
}

bool same_mat(const cv::Mat& a, const cv::Mat& b) {
  return a.size == b.size && a.type() == b.type() && (a.empty() || cv::norm(a, b, cv::NORM_INF) == 0.0);
}

}  // namespace

// Load decides nothing: the same input mapped on a quiet machine and beside a load that keeps
// every core busy twice over gives the same map: every node, link and optimised pose, the cloud
// and the grid, and the database's contents but for the update timings. The wall-clock time
// threshold is off by default (as RTAB-Map's Rtabmap/TimeThr), and working memory is bounded by a
// node count (max_working_memory, as Rtabmap/MemoryThr), small here so that nodes go to long-term
// memory and come back.
TEST(MapperDeterminism, ACompetingLoadChangesNothingInTheMap) {
  const Lap& l = lap();
  const Trajectory odom = dead_reckoning(l);
  const RgbdSequence seq = read_rgbd_sequence(l.dir);
  const Calibration& calib = l.sim.dataset.calibration;
  MapperOptions opt;
  ASSERT_EQ(opt.memory.time_threshold_ms, 0.0) << "the time threshold must be off by default";
  opt.memory.max_working_memory = 20;
  test::TempDir dir;
  MapDatabase quiet_db(dir.file("quiet.db")), loaded_db(dir.file("loaded.db"));
  const MappedOnce quiet = map_once(seq, calib, odom, opt, quiet_db);
  MappedOnce loaded;
  {
    CompetingLoad load;
    loaded = map_once(seq, calib, odom, opt, loaded_db);
  }
  std::printf("quiet: %zu nodes, %zu links, %d moved to LTM, %d back, median update %.1f ms; under load: median "
              "update %.1f ms; cloud %zu points, grid %d x %d\n",
              quiet.run.nodes.size(), quiet.run.links.size(), quiet.run.transferred, quiet.run.retrieved,
              quiet.median_update_ms, loaded.median_update_ms, quiet.cloud.size(), quiet.grid.width, quiet.grid.height);
  EXPECT_GT(quiet.run.transferred, 0) << "the case must exercise long-term memory";
  ASSERT_EQ(quiet.run.nodes.size(), loaded.run.nodes.size());
  EXPECT_EQ(quiet.run.transferred, loaded.run.transferred);
  EXPECT_EQ(quiet.run.retrieved, loaded.run.retrieved);
  EXPECT_EQ(quiet.run.working_memory, loaded.run.working_memory);
  ASSERT_EQ(quiet.run.links.size(), loaded.run.links.size());
  for (std::size_t i = 0; i < quiet.run.links.size(); ++i) {
    const Link &a = quiet.run.links[i], &b = loaded.run.links[i];
    ASSERT_TRUE(a.from == b.from && a.to == b.to && a.type == b.type) << "link " << i;
    EXPECT_EQ(a.measured.x, b.measured.x) << "link " << i;
    EXPECT_EQ(a.measured.y, b.measured.y) << "link " << i;
    EXPECT_EQ(a.measured.yaw, b.measured.yaw) << "link " << i;
    EXPECT_EQ(a.information, b.information) << "link " << i;
  }
  for (std::size_t i = 0; i < quiet.run.nodes.size(); ++i) {
    ASSERT_TRUE(quiet.run.optimized_pose(i).isApprox(loaded.run.optimized_pose(i), 0.0)) << "node " << i;
  }
  ASSERT_EQ(quiet.cloud.size(), loaded.cloud.size());
  for (std::size_t i = 0; i < quiet.cloud.size(); ++i) {
    const ColouredPoint &a = quiet.cloud[i], &b = loaded.cloud[i];
    ASSERT_TRUE(a.p == b.p && a.r == b.r && a.g == b.g && a.b == b.b) << "cloud point " << i;
  }
  EXPECT_EQ(quiet.grid.width, loaded.grid.width);
  EXPECT_EQ(quiet.grid.origin_m, loaded.grid.origin_m);
  EXPECT_EQ(quiet.grid.log_odds, loaded.grid.log_odds);
  // The databases: nodes with their images, words and local grids, links, vocabulary, and the
  // memory statistics; only update_ms may differ.
  const std::vector<StoredNode> qn = quiet_db.nodes(true), ln = loaded_db.nodes(true);
  ASSERT_EQ(qn.size(), ln.size());
  for (std::size_t i = 0; i < qn.size(); ++i) {
    ASSERT_EQ(qn[i].t, ln[i].t);
    ASSERT_TRUE(qn[i].T_map_base.isApprox(ln[i].T_map_base, 0.0));
    ASSERT_TRUE(same_mat(qn[i].frame.rgb, ln[i].frame.rgb)) << "node " << i << " colour";
    ASSERT_TRUE(same_mat(qn[i].frame.depth, ln[i].frame.depth)) << "node " << i << " depth";
    ASSERT_EQ(qn[i].words, ln[i].words) << "node " << i;
    ASSERT_TRUE(qn[i].grid.obstacles == ln[i].grid.obstacles && qn[i].grid.ground == ln[i].grid.ground) << "node " << i;
  }
  const std::vector<Link> ql = quiet_db.links(), ll = loaded_db.links();
  ASSERT_EQ(ql.size(), ll.size());
  for (std::size_t i = 0; i < ql.size(); ++i) {
    EXPECT_TRUE(ql[i].from == ll[i].from && ql[i].to == ll[i].to && ql[i].type == ll[i].type &&
                ql[i].measured.x == ll[i].measured.x && ql[i].information == ll[i].information)
        << "stored link " << i;
  }
  EXPECT_TRUE(same_mat(quiet_db.word_descriptors(), loaded_db.word_descriptors()));
  const std::vector<NodeStatistics> qs = quiet_db.statistics(), ls = loaded_db.statistics();
  ASSERT_EQ(qs.size(), ls.size());
  for (std::size_t i = 0; i < qs.size(); ++i) {
    EXPECT_EQ(qs[i].working_memory, ls[i].working_memory);
    EXPECT_EQ(qs[i].long_term_memory, ls[i].long_term_memory);
  }
}

}  // namespace fusionmap::mapping

namespace fusionmap::mapping {

// Multi-session: a map continued with a recording whose stamps restart starts a new session in the
// same database: no odometry link into its first node, its odometry frame its own (here 3 m and
// 1 rad away from the first's). An appearance loop joins it to the first session, and the
// optimised map puts both in one frame.
TEST(MapperSessions, ARestartedRecordingIsANewSessionJoinedAtALoop) {
  const Lap& l = lap();
  const Trajectory odom = dead_reckoning(l);
  const RgbdSequence seq = read_rgbd_sequence(l.dir);
  const Calibration& calib = l.sim.dataset.calibration;
  constexpr double kSplit = 24.05;  // The second recording's stamps are not the first's.
  RgbdSequence first = seq, second = seq;
  first.frames.clear();
  second.frames.clear();
  for (const RgbdEntry& e : seq.frames) {
    if (e.t < kSplit + 2.0) first.frames.push_back(e);
    if (e.t >= kSplit) {
      RgbdEntry r = e;
      r.t -= kSplit;  // The second recording's clock starts at 0.
      r.t_depth -= kSplit;
      second.frames.push_back(r);
    }
  }
  // The second recording's odometry: dead reckoning in a frame of its own.
  Eigen::Isometry3d T_other = Eigen::Isometry3d::Identity();
  T_other.translation() = Eigen::Vector3d(3.0, -2.0, 0.0);
  T_other.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Trajectory odom2;
  for (const StampedPose& p : odom) {
    if (p.t < kSplit - 0.5) continue;
    StampedPose q = p;
    q.t -= kSplit;
    const Eigen::Isometry3d T = T_other * p.T();
    q.p = T.translation();
    q.q = Eigen::Quaterniond(T.linear()).normalized();
    odom2.push_back(q);
  }
  MapperOptions opt;
  test::TempDir dir;
  MapDatabase db(dir.file("map.db"));
  const MapRun a = run_mapper(first, calib, OdometrySource(odom, "session 1"), opt, {}, &db);
  const MapRun b = run_mapper(second, calib, OdometrySource(odom2, "session 2"), opt, {}, &db);
  const int na = static_cast<int>(a.nodes.size());
  ASSERT_GT(b.nodes.size(), a.nodes.size());
  // The second session's nodes, optimised, against the truth at their original stamps.
  const Trajectory& gt = l.sim.dataset.groundtruth;
  Trajectory raw, opt_b;
  for (std::size_t i = static_cast<std::size_t>(na); i < b.nodes.size(); ++i) {
    StampedPose p;
    p.t = b.nodes[i].t + kSplit;
    p.p = b.nodes[i].T_map_base.translation();
    p.q = Eigen::Quaterniond(b.nodes[i].T_map_base.linear()).normalized();
    raw.push_back(p);
    const Eigen::Isometry3d T = b.optimized_pose(i);
    p.p = T.translation();
    p.q = Eigen::Quaterniond(T.linear()).normalized();
    opt_b.push_back(p);
  }
  int across = 0;
  for (const Link& k : b.links) across += k.type != LinkType::kOdometry && (k.from < na) != (k.to < na);
  const double before = ate(gt, raw), after = ate(gt, opt_b);
  std::printf("sessions: %d + %zu nodes, session starts %s; %d odometry links, %d closures across the sessions; second "
              "session ATE in the first's frame %.3f m as recorded, %.3f m optimised\n",
              na, b.nodes.size() - na, db.meta("session_starts").value_or("?").c_str(), b.links_of(LinkType::kOdometry),
              across, before, after);
  EXPECT_EQ(b.resumed_nodes, na);
  EXPECT_EQ(db.meta("session_starts").value_or(""), "0 " + std::to_string(na));
  EXPECT_EQ(b.links_of(LinkType::kOdometry), static_cast<int>(b.nodes.size()) - 2) << "no odometry link across";
  EXPECT_GT(across, 0) << "no loop joined the sessions";
  EXPECT_GT(before, 2.0);
  EXPECT_LT(after, 0.3);
}

}  // namespace fusionmap::mapping

namespace fusionmap::mapping {
namespace {

/// Each verified link's NEES (its error against the true relative pose, in its own covariance).
struct LinkErrors {
  std::vector<double> registration, fixed;  ///< Sorted.
  double max_error_m = 0;
  double median(const std::vector<double>& v) const { return v[v.size() / 2]; }
  /// The share within chi-square(3)'s 95 % bound (7.815): 0.95 when the covariance is right.
  double within(const std::vector<double>& v) const {
    return static_cast<double>(std::upper_bound(v.begin(), v.end(), 7.815) - v.begin()) / static_cast<double>(v.size());
  }
};

/// Every pair of the mapped nodes that proximity search could offer (older than short-term
/// memory, within its radius and angle, by the true poses), verified by PnP with each weighting.
LinkErrors link_errors(const MapRun& run, const CameraIntrinsics& K, const Eigen::Isometry3d& T_base_camera) {
  GraphLinkOptions g;
  g.loop_weights = "registration";
  GraphLinkOptions fixed = g;
  fixed.loop_weights = "fixed";
  const VoOptions vo;
  LinkErrors out;
  for (std::size_t j = 0; j < run.nodes.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const Pose2 a = planar(run.nodes[i].T_map_base), b = planar(run.nodes[j].T_map_base);
      if (run.nodes[j].t - run.nodes[i].t < g.stm_seconds || std::hypot(a.x - b.x, a.y - b.y) > g.proximity_radius_m ||
          std::abs(wrap_angle(a.yaw - b.yaw)) > g.proximity_max_angle_rad) {
        continue;
      }
      const Verification v = verify_link(run.nodes[i].features, run.nodes[j].features, K, T_base_camera, vo, g);
      if (!v.ok) continue;
      const Verification f = verify_link(run.nodes[i].features, run.nodes[j].features, K, T_base_camera, vo, fixed);
      const Pose2 truth = between(a, b);
      const Eigen::Vector3d e(v.measured.x - truth.x, v.measured.y - truth.y, wrap_angle(v.measured.yaw - truth.yaw));
      out.registration.push_back(e.dot(v.covariance.ldlt().solve(e)));
      out.fixed.push_back(e.dot(f.covariance.ldlt().solve(e)));
      out.max_error_m = std::max(out.max_error_m, e.head<2>().norm());
    }
  }
  std::sort(out.registration.begin(), out.registration.end());
  std::sort(out.fixed.begin(), out.fixed.end());
  return out;
}

// The weights of loop and proximity links against the truth: the lap mapped on its true
// trajectory (so that node poses are exact, and with the factory calibration the dataset gives),
// and every node pair that proximity search could offer verified by PnP. A link's NEES (3 dof)
// has median 2.37 and is under 7.815 for 95 % of the links when its covariance is right.
// Measured on the lap's first 8 s and last 10 s: 40 links, largest error 179 mm. The
// registration covariance (PnP's, the old node's depth errors, the calibration's) is
// over-confident: median NEES 19.4, 15 % within the bound (on the whole lap: 53 links, 12.7 and
// 21 %). Its errors grow with the distance and the turn between the views and are correlated
// between points, which a first-order model of independent errors does not capture. The fixed
// 2 cm / 0.02 rad is nearer: median 0.53, 80 % within (whole lap 0.98, 79 %). So the default
// stays fixed (graph.loop_weights).
TEST(MapperLoop, LinkWeightsAgainstTheTruthKeepTheFixedDefault) {
  const Lap& l = lap();
  RgbdSequence seq = read_rgbd_sequence(l.dir);
  // The lap's start and its return there, where the places seen again are (the rest adds none).
  std::erase_if(seq.frames, [](const RgbdEntry& f) { return f.t > 8.0 && f.t < 40.0; });
  MapperOptions no_links;
  no_links.graph.proximity_radius_m = 0;
  no_links.graph.loop_min_score = 0;
  const MapRun run = run_mapper(seq, l.sim.dataset.calibration, OdometrySource(l.sim.dataset.groundtruth, "truth"), no_links);
  const LinkErrors e = link_errors(run, seq.intrinsics, l.sim.dataset.calibration.T_base_camera);
  ASSERT_GE(e.fixed.size(), 30u);
  std::printf("%zu links against the truth, largest error %.1f mm; NEES median / share within chi2(3) 95 %%: "
              "registration %.2f / %.0f %%, fixed %.2f / %.0f %%\n",
              e.fixed.size(), 1e3 * e.max_error_m, e.median(e.registration), 100 * e.within(e.registration),
              e.median(e.fixed), 100 * e.within(e.fixed));
  EXPECT_EQ(MapperOptions().graph.loop_weights, "fixed");
  EXPECT_GT(e.median(e.registration), 2 * 2.37) << "the registration covariance has become consistent: make it the default";
  EXPECT_LT(e.median(e.fixed), 2.37) << "the fixed weights claim more than the links hold";
  EXPECT_GT(e.within(e.fixed), 0.7);
}

}  // namespace
}  // namespace fusionmap::mapping
