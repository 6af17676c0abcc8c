// The second half of node_mapper.sh: what fusionmap_mapper_node published and wrote while a
// rendered run played in real time through fusionmap_node and it, against `fusionmap map` on the
// same data.
//   check_mapper_output RECORDED.bag LIVE_MAP.db OFFLINE_DIR
// Passes when
//   - /tf has map -> odom (the mapper's) and odom -> base_link (the localization node's), and
//     their composition is finite and within 0.5 m of the mapper's own newest node;
//   - /map has at least one nav_msgs/OccupancyGrid with occupied and free cells;
//   - the database has the nodes of `fusionmap map` (OFFLINE_DIR/optimized.tum) within 3, and its
//     cloud (exported from the database alone) lies within 1 cm mean of OFFLINE_DIR/cloud.ply.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <string>
#include <unordered_map>

#include "io/ros_msgs.hpp"
#include "io/rosbag.hpp"
#include "io/trajectory_io.hpp"
#include "mapping/map_export.hpp"
#include "mapping/ply.hpp"

using namespace fusionmap;

namespace {

/// Reads nav_msgs/OccupancyGrid's width, height and cells (the layout genmsg serialises).
struct Grid {
  uint32_t width = 0, height = 0;
  long occupied = 0, free = 0;
};

Grid parse_grid(const std::vector<uint8_t>& d) {
  std::size_t at = 0;
  auto u32 = [&]() {
    uint32_t v;
    std::memcpy(&v, d.data() + at, 4);
    at += 4;
    return v;
  };
  Grid g;
  u32();                 // seq
  at += 8;               // stamp
  at += u32();           // frame_id
  at += 8;               // info.map_load_time
  at += 4;               // resolution
  g.width = u32();
  g.height = u32();
  at += 7 * 8;           // origin
  const uint32_t n = u32();
  for (uint32_t k = 0; k < n; ++k) {
    const auto v = static_cast<int8_t>(d[at + k]);
    g.occupied += v > 65;
    g.free += v >= 0 && v < 20;
  }
  return g;
}

/// Mean distance from each point of `a` to its nearest in `b` (a 5 cm hash grid, 27 cells).
double mean_nearest(const mapping::Cloud& a, const mapping::Cloud& b) {
  const double cell = 0.05;
  auto key = [&](const Eigen::Vector3f& p, int dx, int dy, int dz) {
    const long x = static_cast<long>(std::floor(p.x() / cell)) + dx, y = static_cast<long>(std::floor(p.y() / cell)) + dy,
               z = static_cast<long>(std::floor(p.z() / cell)) + dz;
    return (x * 73856093L) ^ (y * 19349663L) ^ (z * 83492791L);
  };
  std::unordered_multimap<long, const Eigen::Vector3f*> index;
  for (const auto& p : b) index.emplace(key(p.p, 0, 0, 0), &p.p);
  double sum = 0;
  for (const auto& p : a) {
    double best = cell;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto [lo, hi] = index.equal_range(key(p.p, dx, dy, dz));
          for (auto it = lo; it != hi; ++it) best = std::min(best, static_cast<double>((*it->second - p.p).norm()));
        }
    sum += best;
  }
  return a.empty() ? 1e9 : sum / static_cast<double>(a.size());
}

Eigen::Isometry3d iso(const ros::TransformStamped& t) { return Eigen::Translation3d(t.translation) * t.rotation; }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: check_mapper_output RECORDED.bag LIVE_MAP.db OFFLINE_DIR\n");
    return 2;
  }
  try {
    const Bag bag = read_bag(argv[1]);
    std::map<double, Eigen::Isometry3d> map_odom, odom_base;
    Grid last_grid;
    long grids = 0;
    for (const BagMessage& m : bag.messages) {
      const BagConnection& c = bag.connections.at(m.connection);
      if (c.topic == "/tf") {
        for (const ros::TransformStamped& t : ros::decode_tf_message(m.data).transforms) {
          if (t.header.frame_id == "map" && t.child_frame_id == "odom") map_odom[t.header.stamp] = iso(t);
          if (t.header.frame_id == "odom" && t.child_frame_id == "base_link") odom_base[t.header.stamp] = iso(t);
        }
      } else if (c.topic == "/map") {
        last_grid = parse_grid(m.data);
        ++grids;
      }
    }
    mapping::MapDatabase db(argv[2]);
    std::string note;
    const mapping::MapExport live = mapping::export_map(db, mapping::stored_options(db, note));
    const Trajectory offline_nodes = read_tum(std::string(argv[3]) + "/optimized.tum");
    const mapping::Cloud offline_cloud = mapping::read_ply(std::string(argv[3]) + "/cloud.ply");
    const double live_to_offline = mean_nearest(live.cloud, offline_cloud);
    const double offline_to_live = mean_nearest(offline_cloud, live.cloud);
    // The newest map -> odom with the odom -> base_link nearest its stamp, against the last node.
    double tree_gap = 1e9;
    if (!map_odom.empty() && !odom_base.empty() && !live.trajectory.empty()) {
      const auto& [t, T_map_odom] = *map_odom.rbegin();
      auto ob = odom_base.lower_bound(live.trajectory.back().t);
      if (ob == odom_base.end()) ob = std::prev(odom_base.end());
      const Eigen::Vector3d p = (T_map_odom * ob->second).translation();
      if (p.allFinite()) tree_gap = (p - live.trajectory.back().p).head<2>().norm();
      std::printf("tf: %zu map -> odom (last at %.2f s), %zu odom -> base_link; map -> odom -> base_link at %.2f s is "
                  "%.1f mm from the map's newest node\n",
                  map_odom.size(), t, odom_base.size(), ob->first, 1e3 * tree_gap);
    }
    std::printf("/map: %ld grids, the last %ux%u with %ld occupied and %ld free cells\n", grids, last_grid.width,
                last_grid.height, last_grid.occupied, last_grid.free);
    std::printf("map.db: %d nodes (%d optimised), cloud %zu points; fusionmap map: %zu nodes, %zu points; mean "
                "distance live -> offline %.2f mm, offline -> live %.2f mm\n",
                live.nodes, live.optimized, live.cloud.size(), offline_nodes.size(), offline_cloud.size(),
                1e3 * live_to_offline, 1e3 * offline_to_live);
    int failures = 0;
    auto check = [&](bool ok, const char* what) {
      if (!ok) {
        std::fprintf(stderr, "FAILED: %s\n", what);
        ++failures;
      }
    };
    check(!map_odom.empty(), "map -> odom on /tf");
    check(!odom_base.empty(), "odom -> base_link on /tf");
    check(tree_gap < 0.5, "map -> odom -> base_link at the newest node");
    check(grids > 0 && last_grid.occupied > 0 && last_grid.free > 0, "an occupancy grid on /map");
    check(std::abs(live.nodes - static_cast<int>(offline_nodes.size())) <= 3, "the nodes of fusionmap map, within 3");
    check(live.optimized == live.nodes, "every node optimised");
    check(live_to_offline < 0.01 && offline_to_live < 0.01, "the cloud within 1 cm mean of fusionmap map's");
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "check_mapper_output: %s\n", e.what());
    return 2;
  }
}
