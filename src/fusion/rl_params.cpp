#include "fusion/rl_params.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "core/yaml_reader.hpp"
#include "fusion/config_checks.hpp"
#include "fusion/extrinsics.hpp"

namespace fusionmap::fusion {

namespace {

/// Keys robot_localization has that change nothing here: diagnostics and debugging output, tf
/// lookup timing (fusionmap reads static mountings only), and lagged-data smoothing, which the
/// engine always does within history_length.
const char* const kIgnored[] = {"print_diagnostics", "debug", "debug_out_file", "transform_time_offset",
                                "transform_timeout", "smooth_lagged_data", "permit_corrected_publication",
                                "predict_to_current_time", "reset_on_time_jump"};

/// Options that only their default value can have here.
void require_false(YamlReader& r, const std::string& key, const std::string& why) {
  bool v = false;
  r.read(key, v);
  if (v) throw r.error(key, why);
}

/// A robot_localization covariance: 15 diagonal values, or the full 15 x 15 matrix with zero
/// off-diagonal terms (the filter takes a diagonal Q and P0).
void read_covariance(YamlReader& r, const std::string& key, std::vector<double>& diagonal) {
  if (!r.has(key)) return;
  std::vector<double> v;
  r.read(key, v);
  if (v.size() == 15) {
    diagonal = v;
    return;
  }
  if (v.size() != 225) throw r.error(key, fmt::format("needs 15 (diagonal) or 225 (15 x 15) values, got {}", v.size()));
  diagonal.assign(15, 0.0);
  for (int i = 0; i < 15; ++i) {
    for (int j = 0; j < 15; ++j) {
      const double x = v[15 * i + j];
      if (i == j) diagonal[i] = x;
      else if (x != 0.0)
        throw r.error(key, fmt::format("entry ({}, {}) is {}: off-diagonal terms are not supported, the filter takes "
                                       "the diagonal", i, j, x));
    }
  }
}

struct Prefix {
  const char* name;  ///< robot_localization's (odom, imu, pose, twist) or fusionmap's (ips, range).
  SourceKind kind;
  std::vector<BagSource> BagFusionConfig::*list;
};

/// The one gate of a source from robot_localization's per-part thresholds: they must agree.
void read_gate(YamlReader& r, const std::string& p, SourceKind kind, BagSource& s) {
  std::vector<std::string> keys;
  if (kind == SourceKind::kOdometry || kind == SourceKind::kPose || kind == SourceKind::kImu) {
    keys.push_back(p + "_pose_rejection_threshold");
  }
  if (kind == SourceKind::kOdometry || kind == SourceKind::kTwist || kind == SourceKind::kImu) {
    keys.push_back(p + "_twist_rejection_threshold");
  }
  if (kind == SourceKind::kImu) keys.push_back(p + "_linear_acceleration_rejection_threshold");
  if (kind == SourceKind::kIps || kind == SourceKind::kRange) keys.push_back(p + "_rejection_threshold");
  std::string first;
  for (const std::string& k : keys) {
    if (!r.has(k)) continue;
    double v = kNoGate;
    read_rejection_threshold(r, v, k);
    if (first.empty()) {
      s.rejection_threshold = v;
      first = k;
    } else if (v != s.rejection_threshold) {
      throw r.error(k, fmt::format("differs from {}: fusionmap gates all of a source's parts with one threshold; "
                                   "give them the same value", first));
    }
  }
}

void read_source(YamlReader& r, const std::string& p, SourceKind kind, BagSource& s, NodeOptions& node) {
  r.require(p, s.topic);
  if (s.topic.empty()) throw r.error(p, "must name a topic");
  read_gate(r, p, kind, s);
  int queue = 10;
  bool nodelay = false;
  r.read(p + "_queue_size", queue);
  if (queue < 1) throw r.error(p + "_queue_size", "must be >= 1");
  r.read(p + "_nodelay", nodelay);
  node.queue_size.push_back(queue);
  node.nodelay.push_back(nodelay);
  require_false(r, p + "_differential", "differential mode is not supported: fuse the source's twist instead");
  require_false(r, p + "_relative", "relative mode is not supported");
  read_source_options(r, p + "_", kind, s);
}

}  // namespace

RlParams read_rl_params(const YAML::Node& params, const std::string& where) {
  if (!params.IsMap()) throw ConfigError(where, "", "the node's parameters must be a map of names to values");
  YamlReader r(params, where, "");
  RlParams out;
  BagFusionConfig& c = out.fusion;
  c.source = where;
  require_false(r, "two_d_mode", "fusionmap_node runs the 3D filter; set false");
  require_false(r, "use_control", "control input is not supported");
  require_false(r, "dynamic_process_noise_covariance", "a velocity-scaled Q is not supported");
  require_false(r, "publish_acceleration", "/accel/filtered is not published");
  r.read("frequency", c.frequency);
  r.read("sensor_timeout", c.sensor_timeout);
  r.read("history_length", c.history_length);
  r.read("gravitational_acceleration", c.gravitational_acceleration);
  r.read("max_time_jump", c.max_time_jump);
  r.read("map_frame", out.node.map_frame);
  r.read("odom_frame", out.node.odom_frame);
  r.read("base_link_frame", c.base_link_frame);
  c.world_frame = out.node.odom_frame;
  r.read("world_frame", c.world_frame);
  if (c.world_frame != out.node.odom_frame) {
    throw r.error("world_frame", fmt::format("is '{}', but only odom_frame ('{}') is supported: fusionmap_node "
                                             "publishes odom -> base_link, not map -> odom", c.world_frame,
                                             out.node.odom_frame));
  }
  r.read("publish_tf", out.node.publish_tf);
  read_covariance(r, "process_noise_covariance", c.process_noise_covariance);
  read_covariance(r, "initial_estimate_covariance", c.initial_estimate_covariance);
  if (c.process_noise_covariance.empty()) throw r.error("process_noise_covariance", "is required but missing");
  if (c.initial_estimate_covariance.empty()) throw r.error("initial_estimate_covariance", "is required but missing");
  c.initial_state.assign(15, 0.0);
  r.read("initial_state", c.initial_state);
  for (const char* key : kIgnored) {
    if (!r.has(key)) continue;
    std::string unused;
    r.read(key, unused);
    out.ignored.push_back(key);
  }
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
      read_source(r, fmt::format("{}{}", p.name, i), p.kind, (c.*p.list).back(), out.node);
    }
  }
  r.finish();
  validate_bag_fusion_config(where, c);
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
  if (node.empty()) return read_rl_params(file, path);
  try {
    return read_node_of_dump(file, path, node);
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("{}: the parameters of {} cannot be read: {}", path, node, e.what()));
  }
}

namespace {

RlParams read_node_of_dump(const YAML::Node& file, const std::string& path, const std::string& node) {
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
  if (mine.size() > 0) return read_rl_params(mine, path + " (" + node + ")");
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
  return read_rl_params(at, path + " (" + node + ")");
}

}  // namespace

}  // namespace fusionmap::fusion
