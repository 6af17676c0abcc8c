// The live mapper (mapping/live_mapper.hpp) fed one message at a time, as fusionmap_mapper_node
// feeds it: the odometry at its own rate and the frames at theirs, each frame before the odometry
// that covers it. It must make the map `fusionmap map` makes from the same data.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstdio>

#include "fusion/runner.hpp"
#include "mapping/live_mapper.hpp"
#include "mapping/mapper.hpp"
#include "rendered_run.hpp"
#include "test_util.hpp"

namespace fusionmap::mapping {
namespace {

const test::RenderedRun& live_lap() {
  static const test::RenderedRun l = test::rendered_run("paper_v030_w078", 50.0, 10.0, 2);
  return l;
}

/// The fused odometry's (x, y, yaw) covariance of a sample.
Eigen::Matrix3d planar_covariance(const fusion::FusedSample& s) {
  Eigen::Matrix3d c;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c(r, k) = s.P(r, k);
  }
  return c;
}

TEST(LiveMapper, MessageByMessageItMakesTheMapOfTheWholeRun) {
  const test::RenderedRun& l = live_lap();
  const fusion::FusionRun fused = fusion::run_fusion(l.sim.dataset, fusion::default_fusion_config());
  const RgbdSequence seq = read_rgbd_sequence(l.dir);
  const Calibration& calib = l.sim.dataset.calibration;
  const MapperOptions opt;

  // Offline: the whole trajectory with its covariance (no relative-motion covariance: a live
  // odometry message carries none).
  OdometrySource odom(fusion::to_trajectory(fused.filtered), "fused");
  std::vector<StampedCovariance> cov;
  for (const fusion::FusedSample& s : fused.filtered) {
    StampedCovariance c;
    c.t = s.t;
    c.cov = planar_covariance(s);
    cov.push_back(c);
  }
  odom.set_covariances(cov);
  const MapRun offline = run_mapper(seq, calib, odom, opt);

  // Live: the messages in the order they would arrive, a frame when its stamp comes, the odometry
  // 0.15 s late (the filter's output lag), an update after each message.
  LiveMapper live(seq.intrinsics, calib, opt);
  std::size_t next_odom = 0;
  int optimisations = 0;
  for (const RgbdEntry& e : seq.frames) {
    while (next_odom < fused.filtered.size() && fused.filtered[next_odom].t + 0.15 <= e.t) {
      const fusion::FusedSample& s = fused.filtered[next_odom++];
      const Eigen::Matrix3d c = planar_covariance(s);
      live.add_odometry(s.t, fusion::to_trajectory({s}).front().T(), &c);
      optimisations += live.update().optimised;
    }
    RgbdFrame f;
    ASSERT_TRUE(load_frame(e, seq.depth_scale, f).ok);
    live.add_frame(std::move(f));
    optimisations += live.update().optimised;
  }
  for (; next_odom < fused.filtered.size(); ++next_odom) {
    const fusion::FusedSample& s = fused.filtered[next_odom];
    const Eigen::Matrix3d c = planar_covariance(s);
    live.add_odometry(s.t, fusion::to_trajectory({s}).front().T(), &c);
  }
  live.finish();
  const MapRun& run = live.run();
  ASSERT_EQ(run.nodes.size(), offline.nodes.size());
  for (std::size_t i = 0; i < run.nodes.size(); ++i) EXPECT_EQ(run.nodes[i].t, offline.nodes[i].t) << i;
  ASSERT_EQ(run.links.size(), offline.links.size());
  const std::vector<Eigen::Isometry3d> a = live.poses(), b = optimized_poses(offline);
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i].translation() - b[i].translation()).norm());
  std::printf("live: %zu nodes, %zu links (%d rejected), optimised %d times as it went; detection rate %.1f Hz; "
              "largest gap to the offline map %.3g mm; %ld frames dropped\n",
              run.nodes.size(), run.links.size(), run.graph.rejected_links, optimisations, live.detection_rate_hz(),
              1e3 * worst, live.dropped_frames());
  EXPECT_GT(optimisations, 0);
  EXPECT_EQ(run.graph.rejected, offline.graph.rejected);
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(live.dropped_frames(), 0);
  EXPECT_NEAR(live.detection_rate_hz(), 10.0, 1e-6);
  const std::optional<LiveMapper::Anchor> anchor = live.anchor();
  ASSERT_TRUE(anchor);
  EXPECT_EQ(anchor->t, run.nodes.back().t);
  EXPECT_EQ(live.grid().occupied(), assemble_grid([&] {
              std::vector<LocalGrid> g;
              for (const MapNode& n : offline.nodes) g.push_back(n.grid);
              return g;
            }(), b, opt.grid).occupied());
}

// Localization mode: the lap's first 26 s mapped into a database (on the true poses); its last 24 s then given to a
// live mapper in localization mode with an odometry in another frame (1 m, -0.5 m and 0.5 rad
// away) drifting 3 cm/s. No node is made and the database is not written; the frames register to
// the map, and the odometry carried by each registration's correction is the true pose.
TEST(LiveMapper, LocalizationRegistersToTheMapAndCorrectsADriftingOdometry) {
  const test::RenderedRun& l = live_lap();
  const fusion::FusionRun fused = fusion::run_fusion(l.sim.dataset, fusion::default_fusion_config());
  RgbdSequence first = read_rgbd_sequence(l.dir), second = first;
  std::erase_if(first.frames, [](const RgbdEntry& e) { return e.t >= 26.0; });
  std::erase_if(second.frames, [](const RgbdEntry& e) { return e.t < 26.0; });
  const Calibration& calib = l.sim.dataset.calibration;
  test::TempDir dir;
  const std::string db_path = dir.file("map.db");
  {
    MapDatabase db(db_path);
    // The map made on the true poses, so that the figures are the localization's own (a fused
    // map's first nodes carry the heading acquisition's error).
    run_mapper(first, calib, OdometrySource(l.sim.dataset.groundtruth, "truth"), MapperOptions{}, {}, &db);
  }
  // What the map holds: its nodes' stamps, links, optimised poses and options.
  const auto contents = [&] {
    const MapDatabase db(db_path);
    std::string out;
    for (const StoredNode& n : db.nodes(false)) out += fmt::format("{} {:.9f}\n", n.id, n.t);
    for (const Link& k : db.links()) out += fmt::format("{} {} {:.9f}\n", k.from, k.to, k.measured.x);
    for (const auto& p : db.optimized()) out += p ? fmt::format("{:.9f} {:.9f}\n", p->x, p->yaw) : "-\n";
    return out + db.meta("mapper_options").value_or("");
  };
  const std::string before = contents();
  const long map_nodes = [&] {
    const MapDatabase db(db_path);
    return static_cast<long>(db.nodes(false).size());
  }();

  // The odometry of the second part in its own frame, drifting.
  const Eigen::Isometry3d T_odom_map = Eigen::Translation3d(1.0, -0.5, 0.0) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  const auto odometry = [&](const fusion::FusedSample& s) {
    Eigen::Isometry3d T = fusion::to_trajectory({s}).front().T();
    T.translation().x() += 0.03 * (s.t - 26.0);
    return Eigen::Isometry3d(T_odom_map * T);
  };
  const OdometrySource truth_odometry(l.sim.dataset.groundtruth, "truth");
  LiveMapperOptions lo;
  lo.localization = true;
  std::size_t next = 0;
  std::vector<std::pair<double, double>> errors;  // (t, m) at each registration
  double odometry_error = 0;
  {
    MapDatabase db(db_path);
    LiveMapper live(second.intrinsics, calib, MapperOptions{}, &db, lo);
    for (const RgbdEntry& e : second.frames) {
      while (next < fused.filtered.size() && fused.filtered[next].t <= e.t) {
        const fusion::FusedSample& s = fused.filtered[next++];
        if (s.t >= 25.0) live.add_odometry(s.t, odometry(s), nullptr);
      }
      RgbdFrame f;
      ASSERT_TRUE(load_frame(e, second.depth_scale, f).ok);
      live.add_frame(std::move(f));
      if (!live.update().relocalized) continue;
      const LiveMapper::Anchor a = *live.anchor();
      const Eigen::Vector3d truth = truth_odometry.pose_at(a.t, 0.1)->translation();
      errors.push_back({a.t, (a.T_map_base.translation() - truth).head<2>().norm()});
      odometry_error = std::max(odometry_error, (a.T_world_base.translation() - truth).head<2>().norm());
    }
    live.finish();
    EXPECT_EQ(static_cast<long>(live.run().nodes.size()), map_nodes);
    std::vector<double> e;
    for (const auto& [t, m] : errors) e.push_back(m);
    std::sort(e.begin(), e.end());
    ASSERT_FALSE(e.empty()) << "no frame registered to the map";
    std::printf("localization: %ld of %ld frames tried registered to the map of %ld nodes (%ld more unconfirmed, %ld ill-posed), "
                "first at %.1f s; error against the truth median %.1f mm, largest %.1f mm; the odometry up to %.0f mm off\n",
                live.relocalizations(), live.localization_tries(), map_nodes, live.unconfirmed(), live.ill_posed(), errors.front().first,
                1e3 * e[e.size() / 2], 1e3 * e.back(), 1e3 * odometry_error);
    EXPECT_GE(live.relocalizations(), 5);
    EXPECT_LT(e[e.size() / 2], 0.03);
    EXPECT_GT(odometry_error, 1.0);
  }
  EXPECT_TRUE(contents() == before) << "localization changed the map";
}

}  // namespace
}  // namespace fusionmap::mapping
