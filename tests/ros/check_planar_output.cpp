// The second half of node_planar.sh: what fusionmap_node's planar engine published while a
// simulated run's bag played in real time (rosbag record of odometry/filtered, odometry/filtered_map
// and /tf), against `fuse --sorted` on the dataset the bag was written from.
//   check_planar_output RECORDED.bag DATASET_DIR FUSION_CONFIG.yaml
// Passes when
//   - the map estimate is fuse's at every published time, to 1 um, on the fixes as hedge_pos_a
//     carries them (their times in whole ms), and at least 95 % of fuse's outputs were published;
//   - the odom estimate is fuse's without the IPS, to 1 um;
//   - map -> odom composed with odom -> base_link (both from /tf) is the map estimate, to 1 um.
// It prints the gap against the dataset itself too: the 1 ms rounding of timestamp_ms.
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "core/angles.hpp"
#include "fusion/config.hpp"
#include "fusion/runner.hpp"
#include "io/dataset.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag.hpp"

using namespace fusionmap;

namespace {

struct Pose2 {
  double x, y, yaw;
};

using ByTime = std::map<long, Pose2>;  // Key: stamp in microseconds.
long key(double t) { return std::lround(t * 1e6); }

ByTime by_time(const std::vector<fusion::FusedSample>& s) {
  ByTime out;
  for (const auto& f : s) out[key(f.t)] = {f.x[0], f.x[1], f.x[2]};
  return out;
}

struct Gap {
  double max_m = 0, max_rad = 0;
  long matched = 0, unmatched = 0;
};

Gap compare(const ByTime& published, const ByTime& fused) {
  Gap g;
  for (const auto& [t, p] : published) {
    auto it = fused.find(t);
    if (it == fused.end()) {
      ++g.unmatched;
      continue;
    }
    ++g.matched;
    g.max_m = std::max(g.max_m, std::hypot(p.x - it->second.x, p.y - it->second.y));
    g.max_rad = std::max(g.max_rad, std::abs(wrap_angle(p.yaw - it->second.yaw)));
  }
  return g;
}

Eigen::Isometry3d iso(const ros::TransformStamped& t) { return Eigen::Translation3d(t.translation) * t.rotation; }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: check_planar_output RECORDED.bag DATASET_DIR FUSION_CONFIG.yaml\n");
    return 2;
  }
  try {
    fusion::FusionConfig cfg = fusion::load_fusion_config(argv[3]);
    cfg.finalize();
    DatasetReadOptions ro;
    ro.groundtruth = false;
    const Dataset d = read_dataset(argv[2], ro);
    Dataset carried = d;
    for (IpsFix& f : carried.ips) f.time_since_emission_s = f.t - std::llround(f.t_measured() * 1000.0) * 1e-3;
    fusion::RunOptions sorted;
    sorted.arrival_order = false;
    const fusion::FusionRun global = fusion::run_fusion(carried, cfg, sorted);
    const fusion::FusionRun raw = fusion::run_fusion(d, cfg, sorted);
    fusion::FusionConfig no_ips = cfg;
    no_ips.ips.enabled = false;
    no_ips.ips_heading.enabled = false;
    no_ips.initialize_from_ips = false;
    no_ips.heading_hypotheses = 1;
    no_ips.finalize();
    const fusion::FusionRun local = fusion::run_fusion(d, no_ips, sorted);

    const Bag bag = read_bag(argv[1]);
    ByTime map_est, odom_est;
    std::map<long, Eigen::Isometry3d> map_odom, odom_base;
    for (const BagMessage& m : bag.messages) {
      const BagConnection& c = bag.connections.at(m.connection);
      if (c.topic == "/odometry/filtered_map" || c.topic == "/odometry/filtered") {
        const ros::Odometry o = ros::decode_odometry(m.data);
        (c.topic == "/odometry/filtered" ? odom_est : map_est)[key(o.header.stamp)] = {
            o.position.x(), o.position.y(), yaw_from_quat(o.orientation)};
      } else if (c.topic == "/tf") {
        for (const ros::TransformStamped& t : ros::decode_tf_message(m.data).transforms) {
          if (t.header.frame_id == "map" && t.child_frame_id == "odom") map_odom[key(t.header.stamp)] = iso(t);
          if (t.header.frame_id == "odom" && t.child_frame_id == "base_link") odom_base[key(t.header.stamp)] = iso(t);
        }
      }
    }
    const Gap gm = compare(map_est, by_time(global.filtered));
    const Gap gr = compare(map_est, by_time(raw.filtered));
    const Gap go = compare(odom_est, by_time(local.filtered));
    std::printf("map estimate: %zu published, %zu from fuse --sorted; largest gap %.3g mm, %.3g mrad on the fixes as "
                "hedge_pos_a carries them (%ld unmatched); %.3g mm against the dataset itself\n",
                map_est.size(), global.filtered.size(), gm.max_m * 1e3, gm.max_rad * 1e3, gm.unmatched, gr.max_m * 1e3);
    std::printf("odom estimate: %zu published, %zu from fuse --sorted without the IPS; largest gap %.3g mm, %.3g mrad "
                "(%ld unmatched)\n",
                odom_est.size(), local.filtered.size(), go.max_m * 1e3, go.max_rad * 1e3, go.unmatched);
    double compose = 0, step = 0;
    long composed = 0;
    for (const auto& [t, T] : map_odom) {
      auto ob = odom_base.find(t);
      auto me = map_est.find(t);
      if (ob == odom_base.end() || me == map_est.end()) continue;
      const Eigen::Vector3d p = (T * ob->second).translation();
      compose = std::max(compose, std::hypot(p.x() - me->second.x, p.y() - me->second.y));
      ++composed;
    }
    for (auto it = odom_base.begin(); it != odom_base.end() && std::next(it) != odom_base.end(); ++it) {
      step = std::max(step, (std::next(it)->second.translation() - it->second.translation()).norm());
    }
    std::printf("tf: %zu map -> odom, %zu odom -> base_link; map -> odom -> base_link against the map estimate %.3g m "
                "over %ld; largest odom -> base_link step %.1f mm\n",
                map_odom.size(), odom_base.size(), compose, composed, step * 1e3);
    int failures = 0;
    auto check = [&](bool ok, const char* what) {
      if (!ok) {
        std::fprintf(stderr, "FAILED: %s\n", what);
        ++failures;
      }
    };
    check(gm.matched >= static_cast<long>(0.95 * global.filtered.size()), "95 % of fuse's map outputs published");
    check(gm.unmatched == 0, "every map output at a time fuse has");
    check(gm.max_m < 1e-6 && gm.max_rad < 1e-6, "the map estimate is fuse --sorted's");
    check(go.matched >= static_cast<long>(0.95 * local.filtered.size()), "95 % of the odom outputs published");
    check(go.max_m < 1e-6 && go.max_rad < 1e-6, "the odom estimate is fuse --sorted's without the IPS");
    check(composed >= gm.matched - 1 && compose < 1e-6, "map -> odom -> base_link is the map estimate");
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "check_planar_output: %s\n", e.what());
    return 2;
  }
}
