// REP-105 from one parameter set (fusion/rep105.hpp), on test2.bag with its wheel odometry
// biased by 8 % and Marvelmind fixes of the unbiased run added, in a map frame offset from odom:
// odom -> base_link must stay continuous (the fixes do not reach it), map -> base_link must follow
// the fixes, and map -> odom composed with odom -> base_link must be the global estimate.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "fusion/bag_test_util.hpp"
#include "fusion/rep105.hpp"

namespace fusionmap::fusion {

namespace {

using namespace bag_test;

/// Where the map is: odom's origin sits at (2, 1) m in it. Not turned: the IMU's absolute yaw,
/// fused in both estimates, shares the map's yaw reference (a map turned from it needs the
/// orientation fused as _differential).
Eigen::Isometry3d T_map_odom_true() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(2.0, 1.0, 0.0);
  return T;
}

struct FixBag {
  Bag bag;
  Trajectory truth_in_map;  ///< The unbiased run's base_link, in the map.
  BagFusionConfig cfg;      ///< rl_config with the hedgehog source.
};

/// The hedgehog 0.1 m ahead of base_link at 5 Hz, 2 cm noise.
FixBag fix_bag() {
  FixBag f;
  const Trajectory truth = fuse_bag(read_bag(test::kTest2Bag), rl_config()).filtered;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(0.1, 0.0, 0.3);
  f.bag = biased_bag();
  const uint32_t hedge = add_connection(f.bag, "/hedge_pos_a", "marvelmind_nav/hedge_pos_a", ros::hedge_pos_definition(false));
  Rng rng(3, "rep105_hedge");
  std::vector<BagMessage> extra;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const Eigen::Isometry3d T_map_base = T_map_odom_true() * pose_at(truth, k);
    f.truth_in_map.push_back({truth[k].t, T_map_base.translation(), Eigen::Quaterniond(T_map_base.linear())});
    if (k % 10 != 0) continue;
    const Eigen::Vector3d p = (T_map_base * mount).translation();
    ros::HedgePos h;
    h.address = 5;
    h.timestamp_ms = static_cast<int64_t>(k * 20);
    h.x_m = p.x() + rng.normal(0, 0.02);
    h.y_m = p.y() + rng.normal(0, 0.02);
    h.z_m = p.z();
    h.flags = 0x02;
    extra.push_back({hedge, truth[k].t, ros::encode(h)});
  }
  insert_sorted(f.bag, extra);
  f.cfg = rl_config();
  BagSource ips;
  ips.topic = "/hedge_pos_a";
  ips.config[kRlX] = ips.config[kRlY] = true;
  ips.T_base_sensor = mount;
  ips.noise_m = 0.02;
  f.cfg.ips.push_back(ips);
  return f;
}

Eigen::Isometry3d iso(const StampedPose& p) { return Eigen::Translation3d(p.p) * p.q; }

}  // namespace

TEST(Rep105, OdomStaysContinuousWhileMapFollowsTheFixes) {
  const FixBag f = fix_bag();
  const Rep105Run run = fuse_bag_rep105(f.bag, f.cfg);
  ASSERT_TRUE(run.local.health.ok());
  ASSERT_TRUE(run.global.health.ok());

  // The local estimate is the filter without the fixes, exactly.
  const Rep105Configs c = split_rep105(f.cfg);
  EXPECT_EQ(run.local.final_state, fuse_bag(f.bag, c.local).final_state);
  // One filter with the fixes fused into odom (the old single-filter setup, started where the map
  // puts the robot so that the fixes are accepted) steps at the fixes; the local one does not.
  BagFusionConfig one = f.cfg;
  one.place_at_first_fix = true;
  const StepStats one_steps = largest_step(fuse_bag(f.bag, one).filtered);
  const StepStats& local = run.odom_steps;
  const StepStats unbiased = largest_step(fuse_bag(read_bag(test::kTest2Bag), rl_config()).filtered);
  std::printf("between 50 Hz outputs, largest step / largest change of step: odom -> base_link %.4f / %.5f m "
              "(t=%.2f s); the unbiased run %.4f / %.5f m; one filter with the fixes %.4f / %.5f m (t=%.2f s)\n",
              local.largest_m, local.largest_jump_m, local.jump_at_t, unbiased.largest_m, unbiased.largest_jump_m,
              one_steps.largest_m, one_steps.largest_jump_m, one_steps.jump_at_t);
  // What the wheels and the IMU explain: as on the recording without bias (its speeds 8 % more).
  EXPECT_LT(local.largest_m, 1.1 * unbiased.largest_m);
  EXPECT_LT(local.largest_jump_m, 1.1 * unbiased.largest_jump_m);
  EXPECT_LT(local.largest_jump_m, 0.25 * one_steps.largest_jump_m);

  // map -> base_link follows the fixes: the biased odometry's drift is gone.
  auto final_gap = [&](const Trajectory& tr, const Eigen::Isometry3d& T) {
    const auto& truth = f.truth_in_map;
    const std::size_t k = std::min(truth.size(), tr.size()) - 1;
    return ((T * tr[k].p) - truth[k].p).head<2>().norm();
  };
  const double gap_global = final_gap(run.global.filtered, Eigen::Isometry3d::Identity());
  const double gap_local = final_gap(run.local.filtered, T_map_odom_true());
  std::printf("final gap to the unbiased run, in the map: global %.3f m, local (odom, placed by the true map -> odom) "
              "%.3f m\n",
              gap_global, gap_local);
  EXPECT_GT(gap_local, 0.2);
  EXPECT_LT(gap_global, 0.1 * gap_local);

  // map -> odom composed with odom -> base_link is the global estimate, at every output.
  ASSERT_GT(run.map_to_odom.size(), run.global.filtered.size() - 5);
  double worst = 0;
  std::size_t j = 0;
  for (const auto& T_map_odom : run.map_to_odom) {
    while (run.local.filtered[j].t < T_map_odom.t) ++j;
    std::size_t g = 0;
    while (run.global.filtered[g].t < T_map_odom.t) ++g;
    const Eigen::Isometry3d composed = iso(T_map_odom) * iso(run.local.filtered[j]);
    worst = std::max(worst, (composed.translation() - run.global.filtered[g].p).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Rep105, NeedsAbsoluteAndContinuousSources) {
  BagFusionConfig cfg = rl_config();
  EXPECT_FALSE(has_absolute_sources(cfg));
  EXPECT_THROW(fuse_bag_rep105(read_bag(test::kTest2Bag), cfg), Error);
  BagSource ips;
  ips.topic = "/hedge_pos_a";
  ips.config[kRlX] = ips.config[kRlY] = true;
  BagFusionConfig only_ips = cfg;
  only_ips.odometry.clear();
  only_ips.imu.clear();
  only_ips.ips.push_back(ips);
  EXPECT_THROW(fuse_bag_rep105(read_bag(test::kTest2Bag), only_ips), Error);
}

}  // namespace fusionmap::fusion
