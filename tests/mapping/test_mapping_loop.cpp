// Loop closure on a rendered run with drifting odometry: wheels and IMU without the IPS, on the
// v 0.3, w 0.78 path, which comes back to its start after one lap. Proximity detection finds the
// places seen again, PnP verifies them, and the optimised trajectory is better than the
// odometry it was given; a wrong link planted by hand is rejected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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
