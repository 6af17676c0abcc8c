#include "mapping/mapper_options.hpp"

#include <fmt/format.h>

#include <type_traits>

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
  check(nodes.max_heading_std_rad >= 0, "nodes.max_heading_std_rad", "must be >= 0 (0 = off)");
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
  check(graph.stm_seconds >= 0, "graph.stm_seconds", "must be >= 0");
  check(graph.proximity_radius_m >= 0, "graph.proximity_radius_m", "must be >= 0 (0 = no proximity detection)");
  check(graph.proximity_max_angle_rad > 0, "graph.proximity_max_angle_rad", "must be > 0");
  check(graph.max_candidates >= 0, "graph.max_candidates", "must be >= 0");
  check(graph.loop_min_score >= 0 && graph.loop_min_score <= 1, "graph.loop_min_score", "must be in [0, 1] (0 = off)");
  check(graph.min_inliers >= 6, "graph.min_inliers", "must be >= 6");
  check(graph.loop_weights == "registration" || graph.loop_weights == "fixed", "graph.loop_weights",
        "must be registration or fixed");
  check(graph.loop_sigma_m > 0 && graph.loop_sigma_rad > 0, "graph.loop_sigma_m", "link stds must be > 0");
  check(graph.calibration_rotation_std_rad >= 0 && graph.calibration_translation_std_m >= 0 &&
            graph.calibration_scale_std >= 0,
        "graph.calibration_rotation_std_rad", "calibration stds must be >= 0");
  check(graph.odometry_sigma_floor_m > 0 && graph.odometry_sigma_floor_rad > 0, "graph.odometry_sigma_floor_m",
        "odometry std floors must be > 0");
  check(graph.odometry_sigma_per_m >= 0 && graph.odometry_sigma_per_rad >= 0, "graph.odometry_sigma_per_m",
        "must be >= 0");
  check(graph.max_error_sigmas > 0, "graph.max_error_sigmas", "must be > 0");
  check(memory.time_threshold_ms >= 0, "memory.time_threshold_ms", "must be >= 0 (0 = off)");
  check(memory.max_working_memory >= 0, "memory.max_working_memory", "must be >= 0 (0 = no limit)");
  check(memory.transfer_batch >= 1, "memory.transfer_batch", "must be >= 1");
  check(memory.max_retrieved >= 0, "memory.max_retrieved", "must be >= 0");
  check(database.synchronous == "full" || database.synchronous == "normal", "database.synchronous",
        "must be full or normal");
}

namespace {

/// Every key of config/mapper.yaml, section by section, with the field it sets: the one list that
/// the reader and the writer share.
template <class F>
void for_each_key(MapperOptions& o, F&& f) {
  f("nodes", "detection_rate_hz", o.nodes.detection_rate_hz);
  f("nodes", "linear_update_m", o.nodes.linear_update_m);
  f("nodes", "angular_update_rad", o.nodes.angular_update_rad);
  f("nodes", "max_pose_gap_s", o.nodes.max_pose_gap_s);
  f("nodes", "max_heading_std_rad", o.nodes.max_heading_std_rad);
  f("cloud", "decimation", o.cloud.decimation);
  f("cloud", "min_depth_m", o.cloud.min_depth_m);
  f("cloud", "max_depth_m", o.cloud.max_depth_m);
  f("cloud", "voxel_size_m", o.cloud.voxel_size_m);
  f("grid", "cell_size_m", o.grid.cell_size_m);
  f("grid", "max_range_m", o.grid.max_range_m);
  f("grid", "ground_max_height_m", o.grid.ground_max_height_m);
  f("grid", "obstacle_max_height_m", o.grid.obstacle_max_height_m);
  f("grid", "hit_log_odds", o.grid.hit_log_odds);
  f("grid", "miss_log_odds", o.grid.miss_log_odds);
  f("grid", "clamp_log_odds", o.grid.clamp_log_odds);
  GraphLinkOptions& x = o.graph;
  f("graph", "stm_seconds", x.stm_seconds);
  f("graph", "proximity_radius_m", x.proximity_radius_m);
  f("graph", "proximity_max_angle_rad", x.proximity_max_angle_rad);
  f("graph", "max_candidates", x.max_candidates);
  f("graph", "loop_min_score", x.loop_min_score);
  f("graph", "min_inliers", x.min_inliers);
  f("graph", "loop_weights", x.loop_weights);
  f("graph", "loop_sigma_m", x.loop_sigma_m);
  f("graph", "loop_sigma_rad", x.loop_sigma_rad);
  f("graph", "calibration_rotation_std_rad", x.calibration_rotation_std_rad);
  f("graph", "calibration_translation_std_m", x.calibration_translation_std_m);
  f("graph", "calibration_scale_std", x.calibration_scale_std);
  f("graph", "odometry_sigma_floor_m", x.odometry_sigma_floor_m);
  f("graph", "odometry_sigma_per_m", x.odometry_sigma_per_m);
  f("graph", "odometry_sigma_floor_rad", x.odometry_sigma_floor_rad);
  f("graph", "odometry_sigma_per_rad", x.odometry_sigma_per_rad);
  f("graph", "max_error_sigmas", x.max_error_sigmas);
  f("graph", "absolute_priors", x.absolute_priors);
  f("memory", "time_threshold_ms", o.memory.time_threshold_ms);
  f("memory", "max_working_memory", o.memory.max_working_memory);
  f("memory", "transfer_batch", o.memory.transfer_batch);
  f("memory", "max_retrieved", o.memory.max_retrieved);
  f("database", "synchronous", o.database.synchronous);
}

constexpr const char* kSections[] = {"nodes", "cloud", "grid", "graph", "memory", "database"};

MapperOptions read_options(YamlReader root, const std::string& where) {
  YamlReader r = root.child("mapper");
  MapperOptions o;
  for (const char* section : kSections) {
    if (!r.has(section)) continue;
    YamlReader c = r.child(section);
    for_each_key(o, [&](const char* sec, const char* key, auto& value) {
      if (std::string(sec) == section) c.read(key, value);
    });
    c.finish();
  }
  r.finish();
  root.finish();
  o.validate(where);
  return o;
}

}  // namespace

MapperOptions load_mapper_options(const std::string& path) { return read_options(YamlReader::from_file(path), path); }

MapperOptions mapper_options_from_yaml(const std::string& text, const std::string& name) {
  return read_options(YamlReader::from_string(text, name), name);
}

std::string mapper_options_yaml(const MapperOptions& given) {
  MapperOptions o = given;
  std::string out = "mapper:\n";
  const char* current = "";
  for_each_key(o, [&](const char* section, const char* key, const auto& value) {
    if (std::string(section) != current) {
      out += fmt::format("  {}:\n", section);
      current = section;
    }
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, double>) {
      out += fmt::format("    {}: {}\n", key, value);  // fmt's shortest form reads back to the same double.
    } else if constexpr (std::is_same_v<T, bool>) {
      out += fmt::format("    {}: {}\n", key, value ? "true" : "false");
    } else {
      out += fmt::format("    {}: {}\n", key, value);
    }
  });
  return out;
}

}  // namespace fusionmap::mapping
