#include "fusion/bag_fusion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/yaml_reader.hpp"
#include "fusion/bag_measurements.hpp"
#include "fusion/config_checks.hpp"
#include "io/ros_msgs.hpp"

namespace fusionmap::fusion {

namespace {

using S3 = Full3DState;

void read_source(YamlReader r, BagSource& s, SourceKind kind) {
  r.require("topic", s.topic);
  if (s.topic.empty()) throw r.error("topic", "must name a topic");
  read_rejection_threshold(r, s.rejection_threshold);
  read_source_options(r, "", kind, s);
  r.finish();
}

}  // namespace

void read_source_options(YamlReader& r, const std::string& prefix, SourceKind kind, BagSource& s) {
  // ips and range sources measure fixed variables; the others say which to fuse.
  const bool fixed = kind == SourceKind::kIps || kind == SourceKind::kRange;
  if (fixed) {
    s.config = {};
    // ips: x and y; the paired beacons' heading only when the mask selects yaw.
    s.config[kRlX] = s.config[kRlY] = true;
  }
  read_mask(r, prefix + "config", s.config, !fixed);
  check_source_mask(r.file(), r.path(prefix + "config"), s.config, kind);
  if (kind == SourceKind::kImu) {
    r.read(prefix + "remove_gravitational_acceleration", s.remove_gravitational_acceleration);
  }
  if (kind == SourceKind::kOdometry || kind == SourceKind::kPose || kind == SourceKind::kImu) {
    r.read(prefix + "differential", s.differential);
    r.read(prefix + "relative", s.relative);
  }
  if (fixed) {
    r.read(prefix + "noise_m", s.noise_m);
    if (!(s.noise_m > 0) || !std::isfinite(s.noise_m)) throw r.error(prefix + "noise_m", "must be > 0 (m)");
  }
  if (kind == SourceKind::kIps) {
    r.read(prefix + "address", s.address);
    if (s.address < -1 || s.address > 255) throw r.error(prefix + "address", "must be a beacon address 0-255, or -1 (any)");
    r.read(prefix + "delay", s.delay_s);
    if (!(s.delay_s >= 0 && s.delay_s < 10)) throw r.error(prefix + "delay", "must be in [0, 10) s");
    r.read(prefix + "heading_noise_rad", s.heading_noise_rad);
    if (!(s.heading_noise_rad > 0) || !std::isfinite(s.heading_noise_rad)) {
      throw r.error(prefix + "heading_noise_rad", "must be > 0 (rad)");
    }
  }
  if (kind == SourceKind::kRange && r.has(prefix + "anchors")) {
    for (YamlReader a : r.sequence(prefix + "anchors")) {
      std::string frame;
      Eigen::Vector3d p;
      a.require("frame", frame);
      a.require("p_in_world", p);
      a.finish();
      s.anchors[frame] = p;
    }
  }
  s.T_base_sensor = read_T_base_sensor(r, prefix + "T_base_sensor");
}

void check_source_mask(const std::string& file, const std::string& key, const std::array<bool, kRlCount>& mask,
                       SourceKind kind) {
  switch (kind) {
    case SourceKind::kOdometry:
      check_mask(file, key, mask, {kRlX, kRlY, kRlZ, kRlRoll, kRlPitch, kRlYaw, kRlVx, kRlVy, kRlVz, kRlVroll,
                                   kRlVpitch, kRlVyaw, kRlAx, kRlAy, kRlAz});
      break;
    case SourceKind::kImu:
      check_mask(file, key, mask, {kRlRoll, kRlPitch, kRlYaw, kRlVroll, kRlVpitch, kRlVyaw, kRlAx, kRlAy, kRlAz});
      break;
    case SourceKind::kPose: check_mask(file, key, mask, {kRlX, kRlY, kRlZ, kRlRoll, kRlPitch, kRlYaw}); break;
    case SourceKind::kTwist: check_mask(file, key, mask, {kRlVx, kRlVy, kRlVz, kRlVroll, kRlVpitch, kRlVyaw}); break;
    case SourceKind::kIps: check_mask(file, key, mask, {kRlX, kRlY, kRlYaw}); break;
    case SourceKind::kRange: check_mask(file, key, mask, {kRlX, kRlY}); break;
  }
}

void validate_bag_fusion_config(const std::string& f, const BagFusionConfig& c) {
  if (!(c.frequency > 0 && c.frequency <= 1000)) throw ConfigError(f, "frequency", "must be in (0, 1000] Hz");
  if (!(c.sensor_timeout > 0) || !std::isfinite(c.sensor_timeout)) throw ConfigError(f, "sensor_timeout", "must be > 0");
  if (!(c.history_length >= 0 && c.history_length <= 60)) throw ConfigError(f, "history_length", "must be in [0, 60] s");
  if (!(c.max_time_jump > 0)) throw ConfigError(f, "max_time_jump", "must be > 0 s (.inf disables the check)");
  if (!(c.gravitational_acceleration > 0) || !std::isfinite(c.gravitational_acceleration)) {
    throw ConfigError(f, "gravitational_acceleration", "must be finite and > 0");
  }
  check_covariance(f, "process_noise_covariance", c.process_noise_covariance, true);
  check_covariance(f, "initial_estimate_covariance", c.initial_estimate_covariance, false);
  if (c.initial_state.size() != 15) {
    throw ConfigError(f, "initial_state", fmt::format("needs 15 values, got {}", c.initial_state.size()));
  }
  check_finite(f, "initial_state", c.initial_state);
  if (c.odometry.empty() && c.imu.empty() && c.pose.empty() && c.twist.empty() && c.ips.empty() && c.range.empty()) {
    throw ConfigError(f, "odometry", "no source configured (odometry, imu, pose, twist, ips or range)");
  }
}

BagFusionConfig load_bag_fusion_config(const std::string& path) {
  YamlReader r = YamlReader::from_file(path);
  BagFusionConfig c;
  c.source = path;
  r.read("two_d_mode", c.two_d_mode);
  r.read("frequency", c.frequency);
  r.read("sensor_timeout", c.sensor_timeout);
  r.read("history_length", c.history_length);
  r.read("gravitational_acceleration", c.gravitational_acceleration);
  r.read("max_time_jump", c.max_time_jump);
  r.read("base_link_frame", c.base_link_frame);
  r.require("process_noise_covariance", c.process_noise_covariance);
  r.require("initial_estimate_covariance", c.initial_estimate_covariance);
  c.initial_state.assign(15, 0.0);
  r.read("initial_state", c.initial_state);
  r.read("world_frame", c.world_frame);
  r.read("map_frame", c.map_frame);
  const std::pair<const char*, std::pair<std::vector<BagSource>*, SourceKind>> lists[] = {
      {"odometry", {&c.odometry, SourceKind::kOdometry}}, {"imu", {&c.imu, SourceKind::kImu}},
      {"pose", {&c.pose, SourceKind::kPose}},             {"twist", {&c.twist, SourceKind::kTwist}},
      {"ips", {&c.ips, SourceKind::kIps}},                {"range", {&c.range, SourceKind::kRange}}};
  for (const auto& [key, target] : lists) {
    if (!r.has(key)) continue;
    for (YamlReader s : r.sequence(key)) {
      target.first->emplace_back();
      read_source(s, target.first->back(), target.second);
    }
  }
  r.finish();
  validate_bag_fusion_config(path, c);
  return c;
}

std::size_t initial_measurement(const std::vector<Measurement>& ms) {
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const Measurement& m = ms[i];
    if (m.kind == MeasKind::kDirect && std::isfinite(m.t) && m.z.allFinite() && m.R.allFinite()) return i;
  }
  return ms.size();
}

std::unique_ptr<BagEngine> start_bag_engine(const BagFusionConfig& cfg, const Measurement& first) {
  // robot_localization initialises from its first measurement: the fused variables take the
  // measured values and covariance; that measurement is not also used as a correction.
  Vec<15> x0;
  for (int i = 0; i < 15; ++i) x0[i] = cfg.initial_state[i];
  Mat<15> P0 = covariance_matrix(cfg.initial_estimate_covariance);
  const Mat<15> Q = covariance_matrix(cfg.process_noise_covariance);
  for (int a = 0; a < first.z.size(); ++a) {
    // The measured variables' rows and columns come from the measurement alone.
    P0.row(first.index[a]).setZero();
    P0.col(first.index[a]).setZero();
  }
  for (int a = 0; a < first.z.size(); ++a) {
    x0[first.index[a]] = first.z[a];
    for (int b = 0; b < first.z.size(); ++b) P0(first.index[a], first.index[b]) = first.R(a, b);
  }
  EngineOptions eo;
  eo.history_length_s = cfg.history_length;
  eo.max_time_jump_s = cfg.max_time_jump;
  for (const SourceRef& s : configured_sources(cfg)) {
    eo.sensor_names.push_back(s.source->topic);
    eo.rejection_threshold.push_back(s.source->rejection_threshold);
  }
  auto engine = std::make_unique<BagEngine>(eo);
  engine->initialize(x0, P0, Q, first.t);
  return engine;
}

std::set<std::string> bag_fusion_topics(const BagFusionConfig& cfg) {
  std::set<std::string> topics{"/tf", "/tf_static"};
  for (const SourceRef& ref : configured_sources(cfg)) topics.insert(ref.source->topic);
  return topics;
}

BagFusionRun fuse_bag(const Bag& bag, const BagFusionConfig& cfg) {
  BagFusionRun run;
  std::vector<Measurement> ms;
  const StaticTransforms tf(bag);
  for (const SourceRef& ref : configured_sources(cfg)) {
    SourceConverter convert(ref, cfg, tf);
    for (const BagMessage* msg : bag.on_topic(ref.source->topic)) {
      const BagConnection& c = bag.connections.at(msg->connection);
      convert.convert({msg->data, c.type, c.definition, msg->t_record}, run, ms);
    }
  }
  if (ms.empty()) throw Error("bag fusion: no message on the configured topics");
  std::stable_sort(ms.begin(), ms.end(), process_before);

  // The first direct measurement with finite values starts the filter (a NaN would otherwise
  // poison the state for good).
  const std::size_t i0 = initial_measurement(ms);
  if (i0 == ms.size()) throw Error("bag fusion: no message gives a finite value to start the filter from");
  const std::unique_ptr<BagEngine> engine = start_bag_engine(cfg, ms[i0]);

  const double period = 1.0 / cfg.frequency;
  long k = static_cast<long>(std::ceil(ms[i0].t / period));
  StateHealth<Full3DState> health(cfg.health);
  auto emit = [&](double t) {
    Vec<15> x;
    Mat<15> P;
    engine->estimate_at(t, x, P);
    run.filtered.push_back({t, x.segment<3>(S3::kX), quat_from_rpy(x[S3::kRoll], x[S3::kPitch], x[S3::kYaw])});
    health.output(t, x, P, run.health);
  };
  for (std::size_t i = i0 + 1; i < ms.size(); ++i) {
    // A stamp far ahead of the filter (a corrupt one, or a clock step) is not bridged with output:
    // the engine refuses it unless confirmed, and the output resumes after a jump it takes.
    const bool jump = ms[i].t > engine->time() + cfg.max_time_jump;
    if (!jump) {
      while (k * period < ms[i].t) emit(static_cast<double>(k++) * period);
    }
    const CorrectResult r = engine->push(ms[i]);
    if (ms[i].kind != MeasKind::kReset) ++run.measurements;  // A reset is no sensor's outcome.
    health.after_push(engine->time(), ms[i].sensor, r, engine->ekf().x(), engine->ekf().P(), run.health);
    if (jump && engine->time() >= ms[i].t) k = static_cast<long>(std::ceil(engine->time() / period));
  }
  run.final_state = engine->ekf().x();
  run.final_covariance = engine->ekf().P();
  run.final_time = engine->time();
  run.stats = engine->stats();
  return run;
}

}  // namespace fusionmap::fusion
