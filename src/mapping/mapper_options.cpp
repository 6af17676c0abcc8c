#include "mapping/mapper_options.hpp"

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/yaml_reader.hpp"

namespace fusionmap::mapping {

void MapperOptions::validate(const std::string& where) const {
  auto check = [&](bool ok, const char* key, const char* why) {
    if (!ok) throw ConfigError(where, fmt::format("mapper.{}", key), why);
  };
  check(nodes.detection_rate_hz >= 0, "nodes.detection_rate_hz", "must be >= 0 (0 = auto)");
  check(nodes.linear_update_m >= 0, "nodes.linear_update_m", "must be >= 0");
  check(nodes.angular_update_rad >= 0, "nodes.angular_update_rad", "must be >= 0");
  check(nodes.max_pose_gap_s > 0, "nodes.max_pose_gap_s", "must be > 0");
  check(cloud.decimation >= 1 && cloud.decimation <= 64, "cloud.decimation", "must be in [1, 64]");
  check(cloud.min_depth_m > 0, "cloud.min_depth_m", "must be > 0");
  check(cloud.max_depth_m > cloud.min_depth_m, "cloud.max_depth_m", "must exceed min_depth_m");
  check(cloud.voxel_size_m >= 0, "cloud.voxel_size_m", "must be >= 0 (0 = no voxel filter)");
  check(grid.cell_size_m >= 0.005 && grid.cell_size_m <= 1.0, "grid.cell_size_m", "must be in [0.005, 1] m");
  check(grid.max_range_m > 0, "grid.max_range_m", "must be > 0");
  check(grid.obstacle_max_height_m > grid.ground_max_height_m, "grid.obstacle_max_height_m",
        "must exceed ground_max_height_m");
  check(grid.hit_log_odds > 0, "grid.hit_log_odds", "must be > 0");
  check(grid.miss_log_odds < 0, "grid.miss_log_odds", "must be < 0");
  check(grid.clamp_log_odds > 0, "grid.clamp_log_odds", "must be > 0");
}

MapperOptions load_mapper_options(const std::string& path) {
  YamlReader root = YamlReader::from_file(path);
  YamlReader r = root.child("mapper");
  MapperOptions o;
  if (r.has("nodes")) {
    YamlReader n = r.child("nodes");
    n.read("detection_rate_hz", o.nodes.detection_rate_hz);
    n.read("linear_update_m", o.nodes.linear_update_m);
    n.read("angular_update_rad", o.nodes.angular_update_rad);
    n.read("max_pose_gap_s", o.nodes.max_pose_gap_s);
    n.finish();
  }
  if (r.has("cloud")) {
    YamlReader c = r.child("cloud");
    c.read("decimation", o.cloud.decimation);
    c.read("min_depth_m", o.cloud.min_depth_m);
    c.read("max_depth_m", o.cloud.max_depth_m);
    c.read("voxel_size_m", o.cloud.voxel_size_m);
    c.finish();
  }
  if (r.has("grid")) {
    YamlReader g = r.child("grid");
    g.read("cell_size_m", o.grid.cell_size_m);
    g.read("max_range_m", o.grid.max_range_m);
    g.read("ground_max_height_m", o.grid.ground_max_height_m);
    g.read("obstacle_max_height_m", o.grid.obstacle_max_height_m);
    g.read("hit_log_odds", o.grid.hit_log_odds);
    g.read("miss_log_odds", o.grid.miss_log_odds);
    g.read("clamp_log_odds", o.grid.clamp_log_odds);
    g.finish();
  }
  r.finish();
  root.finish();
  o.validate(path);
  return o;
}

}  // namespace fusionmap::mapping
