// The live mapper (mapping/live_mapper.hpp) fed one message at a time, as fusionmap_mapper_node
// feeds it: the odometry at its own rate and the frames at theirs, each frame before the odometry
// that covers it. It must make the map `fusionmap map` makes from the same data.
#include <gtest/gtest.h>

#include <cstdio>

#include "fusion/runner.hpp"
#include "mapping/live_mapper.hpp"
#include "mapping/mapper.hpp"
#include "rendered_run.hpp"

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

}  // namespace
}  // namespace fusionmap::mapping
