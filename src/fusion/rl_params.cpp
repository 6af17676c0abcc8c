#include "fusion/rl_params.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cctype>
#include <cmath>

#include "core/error.hpp"
#include "core/config_problems.hpp"
#include "core/yaml_reader.hpp"
#include "fusion/config_checks.hpp"
#include "fusion/extrinsics.hpp"
#include "fusion/rl_keys.hpp"

namespace fusionmap::fusion {

namespace {

using Problems = ConfigProblems;

/// A covariance: given (15 or 225 values, checked later), or robot_localization's default.
void read_covariance(YamlReader& r, const std::string& key, std::vector<double>& out,
                     const std::vector<double>& fallback, RlParams& p) {
  if (r.has(key)) {
    r.read(key, out);
    return;
  }
  r.read(key, out);  // Marks the key as known.
  out = fallback;
  p.defaults.push_back(fmt::format("{} not given: robot_localization's default diagonal [{}]", key,
                                   fmt::join(fallback, ", ")));
}

/// A key of the unhonoured table: accepted; a warning when its value means something else here.
void read_unhonoured(YamlReader& r, const std::string& key, const RlKeyInfo& info, RlParams& p) {
  if (!r.has(key)) return;
  YAML::Node value;
  r.read(key, value);
  if (*info.neutral == '\0' || rl_same_value(value, info.neutral)) return;
  const std::string shown = value.IsScalar() ? value.Scalar() : "(a list or map)";
  p.warnings.push_back(fmt::format("{}: {}: {}", key, shown, info.differs));
}

/// The control keys that hold a value per controlled velocity (vx vy vz vroll vpitch vyaw).
void check_control_lists(YamlReader& r) {
  for (const char* key : {"control_config", "acceleration_limits", "deceleration_limits", "acceleration_gains",
                          "deceleration_gains"}) {
    if (!r.has(key)) continue;
    YAML::Node value;
    r.read(key, value);
    if (!value.IsSequence() || value.size() != 6) {
      throw r.error(key, "must list 6 values, one per velocity (vx vy vz vroll vpitch vyaw)");
    }
  }
}

struct Prefix {
  const char* name;  ///< robot_localization's (odom, imu, pose, twist) or fusionmap's (ips, range).
  SourceKind kind;
  std::vector<BagSource> BagFusionConfig::*list;
};

/// A source's gates from robot_localization's threshold keys: one per part of the message.
void read_gates(YamlReader& r, const std::string& p, SourceKind kind, BagSource& s, Problems& problems) {
  std::vector<std::pair<std::string, int>> keys;  // key, part
  switch (kind) {
    case SourceKind::kOdometry:
      keys = {{p + "_pose_rejection_threshold", 0}, {p + "_twist_rejection_threshold", 1}};
      break;
    case SourceKind::kImu:
      keys = {{p + "_pose_rejection_threshold", 0},
              {p + "_twist_rejection_threshold", 1},
              {p + "_linear_acceleration_rejection_threshold", 2}};
      break;
    case SourceKind::kPose: keys = {{p + "_rejection_threshold", 0}}; break;
    case SourceKind::kTwist: keys = {{p + "_rejection_threshold", 1}}; break;
    case SourceKind::kIps:
    case SourceKind::kRange: keys = {{p + "_rejection_threshold", -1}}; break;
  }
  for (const auto& [key, part] : keys) {
    if (!r.has(key)) continue;
    problems.attempt([&, key = key, part = part] {
      double v = kNoGate;
      read_rejection_threshold(r, v, key);
      if (part < 0) s.rejection_threshold = v;
      else s.part_rejection_threshold[part] = v;
    });
  }
}

void read_source(YamlReader& r, const std::string& p, SourceKind kind, BagSource& s, RlParams& out,
                 const std::string& node, Problems& problems) {
  problems.attempt([&] {
    r.require(p, s.topic);
    if (s.topic.empty()) throw r.error(p, "must name a topic");
    try {
      s.topic = resolve_ros_name(s.topic, node);
    } catch (const Error& e) {
      throw r.error(p, e.what());
    }
  });
  read_gates(r, p, kind, s, problems);
  int queue = 10;
  bool nodelay = false;
  problems.attempt([&] {
    r.read(p + "_queue_size", queue);
    if (queue < 1) throw r.error(p + "_queue_size", "must be >= 1");
  });
  problems.attempt([&] { r.read(p + "_nodelay", nodelay); });
  out.node.queue_size.push_back(queue);
  out.node.nodelay.push_back(nodelay);
  if (kind == SourceKind::kTwist) {
    // Differential and relative apply to poses; robot_localization accepts them on twists, where
    // they do nothing.
    problems.attempt([&] {
      bool unused = false;
      r.read(p + "_differential", unused);
      r.read(p + "_relative", unused);
    });
  }
  for (const RlKeyInfo& k : rl_unhonoured_source_keys()) {
    problems.attempt([&] { read_unhonoured(r, p + "_" + k.key, k, out); });
  }
  problems.attempt([&] { read_source_options(r, p + "_", kind, s); });
}

}  // namespace

const std::vector<double>& rl_default_process_noise() {
  static const std::vector<double> q = {0.05, 0.05, 0.06, 0.03, 0.03, 0.06, 0.025, 0.025,
                                        0.04, 0.01, 0.01, 0.02, 0.01, 0.01,  0.015};
  return q;
}

std::string resolve_ros_name(const std::string& name, const std::string& node) {
  if (name.empty()) throw Error("an empty name");
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || (c == '~' && i == 0);
    if (!ok) throw Error(fmt::format("'{}' is not a valid ROS name (character '{}')", name, c));
  }
  std::string full;
  if (name[0] == '/') {
    full = name;
  } else if (name[0] == '~') {
    full = node + "/" + name.substr(name.size() > 1 && name[1] == '/' ? 2 : 1);
  } else {
    const std::size_t slash = node.rfind('/');
    const std::string ns = slash == std::string::npos || slash == 0 ? "" : node.substr(0, slash);
    full = ns + "/" + name;
  }
  // roscpp's clean(): no repeated or trailing slashes.
  std::string clean;
  for (char c : full) {
    if (c == '/' && !clean.empty() && clean.back() == '/') continue;
    clean += c;
  }
  if (clean.size() > 1 && clean.back() == '/') clean.pop_back();
  return clean;
}

RlParams read_rl_params(const YAML::Node& params, const std::string& where, const std::string& node) {
  if (!params.IsMap()) throw ConfigError(where, "", "the node's parameters must be a map of names to values");
  YamlReader r(params, where, "");
  RlParams out;
  BagFusionConfig& c = out.fusion;
  c.source = where;
  c.frequency = 30.0;  // robot_localization's defaults where they differ from fuse-bag's.
  Problems problems;
  problems.attempt([&] { r.read("two_d_mode", c.two_d_mode); });
  problems.attempt([&] { r.read("frequency", c.frequency); });
  c.sensor_timeout = c.frequency > 0 ? 1.0 / c.frequency : c.sensor_timeout;
  problems.attempt([&] { r.read("sensor_timeout", c.sensor_timeout); });
  problems.attempt([&] { r.read("history_length", c.history_length); });
  problems.attempt([&] { r.read("gravitational_acceleration", c.gravitational_acceleration); });
  problems.attempt([&] { r.read("max_time_jump", c.max_time_jump); });
  problems.attempt([&] { r.read("map_frame", c.map_frame); });
  problems.attempt([&] { r.read("odom_frame", out.node.odom_frame); });
  problems.attempt([&] { r.read("base_link_frame", c.base_link_frame); });
  problems.attempt([&] {
    std::string output = c.base_link_frame;
    r.read("base_link_frame_output", output);
    if (output != c.base_link_frame) {
      out.warnings.push_back(fmt::format("base_link_frame_output: {}: the output's child frame is base_link_frame ({})",
                                         output, c.base_link_frame));
    }
  });
  c.world_frame = out.node.odom_frame;
  problems.attempt([&] {
    r.read("world_frame", c.world_frame);
    if (c.world_frame != out.node.odom_frame && c.world_frame != c.map_frame) {
      throw r.error("world_frame", fmt::format("is '{}': it must be odom_frame ('{}') or map_frame ('{}')",
                                               c.world_frame, out.node.odom_frame, c.map_frame));
    }
    if (c.world_frame == out.node.odom_frame && out.node.odom_frame == c.map_frame) {
      throw r.error("map_frame", fmt::format("is odom_frame too ('{}'): they must differ (REP-105)", c.world_frame));
    }
    // world_frame map: robot_localization's map-frame node, which another node's odom -> base_link
    // completes; an ips source's first fix places the robot.
    c.place_at_first_fix = c.world_frame == c.map_frame;
  });
  problems.attempt([&] { r.read("publish_tf", out.node.publish_tf); });
  problems.attempt([&] { r.read("predict_to_current_time", out.node.predict_to_current_time); });
  problems.attempt([&] { r.read("reset_on_time_jump", out.node.reset_on_time_jump); });
  problems.attempt([&] { read_positive_or_inf(r, "max_prediction_time", out.node.max_prediction_s, "s"); });
  problems.attempt([&] {
    r.read("mounting_wait", out.node.mounting_wait_s);
    if (!(out.node.mounting_wait_s >= 0 && out.node.mounting_wait_s <= 60)) {
      throw r.error("mounting_wait", "must be in [0, 60] s");
    }
  });
  problems.attempt([&] {
    read_covariance(r, "process_noise_covariance", c.process_noise_covariance, rl_default_process_noise(), out);
  });
  problems.attempt([&] {
    read_covariance(r, "initial_estimate_covariance", c.initial_estimate_covariance, std::vector<double>(15, 1e-9),
                    out);
  });
  c.initial_state.assign(15, 0.0);
  problems.attempt([&] { r.read("initial_state", c.initial_state); });
  for (const RlKeyInfo& k : rl_unhonoured_keys()) {
    problems.attempt([&] { read_unhonoured(r, k.key, k, out); });
  }
  problems.attempt([&] { check_control_lists(r); });
  const Prefix prefixes[] = {{"odom", SourceKind::kOdometry, &BagFusionConfig::odometry},
                             {"imu", SourceKind::kImu, &BagFusionConfig::imu},
                             {"pose", SourceKind::kPose, &BagFusionConfig::pose},
                             {"twist", SourceKind::kTwist, &BagFusionConfig::twist},
                             {"ips", SourceKind::kIps, &BagFusionConfig::ips},
                             {"range", SourceKind::kRange, &BagFusionConfig::range}};
  // The queue and nodelay options follow the sensor order (configured_sources), list by list.
  for (const Prefix& p : prefixes) {
    // robot_localization reads odom0, odom1, ... up to the first missing index; a later index
    // after a gap is then an unknown key.
    for (int i = 0; r.has(fmt::format("{}{}", p.name, i)); ++i) {
      (c.*p.list).emplace_back();
      read_source(r, fmt::format("{}{}", p.name, i), p.kind, (c.*p.list).back(), out, node, problems);
    }
  }
  problems.attempt([&] {
    for (const std::string& key : r.unread_keys()) {
      problems.add(r.error(key, "unknown key (not a parameter of robot_localization's node nor of fusionmap_node; "
                                "docs/ros_node.md lists them)"));
    }
  });
  if (problems.empty()) problems.attempt([&] { validate_bag_fusion_config(where, c); });
  problems.throw_if_any(where);
  return out;
}

namespace {

RlParams read_node_of_dump(const YAML::Node& file, const std::string& path, const std::string& node);

}  // namespace

RlParams read_rl_params_file(const std::string& path, const std::string& node) {
  YAML::Node file;
  try {
    file = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("{}: not a readable YAML file: {}", path, e.what()));
  }
  if (node.empty()) {
    // A ROS 2 parameter file of one node: take it; of several: the caller must say which.
    std::vector<std::string> ros2_nodes;
    if (file.IsMap()) {
      for (const auto& kv : file) {
        const bool named = kv.first.IsScalar() && !kv.first.Scalar().empty();
        if (named && kv.second.IsMap() && kv.second["ros__parameters"]) {
          ros2_nodes.push_back(kv.first.Scalar());
        }
      }
    }
    if (ros2_nodes.size() > 1) {
      throw ConfigError(path, "", fmt::format("a ROS 2 parameter file of several nodes ({}): say which one (--node)",
                                              fmt::join(ros2_nodes, ", ")));
    }
    if (ros2_nodes.size() == 1) return read_rl_params_file(path, ros2_nodes.front());
    return read_rl_params(file, path);
  }
  try {
    return read_node_of_dump(file, path, node);
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("{}: the parameters of {} cannot be read: {}", path, node, e.what()));
  }
}

namespace {

RlParams read_node_of_dump(const YAML::Node& file, const std::string& path, const std::string& node) {
  const std::string full_name = (node.front() == '/' ? node : "/" + node);
  return read_rl_params(node_params_of_dump(file, path, node), path + " (" + node + ")", full_name);
}

}  // namespace

YAML::Node node_params_of_dump(const YAML::Node& file, const std::string& path, const std::string& node) {
  if (node.empty()) throw ConfigError(path, "", "no node named to take the parameters of");
  if (!file.IsMap()) throw ConfigError(path, "", "must be a map of parameter names to values");
  const std::string ns = (node.front() == '/' ? node : "/" + node) + "/";
  // roslaunch --dump-params: flat keys with the full name, a nested map's keys flattened too
  // ("/fusionmap_node/ips0_T_base_sensor/xyz"): nest them again.
  YAML::Node mine(YAML::NodeType::Map);
  for (const auto& kv : file) {
    if (!kv.first.IsScalar()) throw ConfigError(path, "", "a parameter name must be a plain name, not a list or map");
    const std::string key = kv.first.Scalar();
    if (key.rfind(ns, 0) != 0 || key.size() == ns.size()) continue;
    YAML::Node at = mine;
    std::size_t from = ns.size();
    for (std::size_t to = key.find('/', from); to != std::string::npos; to = key.find('/', from)) {
      const std::string part = key.substr(from, to - from);
      if (!at[part]) at[part] = YAML::Node(YAML::NodeType::Map);
      if (!at[part].IsMap()) throw ConfigError(path, key, "is inside a parameter that has a value of its own");
      at.reset(at[part]);
      from = to + 1;
    }
    if (at[key.substr(from)]) throw ConfigError(path, key, "is given twice");
    at[key.substr(from)] = kv.second;
  }
  if (mine.size() > 0) return mine;
  // rosparam dump: nested by namespace.
  YAML::Node at = file;
  std::size_t from = 1;
  while (from < ns.size()) {
    const std::size_t to = ns.find('/', from);
    const std::string part = ns.substr(from, to - from);
    if (!at.IsMap() || !at[part]) throw ConfigError(path, node, "no parameters for this node in the file");
    at.reset(at[part]);
    from = to + 1;
  }
  // A ROS 2 parameter file: "node: ros__parameters: {...}".
  if (at.IsMap() && at["ros__parameters"]) {
    if (at.size() != 1) throw ConfigError(path, node, "holds ros__parameters and other keys beside it");
    at.reset(at["ros__parameters"]);
  }
  return at;
}

}  // namespace fusionmap::fusion
