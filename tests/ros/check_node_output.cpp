// The second half of the ROS node's integration tests (node_integration.sh, node_rep105.sh):
// reads what fusionmap_node published while a bag played into it (recorded by `rosbag record`),
// and checks it against `fuse-bag` on the same bag with the same parameters.
//   check_node_output RECORDED.bag INPUT.bag PARAMS.yaml [rep105]
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/rep105.hpp"
#include "fusion/rl_params.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag.hpp"

namespace fusionmap {

namespace {

std::string g_recorded, g_input, g_params, g_mode, g_global_params;

struct Published {
  std::vector<ros::Odometry> odometry;
  std::vector<ros::Odometry> odometry_map;  ///< With absolute sources.
  std::vector<ros::TransformStamped> tf;
};

Published read_published(const std::string& path) {
  const Bag bag = read_bag(path);
  Published p;
  for (const BagMessage* m : bag.on_topic("/odometry/filtered")) p.odometry.push_back(ros::decode_odometry(m->data));
  for (const BagMessage* m : bag.on_topic("/odometry/filtered_map")) {
    p.odometry_map.push_back(ros::decode_odometry(m->data));
  }
  for (const BagMessage* m : bag.on_topic("/tf")) {
    for (const auto& t : ros::decode_tf_message(m->data).transforms) p.tf.push_back(t);
  }
  return p;
}

/// The batch trajectory's position at t, linearly between its two samples around t.
Eigen::Vector3d position_at(const Trajectory& traj, double t) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t, [](const StampedPose& p, double s) { return p.t < s; });
  if (it == traj.begin()) return it->p;
  if (it == traj.end()) return traj.back().p;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return a.p + w * (b.p - a.p);
}

/// A trajectory of odometry messages.
Trajectory trajectory_of(const std::vector<ros::Odometry>& v) {
  Trajectory t;
  for (const ros::Odometry& o : v) t.push_back({o.header.stamp, o.position, o.orientation});
  return t;
}

/// The transforms of one parent -> child pair, by stamp.
Trajectory transforms(const std::vector<ros::TransformStamped>& tf, const std::string& parent, const std::string& child) {
  Trajectory t;
  for (const auto& x : tf)
    if (x.header.frame_id == parent && x.child_frame_id == child) t.push_back({x.header.stamp, x.translation, x.rotation});
  return t;
}

/// The distances of a published trajectory to the batch one at the same stamps, from `after`:
/// the largest and the median.
std::pair<double, double> gaps(const Trajectory& published, const Trajectory& batch, double after) {
  std::vector<double> d;
  for (const auto& p : published)
    if (p.t >= after) d.push_back((p.p - position_at(batch, p.t)).norm());
  if (d.empty()) return {0.0, 0.0};
  std::sort(d.begin(), d.end());
  return {d.back(), d[d.size() / 2]};
}

}  // namespace

/// diagnostic_msgs/DiagnosticArray, decoded here (the node's only message that fusionmap does not
/// read elsewhere).
struct Diagnostic {
  double t = 0.0;
  int level = 0;
  std::string name, message;
  std::map<std::string, std::string> values;
};

std::vector<Diagnostic> decode_diagnostics(const std::vector<uint8_t>& d) {
  std::size_t at = 0;
  auto u32 = [&] {
    if (at + 4 > d.size()) throw Error("diagnostics: cut short");
    uint32_t v = 0;
    std::memcpy(&v, d.data() + at, 4);
    at += 4;
    return v;
  };
  auto str = [&] {
    const uint32_t n = u32();
    if (at + n > d.size()) throw Error("diagnostics: cut short");
    std::string s(reinterpret_cast<const char*>(d.data()) + at, n);
    at += n;
    return s;
  };
  u32();  // seq
  const double t = u32() + 1e-9 * u32();
  str();  // frame_id
  std::vector<Diagnostic> out(u32());
  for (Diagnostic& s : out) {
    if (at >= d.size()) throw Error("diagnostics: cut short");
    s.t = t;
    s.level = static_cast<int8_t>(d[at++]);
    s.name = str();
    s.message = str();
    str();  // hardware_id
    for (uint32_t n = u32(); n > 0; --n) {
      const std::string key = str();
      s.values[key] = str();
    }
  }
  return out;
}

/// A recording cut where its stamps go back (the bag played again): each part in time order.
std::vector<Trajectory> by_play(const Trajectory& t) {
  std::vector<Trajectory> parts(1);
  for (const auto& p : t) {
    if (!parts.back().empty() && p.t < parts.back().back().t) parts.emplace_back();
    parts.back().push_back(p);
  }
  return parts;
}

/// The poses up to `t_end`, and the count after it.
Trajectory until(const Trajectory& t, double t_end) {
  Trajectory out;
  for (const auto& p : t)
    if (p.t <= t_end) out.push_back(p);
  return out;
}

TEST(RosNode, Rep105FramesMatchFuseBagsTwoEstimates) {
  if (g_mode != "rep105") GTEST_SKIP() << "the REP-105 run only";
  const fusion::RlParams params = fusion::read_rl_params(YAML::LoadFile(g_params), g_params);
  const std::string map = params.fusion.map_frame, odom = params.node.odom_frame, base = params.fusion.base_link_frame;
  const fusion::Rep105Run batch = fusion::fuse_bag_rep105(read_bag(g_input), params.fusion);
  const Published out = read_published(g_recorded);
  for (const auto& o : out.odometry) ASSERT_TRUE(o.header.frame_id == odom && o.child_frame_id == base);
  for (const auto& o : out.odometry_map) ASSERT_TRUE(o.header.frame_id == map && o.child_frame_id == base);
  EXPECT_EQ(transforms(out.tf, odom, base).size(), out.odometry.size());
  EXPECT_EQ(transforms(out.tf, map, odom).size(), out.odometry_map.size());

  // The bag was played twice: two parts, the second with the 4 s of clock after it.
  const std::vector<Trajectory> odom_plays = by_play(trajectory_of(out.odometry));
  const std::vector<Trajectory> map_plays = by_play(trajectory_of(out.odometry_map));
  const std::vector<Trajectory> odom_tf = by_play(transforms(out.tf, odom, base));
  const std::vector<Trajectory> map_tf = by_play(transforms(out.tf, map, odom));
  ASSERT_EQ(odom_plays.size(), 2u) << "the clock went back once";
  ASSERT_EQ(map_plays.size(), 2u);
  ASSERT_EQ(odom_tf.size(), 2u);
  ASSERT_EQ(map_tf.size(), 2u);
  const double t_end = batch.local.final_time;
  for (int play = 0; play < 2; ++play) {
    // Each estimate near fuse-bag's at its stamp; the map one after its start (the 3D filter
    // turns onto the path's heading from the fixes over the first seconds).
    const Trajectory node_odom = until(odom_plays[play], t_end), node_map = until(map_plays[play], t_end);
    ASSERT_GT(node_odom.size(), 100u);
    ASSERT_GT(node_map.size(), 100u);
    const auto [gap_odom, median_odom] = gaps(node_odom, batch.local.filtered, 0.0);
    const auto [gap_map, median_map] = gaps(node_map, batch.global.filtered, 10.0);
    // map -> odom composed with odom -> base_link (interpolated at the map estimate's stamp, as
    // a TF lookup would) is the published map estimate.
    double worst_tree = 0.0;
    const Trajectory &T_map_odom = map_tf[play], &T_odom_base = odom_tf[play];
    for (std::size_t k = 0; k < T_map_odom.size() && k < map_plays[play].size(); ++k) {
      const double t = T_map_odom[k].t;
      if (t < T_odom_base.front().t || t > T_odom_base.back().t) continue;
      const Eigen::Vector3d p_map = T_map_odom[k].q * position_at(T_odom_base, t) + T_map_odom[k].p;
      worst_tree = std::max(worst_tree, (p_map - map_plays[play][k].p).norm());
    }
    const fusion::StepStats steps = fusion::largest_step(node_odom), map_steps = fusion::largest_step(node_map);
    std::printf("node (REP-105), play %d: %zu odom and %zu map estimates; gap to fuse-bag at their stamps, largest / "
                "median: odom %.4f / %.4f m, map (after 10 s) %.4f / %.4f m; map -> odom -> base_link vs the map "
                "estimate %.2e m; largest change of step odom %.4f m, map %.4f m\n",
                play + 1, node_odom.size(), node_map.size(), gap_odom, median_odom, gap_map, median_map, worst_tree,
                steps.largest_jump_m, map_steps.largest_jump_m);
    EXPECT_LT(gap_odom, 0.1);
    EXPECT_LT(median_odom, 0.01);
    // Live, a hedge_pos fix is stamped when the node receives it, offline when it was recorded:
    // a few ms apart at twice real time. Where the 3D filter's map estimate jumps at a fix (up
    // to 0.15 m here), the two differ by up to the jump (0.12 m measured).
    EXPECT_LT(gap_map, 0.2);
    EXPECT_LT(median_map, 0.01);
    EXPECT_LT(worst_tree, 0.01);
    // Motion alone moves a 10 Hz step by millimetres; a fix fused into odom would move it by its
    // correction (map, above).
    EXPECT_LT(steps.largest_jump_m, 0.02);
    EXPECT_LT(steps.largest_jump_m, 0.5 * map_steps.largest_jump_m);
  }
  // After the second play the inputs stop while the clock goes on: outputs, predicted on from the
  // last measurement, for max_prediction_time, then none.
  Trajectory tail;
  for (const auto& p : odom_plays[1])
    if (p.t > t_end) tail.push_back(p);
  const double reach = tail.empty() ? 0.0 : tail.back().t - t_end;
  const double moved = tail.empty() ? 0.0 : (tail.back().p - until(odom_plays[1], t_end).back().p).norm();
  std::printf("after the inputs stopped: %zu outputs, the last %.2f s after the last measurement, %.3f m on\n",
              tail.size(), reach, moved);
  EXPECT_GT(tail.size(), 5u);
  EXPECT_GT(reach, 1.5);
  EXPECT_LE(reach, params.node.max_prediction_s + 1e-6);
  EXPECT_GT(moved, 0.1) << "predicted with the robot's speed (0.3 m/s)";

  // /diagnostics: each source's rate while the bag plays, a warning once it is silent.
  const Bag recorded = read_bag(g_recorded);
  std::vector<Diagnostic> odom_diag;
  std::set<std::string> names;
  for (const BagMessage* m : recorded.on_topic("/diagnostics")) {
    for (const Diagnostic& s : decode_diagnostics(m->data)) {
      names.insert(s.name);
      if (s.name == "fusionmap_node: /odom") odom_diag.push_back(s);
    }
  }
  for (const char* n : {"fusionmap_node: /odom", "fusionmap_node: /imu/data", "fusionmap_node: /hedge_pos_a",
                        "fusionmap_node: odom estimate", "fusionmap_node: map estimate"}) {
    EXPECT_TRUE(names.count(n)) << n;
  }
  ASSERT_GT(odom_diag.size(), 5u);
  long ok_at_rate = 0;
  for (const Diagnostic& s : odom_diag) {
    if (s.level == 0 && std::stod(s.values.at("rate (Hz)")) > 40 && std::stod(s.values.at("rate (Hz)")) < 60) ++ok_at_rate;
  }
  const Diagnostic& last = odom_diag.back();
  std::printf("/diagnostics: %zu arrays for /odom, %ld of them OK at 40-60 Hz (it is 50 Hz); the last: level %d, "
              "'%s'\n",
              odom_diag.size(), ok_at_rate, last.level, last.message.c_str());
  EXPECT_GT(ok_at_rate, static_cast<long>(odom_diag.size()) / 2);
  EXPECT_EQ(last.level, 1) << "silent after the bag";
  EXPECT_NE(last.message.find("no message for"), std::string::npos) << last.message;
}

TEST(RosNode, TwoNodesMakeTheTreeAsRobotLocalizationsSetup) {
  if (g_mode != "two_nodes") GTEST_SKIP() << "the two-node run only";
  const fusion::RlParams local = fusion::read_rl_params(YAML::LoadFile(g_params), g_params);
  const fusion::RlParams global = fusion::read_rl_params(YAML::LoadFile(g_global_params), g_global_params);
  const Bag input = read_bag(g_input);
  const fusion::BagFusionRun batch_local = fusion::fuse_bag(input, local.fusion);
  const fusion::BagFusionRun batch_global = fusion::fuse_bag(input, global.fusion);
  const Bag bag = read_bag(g_recorded);
  std::vector<ros::Odometry> lo, gl;
  for (const BagMessage* m : bag.on_topic("/local/odometry/filtered")) lo.push_back(ros::decode_odometry(m->data));
  for (const BagMessage* m : bag.on_topic("/global/odometry/filtered")) gl.push_back(ros::decode_odometry(m->data));
  std::vector<ros::TransformStamped> tf;
  for (const BagMessage* m : bag.on_topic("/tf")) {
    for (const auto& t : ros::decode_tf_message(m->data).transforms) tf.push_back(t);
  }
  ASSERT_GT(lo.size(), 100u);
  ASSERT_GT(gl.size(), 100u);
  for (const auto& o : lo) ASSERT_EQ(o.header.frame_id, "odom");
  for (const auto& o : gl) ASSERT_EQ(o.header.frame_id, "map") << "world_frame map: the estimate is in map";
  const Trajectory odom_base = transforms(tf, "odom", "base_link"), map_odom = transforms(tf, "map", "odom");
  ASSERT_GT(map_odom.size(), 100u) << "the global node publishes map -> odom";
  EXPECT_EQ(transforms(tf, "map", "base_link").size(), 0u) << "never map -> base_link (REP-105)";
  const auto [gap_local, median_local] = gaps(trajectory_of(lo), batch_local.filtered, 0.0);
  const auto [gap_global, median_global] = gaps(trajectory_of(gl), batch_global.filtered, 10.0);
  // map -> odom (global) composed with odom -> base_link (local) is the global estimate.
  const Trajectory global_traj = trajectory_of(gl);
  double worst_tree = 0.0;
  long composed = 0;
  for (const auto& T : map_odom) {
    if (T.t < odom_base.front().t || T.t > odom_base.back().t) continue;
    const Eigen::Vector3d p_map = T.q * position_at(odom_base, T.t) + T.p;
    auto it = std::find_if(global_traj.begin(), global_traj.end(), [&](const StampedPose& p) { return p.t == T.t; });
    if (it == global_traj.end()) continue;
    worst_tree = std::max(worst_tree, (p_map - it->p).norm());
    ++composed;
  }
  std::printf("two nodes: %zu local and %zu global estimates, %zu map -> odom; gap to fuse-bag, largest / median: local "
              "%.4f / %.4f m, global (after 10 s) %.4f / %.4f m; map -> odom -> base_link vs the global estimate at "
              "%ld stamps: %.2e m\n",
              lo.size(), gl.size(), map_odom.size(), gap_local, median_local, gap_global, median_global, composed,
              worst_tree);
  EXPECT_LT(gap_local, 0.1);
  EXPECT_LT(median_local, 0.01);
  EXPECT_LT(gap_global, 0.2);  // As in the REP-105 run: fixes stamped on receipt live.
  EXPECT_LT(median_global, 0.01);
  EXPECT_GT(composed, 100);
  EXPECT_LT(worst_tree, 0.01);
}

TEST(RosNode, PublishesWhereFuseBagEndsWithItsTransform) {
  if (!g_mode.empty()) GTEST_SKIP() << "the test2 run only";
  const fusion::RlParams params = fusion::read_rl_params(YAML::LoadFile(g_params), g_params);
  const fusion::BagFusionRun batch = fusion::fuse_bag(read_bag(g_input), params.fusion);
  const Published out = read_published(g_recorded);
  ASSERT_GT(out.odometry.size(), 100u) << "too few estimates published";

  // Frames (REP-105), increasing stamps, and a covariance that is a covariance.
  for (std::size_t i = 0; i < out.odometry.size(); ++i) {
    const ros::Odometry& o = out.odometry[i];
    ASSERT_EQ(o.header.frame_id, "odom");
    ASSERT_EQ(o.child_frame_id, "base_link");
    if (i > 0) {
      ASSERT_GT(o.header.stamp, out.odometry[i - 1].header.stamp);
    }
    for (int k = 0; k < 6; ++k) {
      ASSERT_TRUE(o.pose_covariance(k, k) > 0 && std::isfinite(o.pose_covariance(k, k)));
      ASSERT_TRUE(o.twist_covariance(k, k) > 0 && std::isfinite(o.twist_covariance(k, k)));
    }
  }

  // The final estimate: at fuse-bag's final time, within 1 cm of its final position.
  const ros::Odometry& last = out.odometry.back();
  const Eigen::Vector3d final_batch = batch.final_state.head<3>();
  const double gap = (last.position - final_batch).norm();
  const double yaw_gap = std::abs(wrap_angle(rpy_from_quat(last.orientation).z() - batch.final_state[5]));
  std::printf("node: %zu estimates; final t=%.3f s (%.5f, %.5f, %.5f); fuse-bag t=%.3f s (%.5f, %.5f, %.5f): "
              "%.2e m, yaw %.2e rad apart\n",
              out.odometry.size(), last.header.stamp, last.position.x(), last.position.y(), last.position.z(),
              batch.final_time, final_batch.x(), final_batch.y(), final_batch.z(), gap, yaw_gap);
  EXPECT_NEAR(last.header.stamp, batch.final_time, 1e-6);
  EXPECT_LT(gap, 0.01);
  EXPECT_LT(yaw_gap, 0.01);

  // Along the way: each estimate near fuse-bag's trajectory at its stamp (they differ only where
  // a late message had not arrived yet when the node published).
  double worst = 0.0;
  for (const ros::Odometry& o : out.odometry) {
    worst = std::max(worst, (o.position - position_at(batch.filtered, o.header.stamp)).norm());
  }
  std::printf("largest gap to fuse-bag's trajectory along the run: %.4f m\n", worst);
  EXPECT_LT(worst, 0.1);  // 0.02 m measured; more when the machine is loaded and messages come later.

  // The transform: odom -> base_link, one per estimate, equal to its pose.
  std::map<double, const ros::TransformStamped*> tf_at;
  for (const auto& t : out.tf) {
    if (t.header.frame_id == "odom" && t.child_frame_id == "base_link") tf_at[t.header.stamp] = &t;
  }
  EXPECT_EQ(tf_at.size(), out.odometry.size());
  long matched = 0;
  for (const ros::Odometry& o : out.odometry) {
    auto it = tf_at.find(o.header.stamp);
    if (it == tf_at.end()) continue;
    ++matched;
    EXPECT_LT((it->second->translation - o.position).norm(), 1e-12);
    EXPECT_LT(it->second->rotation.angularDistance(o.orientation), 1e-9);
  }
  EXPECT_EQ(matched, static_cast<long>(out.odometry.size()));
}

}  // namespace fusionmap

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc < 4 || argc > 6) {
    std::fprintf(stderr, "usage: check_node_output RECORDED.bag INPUT.bag PARAMS.yaml [rep105 | two_nodes GLOBAL.yaml]\n");
    return 2;
  }
  if (argc >= 5) fusionmap::g_mode = argv[4];
  if (argc == 6) fusionmap::g_global_params = argv[5];
  fusionmap::g_recorded = argv[1];
  fusionmap::g_input = argv[2];
  fusionmap::g_params = argv[3];
  return RUN_ALL_TESTS();
}
