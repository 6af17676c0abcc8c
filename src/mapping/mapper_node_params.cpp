#include "mapping/mapper_node_params.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <vector>

#include "core/error.hpp"
#include "core/config_problems.hpp"
#include "core/yaml_reader.hpp"

namespace fusionmap::mapping {

MapperNodeParams read_mapper_node_params(const YAML::Node& params, const std::string& where) {
  MapperNodeParams p;
  YamlReader r(params, where, "");
  ConfigProblems problems;
  auto guard = [&](const auto& f) { problems.attempt(f); };
  guard([&] { r.require("calibration", p.calibration); });
  for (auto [key, value] : {std::pair<const char*, std::string*>{"rgb_topic", &p.rgb_topic},
                            {"depth_topic", &p.depth_topic},
                            {"camera_info_topic", &p.camera_info_topic},
                            {"odom_topic", &p.odom_topic},
                            {"mapper_config", &p.mapper_config},
                            {"database", &p.database},
                            {"map_frame", &p.map_frame},
                            {"odom_frame", &p.odom_frame},
                            {"base_link_frame", &p.base_link_frame}}) {
    guard([&, key = key, value = value] { r.read(key, *value); });
  }
  guard([&] { r.read("publish_tf", p.publish_tf); });
  guard([&] { r.read("map_update_rate", p.map_update_rate); });
  guard([&] { r.read("tf_rate", p.tf_rate); });
  guard([&] { r.read("sync_tolerance", p.sync_tolerance); });
  guard([&] { r.read("queue_size", p.queue_size); });
  guard([&] { r.read("localization", p.localization); });
  guard([&] { r.read("odometry_wait", p.live.odometry_wait_s); });
  guard([&] { r.read("max_held_frames", p.live.max_held_frames); });
  for (const std::string& k : r.unread_keys()) {
    if (k == "use_sim_time" || k == "clear_params" || k == "tf_prefix") continue;  // launch-level
    problems.add(r.error(k, "not a parameter of fusionmap_mapper_node (config/fusionmap_mapper_node.yaml)"));
  }
  const auto positive = [&](const char* key, double v) {
    if (!(v > 0) || !std::isfinite(v)) problems.add(r.error(key, "must be finite and > 0"));
  };
  positive("map_update_rate", p.map_update_rate);
  positive("tf_rate", p.tf_rate);
  positive("sync_tolerance", p.sync_tolerance);
  if (!(p.live.odometry_wait_s >= 0) || !std::isfinite(p.live.odometry_wait_s)) {
    problems.add(r.error("odometry_wait", "must be finite and >= 0 s"));
  }
  if (p.live.max_held_frames < 1) problems.add(r.error("max_held_frames", "must be >= 1"));
  if (p.queue_size < 1) problems.add(r.error("queue_size", "must be >= 1"));
  if (p.localization && (p.database.empty() || !std::filesystem::exists(p.database))) {
    problems.add(r.error("localization", "localization needs the map: `database` must name an existing map.db (" +
                                               (p.database.empty() ? std::string("it is empty") : p.database + " does not exist") + ")"));
  }
  p.live.localization = p.localization;
  problems.throw_if_any(where);
  if (!p.mapper_config.empty()) p.mapper = load_mapper_options(p.mapper_config);
  return p;
}

}  // namespace fusionmap::mapping
