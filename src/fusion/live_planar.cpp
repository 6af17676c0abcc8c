#include "fusion/live_planar.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/config_problems.hpp"
#include "core/yaml_reader.hpp"
#include "fusion/live_backend.hpp"
#include "fusion/planar_inputs.hpp"
#include "fusion/planar_stream.hpp"
#include "fusion/rl_params.hpp"
#include "fusion/source_health.hpp"
#include "io/calibration.hpp"
#include "io/ros_msgs.hpp"

namespace fusionmap::fusion {

namespace {

using S = PlanarState;

/// Keys a launch file or a ROS 1 parameter dump brings along that say nothing about the filter.
bool launch_level_key(const std::string& k) {
  return k == "use_sim_time" || k == "clear_params" || k == "tf_prefix" || k == "engine";
}

}  // namespace

PlanarNodeParams read_planar_node_params(const YAML::Node& params, const std::string& where, const std::string& node) {
  PlanarNodeParams p;
  YamlReader r(params, where, "");
  ConfigProblems problems;
  auto guard = [&](const auto& f) { problems.attempt(f); };
  guard([&] { r.require("fusion_config", p.fusion_config); });
  guard([&] { r.require("calibration", p.calibration); });
  for (auto [key, value] : {std::pair<const char*, std::string*>{"wheels_topic", &p.wheels_topic},
                            {"imu_topic", &p.imu_topic},
                            {"gyro_topic", &p.gyro_topic},
                            {"accel_topic", &p.accel_topic},
                            {"ips_topic", &p.ips_topic},
                            {"ips_stamp", &p.ips_stamp},
                            {"map_frame", &p.map_frame},
                            {"odom_frame", &p.odom_frame},
                            {"base_link_frame", &p.base_link_frame}}) {
    guard([&, key = key, value = value] { r.read(key, *value); });
  }
  guard([&] { r.read("ips_address", p.ips_address); });
  guard([&] { r.read("output_lag", p.output_lag_s); });
  guard([&] { r.read("publish_tf", p.publish_tf); });
  guard([&] { r.read("publish_map_tf", p.publish_map_tf); });
  guard([&] { r.read("reset_on_time_jump", p.reset_on_time_jump); });
  guard([&] { r.read("queue_size", p.queue_size); });
  for (const std::string& k : r.unread_keys()) {
    if (launch_level_key(k)) continue;
    problems.add(r.error(k, "not a parameter of the planar engine (docs/ros_node.md, engine: planar)"));
  }
  if (p.ips_stamp != "receipt" && p.ips_stamp != "device") {
    problems.add(r.error("ips_stamp", "must be receipt or device, not '" + p.ips_stamp + "'"));
  }
  if (!(p.output_lag_s >= 0) || !std::isfinite(p.output_lag_s)) {
    problems.add(r.error("output_lag", "must be finite and >= 0 s"));
  }
  if (p.queue_size < 1) problems.add(r.error("queue_size", "must be >= 1"));
  if (!p.imu_topic.empty() && (!p.gyro_topic.empty() || !p.accel_topic.empty())) {
    problems.add(r.error("imu_topic", "give imu_topic (gyro and accelerometer in one message) or "
                                            "gyro_topic / accel_topic, not both"));
  }
  problems.throw_if_any(where);
  for (std::string* t : {&p.wheels_topic, &p.imu_topic, &p.gyro_topic, &p.accel_topic, &p.ips_topic}) {
    if (!t->empty()) *t = resolve_ros_name(*t, node);
  }
  return p;
}

namespace {

enum class PlanarSource { kWheels, kImu, kGyro, kAccel, kIps };

/// Planar state index -> robot_localization's (the 15-variable order the node publishes).
constexpr int kRlOf[S::kDim] = {kRlX, kRlY, kRlYaw, kRlVx, kRlVy, kRlVyaw, kRlAx, kRlAy, -1, -1};

LiveFusion::Estimate to_estimate(const FusedSample& f) {
  LiveFusion::Estimate e;
  e.t = f.t;
  for (int i = 0; i < S::kDim; ++i) {
    if (kRlOf[i] < 0) continue;
    e.x[kRlOf[i]] = f.x[i];
    for (int j = 0; j < S::kDim; ++j)
      if (kRlOf[j] >= 0) e.P[15 * kRlOf[i] + kRlOf[j]] = f.P(i, j);
  }
  // The variables a planar robot does not move in: known to be 0, with a tiny variance so that
  // consumers get a positive-definite matrix (robot_localization's two_d_mode does the same).
  for (int v : {kRlZ, kRlRoll, kRlPitch, kRlVz, kRlVroll, kRlVpitch, kRlAz}) e.P[15 * v + v] = 1e-9;
  const Eigen::Quaterniond q = quat_from_yaw(f.x[S::kYaw]);
  e.q_xyzw = {q.x(), q.y(), q.z(), q.w()};
  return e;
}

/// A variance as given, or the config's when the message leaves it out (0, negative, not finite).
double variance_or(double given, double configured_std, long& repairs) {
  if (std::isfinite(given) && given > 0) return given;
  ++repairs;
  return configured_std * configured_std;
}

class PlanarBackend final : public LiveFusion::Backend {
 public:
  PlanarBackend(const YAML::Node& params, const std::string& where, const std::string& node);

  const std::vector<std::string>& warnings() const override { return warnings_; }
  const std::vector<std::string>& defaults() const override { return defaults_; }
  double frequency() const override { return cfg_.frequency > 0 ? cfg_.frequency : 10.0; }
  const std::string& odom_frame() const override { return p_.odom_frame; }
  const std::string& base_link_frame() const override { return p_.base_link_frame; }
  const std::string& map_frame() const override { return p_.map_frame; }
  const std::string& world_frame() const override { return p_.odom_frame; }
  bool publish_tf() const override { return p_.publish_tf; }
  bool publish_map_tf() const override { return p_.publish_tf && p_.publish_map_tf; }
  bool has_map() const override { return absolute_; }
  void push(int source, const std::vector<uint8_t>& data, const std::string& type, const std::string& definition,
            double t_receipt) override;
  void add_static_transforms(const std::vector<uint8_t>&) override {}  // Mountings come from calibration.yaml.
  void set_transform_lookup(LiveFusion::TransformLookup) override {}   // No pose sources.
  bool estimate(LiveFusion::Estimate& out) const override;
  bool output(double now, LiveFusion::Output& out) override;
  bool check_clock(double now) override;
  void set_pose(const std::string& frame, double t, const std::array<double, 7>& pose,
                const std::array<double, 6>& variances) override;
  std::vector<std::string> take_notices() override;
  std::vector<LiveFusion::Status> status(double now) const override;
  std::vector<std::string> report() const override;

 private:
  void restart();
  void add_source(const std::string& topic, PlanarSource kind, const char* types);
  /// Moves the measurements whose time has come (by `now` less output_lag, and not after what
  /// the inputs still hold) into the estimates, in time order; then their new outputs.
  void release(double horizon);
  void wheels(const std::vector<uint8_t>& data, const std::string& type);
  void imu(const std::vector<uint8_t>& data, PlanarSource kind);
  void ips(const std::vector<uint8_t>& data, const std::string& type, const std::string& definition, double t_receipt);

  PlanarNodeParams p_;
  FusionConfig cfg_;        ///< The global estimate's (every sensor).
  FusionConfig local_cfg_;  ///< Without the IPS: odom -> base_link.
  Calibration calibration_;
  bool absolute_ = false;
  std::vector<PlanarSource> kinds_;
  std::vector<std::string> warnings_, defaults_, notices_;
  std::unique_ptr<PlanarInputs> inputs_;
  std::unique_ptr<PlanarStream> global_, local_;
  std::vector<Measurement> pending_, scratch_;
  std::vector<Measurement> resets_global_, resets_local_;  ///< set_pose, waiting for their time.
  std::deque<FusedSample> global_out_, local_out_;
  double released_to_ = -std::numeric_limits<double>::infinity();
  double last_clock_ = -1e300;
  double late_by_ = 0.0;
  std::string late_sensor_;
  long late_ = 0, messages_ = 0, variance_repairs_ = 0, other_address_ = 0, published_ = 0;
  bool hedge_checked_ = false;
  bool twist_frame_noted_ = false;
  std::unique_ptr<SourceHealthMonitor> health_;
};

PlanarBackend::PlanarBackend(const YAML::Node& params, const std::string& where, const std::string& node)
    : p_(read_planar_node_params(params, where, node)) {
  // A file that cannot be read is named with the key that points at it.
  try {
    cfg_ = load_fusion_config(p_.fusion_config);
    cfg_.finalize();
  } catch (const ConfigError&) {
    throw;  // Names its own file and key.
  } catch (const Error& e) {
    throw ConfigError(where, "fusion_config", e.what());
  }
  try {
    calibration_ = read_calibration(p_.calibration);
  } catch (const Error& e) {
    throw ConfigError(where, "calibration", e.what());
  }
  if (cfg_.ips.mode == "ranges") {
    throw ConfigError(p_.fusion_config, "ips.mode", "the planar node reads IPS fixes (hedge_pos_a); ranges are offline only");
  }
  if (cfg_.visual_odometry.enabled) {
    warnings_.push_back(fmt::format("{}: visual_odometry is enabled: the planar node has no visual-odometry topic, so "
                                    "it fuses without it",
                                    p_.fusion_config));
    cfg_.visual_odometry.enabled = false;
  }
  if (cfg_.wheels.input != "twist") {
    defaults_.push_back(fmt::format("wheels: read as the body twist of {} (wheels.input '{}' names the dataset file "
                                    "`fuse` reads)",
                                    p_.wheels_topic, cfg_.wheels.input));
  }
  if (p_.output_lag_s > cfg_.history_length) {
    throw ConfigError(where, "output_lag",
                      fmt::format("{:.3f} s is more than the fusion config's history_length ({:.3f} s)", p_.output_lag_s,
                                  cfg_.history_length));
  }
  absolute_ = cfg_.ips.enabled && cfg_.ips.config[kRlX] && !p_.ips_topic.empty();
  const bool ips_read = absolute_ || (cfg_.ips_heading.enabled && !p_.ips_topic.empty());
  if (ips_read && p_.ips_stamp == "receipt" && cfg_.ips.delay_from_data) {
    const std::string line = fmt::format("ips: hedge_pos carries no time since emission: a fix is for its receipt less "
                                         "ips.delay_s ({:.3f} s) and ips.host_delay_s ({:.3f} s)",
                                         cfg_.ips.delay_s, cfg_.ips.host_delay_s);
    if (cfg_.ips.delay_s + cfg_.ips.host_delay_s > 0) {
      defaults_.push_back(line);
    } else {
      warnings_.push_back(line + ": set ips.delay_s to the system's latency (about 0.1 s for an ultrasonic fix), or "
                                 "use Marvelmind's real-time timestamps with ips_stamp: device");
    }
    cfg_.ips.delay_from_data = false;
  }
  local_cfg_ = cfg_;
  local_cfg_.ips.enabled = false;
  local_cfg_.ips_heading.enabled = false;
  local_cfg_.initialize_from_ips = false;
  local_cfg_.heading_hypotheses = 1;
  local_cfg_.finalize();
  if (cfg_.wheels.enabled && !p_.wheels_topic.empty()) add_source(p_.wheels_topic, PlanarSource::kWheels, "nav_msgs/Odometry or geometry_msgs/TwistWithCovarianceStamped");
  if (cfg_.imu.enabled) {
    if (!p_.imu_topic.empty()) add_source(p_.imu_topic, PlanarSource::kImu, "sensor_msgs/Imu");
    if (!p_.gyro_topic.empty()) add_source(p_.gyro_topic, PlanarSource::kGyro, "sensor_msgs/Imu (gyro)");
    if (!p_.accel_topic.empty()) add_source(p_.accel_topic, PlanarSource::kAccel, "sensor_msgs/Imu (accelerometer)");
  }
  if (absolute_ || (cfg_.ips_heading.enabled && !p_.ips_topic.empty())) {
    add_source(p_.ips_topic, PlanarSource::kIps, "marvelmind_nav/hedge_pos_a or hedge_pos_ang");
  }
  if (sources.empty()) throw ConfigError(where, "wheels_topic", "no topic to subscribe to: every sensor is off or has no topic");
  restart();
}

void PlanarBackend::add_source(const std::string& topic, PlanarSource kind, const char* types) {
  sources.push_back({topic, types, p_.queue_size, true});
  kinds_.push_back(kind);
}

void PlanarBackend::restart() {
  inputs_ = std::make_unique<PlanarInputs>(cfg_, calibration_);
  RunOptions ro;
  ro.arrival_order = false;  // Released in time order: no measurement is late inside the filter.
  global_ = absolute_ ? std::make_unique<PlanarStream>(cfg_, ro, true) : nullptr;
  local_ = std::make_unique<PlanarStream>(local_cfg_, ro, false);
  pending_.clear();
  resets_global_.clear();
  resets_local_.clear();
  global_out_.clear();
  local_out_.clear();
  released_to_ = -std::numeric_limits<double>::infinity();
  std::vector<std::string> topics;
  for (const auto& s : sources) topics.push_back(s.topic);
  SourceHealthOptions ho;
  ho.silent_after_s = 2.0;
  health_ = std::make_unique<SourceHealthMonitor>(topics, ho);
}

void PlanarBackend::push(int source, const std::vector<uint8_t>& data, const std::string& type,
                         const std::string& definition, double t_receipt) {
  if (source < 0 || source >= static_cast<int>(kinds_.size())) throw Error(fmt::format("no source {}", source));
  health_->received(source, t_receipt);
  ++messages_;
  scratch_.clear();
  switch (kinds_[source]) {
    case PlanarSource::kWheels: wheels(data, type); break;
    case PlanarSource::kImu:
    case PlanarSource::kGyro:
    case PlanarSource::kAccel:
      if (type != "sensor_msgs/Imu") throw Error(fmt::format("{}: a {} message, not sensor_msgs/Imu", sources[source].topic, type));
      imu(data, kinds_[source]);
      break;
    case PlanarSource::kIps: ips(data, type, definition, t_receipt); break;
  }
  for (Measurement& m : scratch_) {
    if (m.t <= released_to_) {
      ++late_;
      if (released_to_ - m.t >= late_by_) {
        late_by_ = released_to_ - m.t;
        late_sensor_ = kPlanarSensorNames[m.sensor];
      }
    }
    pending_.push_back(std::move(m));
  }
}

void PlanarBackend::wheels(const std::vector<uint8_t>& data, const std::string& type) {
  TwistSample s;
  Eigen::Matrix<double, 6, 6> C;
  if (type == "nav_msgs/Odometry") {
    const ros::Odometry o = ros::decode_odometry(data);
    if (!twist_frame_noted_ && !o.child_frame_id.empty() && o.child_frame_id != p_.base_link_frame) {
      notices_.push_back(fmt::format("{}: the twist is in '{}', taken as {} (the planar engine does not turn it)",
                                     p_.wheels_topic, o.child_frame_id, p_.base_link_frame));
    }
    twist_frame_noted_ = true;
    s.t = o.header.stamp;
    s.vx = o.linear.x();
    s.vy = o.linear.y();
    s.vyaw = o.angular.z();
    C = o.twist_covariance;
  } else if (type == "geometry_msgs/TwistWithCovarianceStamped") {
    const ros::TwistWithCovarianceStamped o = ros::decode_twist_with_covariance(data);
    s.t = o.header.stamp;
    s.vx = o.linear.x();
    s.vy = o.linear.y();
    s.vyaw = o.angular.z();
    C = o.covariance;
  } else {
    throw Error(fmt::format("{}: a {} message, not nav_msgs/Odometry or geometry_msgs/TwistWithCovarianceStamped",
                            p_.wheels_topic, type));
  }
  if (!std::isfinite(s.t) || !std::isfinite(s.vx) || !std::isfinite(s.vy) || !std::isfinite(s.vyaw)) {
    throw Error(fmt::format("{}: a twist or stamp that is not finite", p_.wheels_topic));
  }
  s.vx_var = variance_or(C(0, 0), cfg_.wheels.vx_noise_mps, variance_repairs_);
  s.vy_var = variance_or(C(1, 1), cfg_.wheels.vy_noise_mps, variance_repairs_);
  s.vyaw_var = variance_or(C(5, 5), cfg_.wheels.vyaw_noise_radps, variance_repairs_);
  inputs_->body_twist(s, scratch_);
}

void PlanarBackend::imu(const std::vector<uint8_t>& data, PlanarSource kind) {
  const ros::Imu m = ros::decode_imu(data);
  if (!std::isfinite(m.header.stamp)) throw Error("an IMU message with a stamp that is not finite");
  // covariance[0] = -1: the driver says the part is absent (sensor_msgs/Imu).
  const bool gyro = kind != PlanarSource::kAccel && m.angular_velocity_covariance(0, 0) != -1.0;
  const bool accel = kind != PlanarSource::kGyro && m.linear_acceleration_covariance(0, 0) != -1.0;
  if (gyro) {
    if (!m.angular_velocity.allFinite()) throw Error("an IMU message with a non-finite angular velocity");
    inputs_->imu({m.header.stamp, ImuKind::kGyro, m.angular_velocity}, scratch_);
  }
  if (accel) {
    if (!m.linear_acceleration.allFinite()) throw Error("an IMU message with a non-finite linear acceleration");
    inputs_->imu({m.header.stamp, ImuKind::kAccel, m.linear_acceleration}, scratch_);
  }
}

void PlanarBackend::ips(const std::vector<uint8_t>& data, const std::string& type, const std::string& definition,
                        double t_receipt) {
  const bool with_angle = type == "marvelmind_nav/hedge_pos_ang";
  if (!with_angle && type != "marvelmind_nav/hedge_pos_a") {
    throw Error(fmt::format("{}: a {} message, not marvelmind_nav/hedge_pos_a or hedge_pos_ang", p_.ips_topic, type));
  }
  if (!hedge_checked_) ros::check_hedge_pos_definition(definition, with_angle, p_.ips_topic);
  hedge_checked_ = true;
  const ros::HedgePos h = ros::decode_hedge_pos(data, with_angle);
  if (p_.ips_address >= 0 && h.address != p_.ips_address) {
    ++other_address_;
    return;
  }
  IpsFix f;
  f.t = t_receipt;
  f.p_hedge_in_map = {h.x_m, h.y_m, h.z_m};
  f.flags = h.flags;
  f.address = h.address;
  // Real-time timestamps: the fix's own time on this clock; the latency is the rest.
  if (p_.ips_stamp == "device") f.time_since_emission_s = t_receipt - static_cast<double>(h.timestamp_ms) * 1e-3;
  if (!f.p_hedge_in_map.allFinite()) throw Error(fmt::format("{}: a fix that is not finite", p_.ips_topic));
  inputs_->ips_fix(f, scratch_);
  if (with_angle && h.angle_deg && f.valid()) {
    inputs_->ips_heading({t_receipt, wrap_angle(*h.angle_deg * kPi / 180.0), f.time_since_emission_s, h.address},
                         scratch_);
  }
}

void PlanarBackend::release(double horizon) {
  // What the inputs still hold may come out at its stamp: only what is strictly earlier is due.
  const double held = inputs_->held_from();
  if (held <= horizon) horizon = std::nextafter(held, -std::numeric_limits<double>::infinity());
  auto due = [&](std::vector<Measurement>& from) {
    auto keep = std::partition(from.begin(), from.end(), [&](const Measurement& m) { return m.t > horizon; });
    std::vector<Measurement> out(std::make_move_iterator(keep), std::make_move_iterator(from.end()));
    from.erase(keep, from.end());
    return out;
  };
  std::vector<Measurement> sensors = due(pending_), to_global = due(resets_global_), to_local = due(resets_local_);
  for (const Measurement& m : sensors) {
    if (global_) to_global.push_back(m);
    if (m.sensor != kSensorIps && m.sensor != kSensorIpsHeading) to_local.push_back(m);
  }
  for (auto [stream, ms] : {std::pair{global_.get(), &to_global}, std::pair{local_.get(), &to_local}}) {
    if (!stream) continue;
    std::stable_sort(ms->begin(), ms->end(), process_before);
    for (const Measurement& m : *ms) stream->push(m);
  }
  released_to_ = std::max(released_to_, horizon);
  for (PlanarStream* s : {global_.get(), local_.get()}) {
    if (!s) continue;
    for (std::string& n : s->take_notices()) {
      notices_.push_back(fmt::format("{} estimate: {}", s == global_.get() ? "map" : "odom", n));
    }
    std::deque<FusedSample>& q = s == global_.get() ? global_out_ : local_out_;
    for (FusedSample& f : s->take_outputs()) q.push_back(std::move(f));
  }
}

bool PlanarBackend::output(double now, LiveFusion::Output& out) {
  release(now - p_.output_lag_s);
  // The local estimate gives odom -> base_link; the global one at the same grid time, when it
  // has one, map -> odom. A global output before the local estimate's first has no partner.
  while (!global_out_.empty() && !local_out_.empty() && global_out_.front().t < local_out_.front().t - 1e-9) {
    global_out_.pop_front();
  }
  if (local_out_.empty()) return false;
  const FusedSample local = std::move(local_out_.front());
  local_out_.pop_front();
  out.odom_base = to_estimate(local);
  out.has_map = false;
  if (!global_out_.empty() && std::abs(global_out_.front().t - local.t) < 1e-9) {
    out.has_map = true;
    out.map_base = to_estimate(global_out_.front());
    global_out_.pop_front();
    out.T_map_odom = map_odom_of(out.map_base, out.odom_base);
  }
  ++published_;
  return true;
}

bool PlanarBackend::estimate(LiveFusion::Estimate& out) const {
  if (!local_->started()) return false;
  FusedSample f;
  f.t = local_->best().time();
  local_->best().estimate_at(f.t, f.x, f.P);
  out = to_estimate(f);
  return true;
}

bool PlanarBackend::check_clock(double now) {
  const double last = last_clock_;
  last_clock_ = now;
  if (!(now < last - 1e-3) || !p_.reset_on_time_jump) return false;
  restart();
  notices_.push_back(clock_went_back(last, now));
  return true;
}

void PlanarBackend::set_pose(const std::string& frame, double t, const std::array<double, 7>& pose,
                             const std::array<double, 6>& variances) {
  const Eigen::Quaterniond q = checked_set_pose(t, pose, variances);
  const bool map = set_pose_in_map(frame, p_.odom_frame, p_.map_frame, global_ != nullptr);
  PlanarStream& s = map ? *global_ : *local_;
  if (!s.started()) throw Error("set_pose: the filter has not started");
  Measurement m;
  m.t = m.t_arrival = t;
  m.sensor = map ? kSensorIps : kSensorWheels;
  m.channel = -1;
  m.kind = MeasKind::kReset;
  m.z.resize(3);
  m.R = MeasMat::Zero(3, 3);
  const double yaw = yaw_from_quat(q);
  const int idx[3] = {S::kX, S::kY, S::kYaw};
  const double z[3] = {pose[0], pose[1], yaw}, var[3] = {variances[0], variances[1], variances[5]};
  for (int i = 0; i < 3; ++i) {
    m.index[i] = idx[i];
    m.z[i] = z[i];
    m.R(i, i) = var[i];
  }
  // Through the time-ordered release, so that it goes in at its time; only its estimate takes it.
  (map ? resets_global_ : resets_local_).push_back(m);
  notices_.push_back(fmt::format("set_pose: the {} estimate is at ({:.3f}, {:.3f}), yaw {:.3f} rad, from t = {:.3f} s",
                                 map ? "map" : "odom", pose[0], pose[1], yaw, t));
}

std::vector<std::string> PlanarBackend::take_notices() {
  if (late_ > 0) {
    notices_.push_back(fmt::format("{} measurements came after the outputs they belong before had been sampled "
                                   "(output_lag {:.3f} s; the latest a {} measurement, {:.3f} s behind): fused, but not "
                                   "in those outputs",
                                   late_, p_.output_lag_s, late_sensor_, late_by_));
    late_ = 0;
    late_by_ = 0;
  }
  std::vector<std::string> out;
  out.swap(notices_);
  return out;
}

std::vector<LiveFusion::Status> PlanarBackend::status(double now) const {
  std::vector<SensorStats> stats;
  const PlanarStream& all = global_ ? *global_ : *local_;
  for (PlanarSource k : kinds_) {
    int sensor = kSensorWheels;
    if (k == PlanarSource::kImu || k == PlanarSource::kGyro) sensor = kSensorGyro;
    if (k == PlanarSource::kAccel) sensor = kSensorAccel;
    if (k == PlanarSource::kIps) sensor = kSensorIps;
    stats.push_back(all.started() ? all.best().stats()[sensor] : SensorStats{});
  }
  std::vector<LiveFusion::Status> out;
  for (const SourceHealth& h : health_->report(now, stats)) out.push_back(source_status(h));
  for (const PlanarStream* st : {local_.get(), global_.get()}) {
    if (!st) continue;
    LiveFusion::Status s;
    s.name = fmt::format("fusionmap_node: {} estimate (planar)", st == global_.get() ? "map" : "odom");
    if (st->started()) {
      const HealthReport& h = st->health();
      s.level = h.ok() ? 0 : 1;
      s.message = h.ok() ? fmt::format("at t = {:.3f} s", st->clock())
                         : fmt::format("{} health failures, {} outputs unhealthy", h.events.size(), h.unhealthy_outputs);
      s.values = {{"time (s)", fmt::format("{:.3f}", st->clock())},
                  {"behind the clock (s)", fmt::format("{:.3f}", now - st->clock())},
                  {"heading hypotheses left", std::to_string(st->hypotheses().alive())}};
    } else {
      s.level = 1;
      s.message = fmt::format("not started: {} measurements held", st->held());
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::string> PlanarBackend::report() const {
  std::vector<std::string> lines;
  lines.push_back(fmt::format("planar engine ({}): {} messages, {} estimates published, {} variances taken from the "
                              "config, {} fixes of other beacons skipped, {} invalid fixes",
                              p_.fusion_config, messages_, published_, variance_repairs_, other_address_,
                              inputs_->report().ips_invalid));
  lines.push_back("imu rest calibration: " + inputs_->report().imu_calibration_note);
  for (const PlanarStream* st : {local_.get(), global_.get()}) {
    if (!st) continue;
    const char* which = st == global_.get() ? "map" : "odom";
    if (!st->started()) {
      lines.push_back(fmt::format("{} estimate: not started ({} measurements held)", which, st->held()));
      continue;
    }
    lines.push_back(fmt::format("{} estimate: {}", which, st->start()));
    for (const SensorStats& s : st->best().stats()) {
      if (s.accepted + s.rejected_gate + s.rejected_other + s.too_old == 0) continue;
      lines.push_back(fmt::format("  {:<12} accepted {:>6}  gated {:>4}  other {:>3}  too old {:>3}", s.name, s.accepted,
                                  s.rejected_gate, s.rejected_other, s.too_old));
    }
    const auto& x = st->best().ekf().x();
    lines.push_back(fmt::format("  final position at t={:.3f} s: ({:.4f}, {:.4f}), yaw {:.4f} rad; health {}",
                                st->best().time(), x[S::kX], x[S::kY], x[S::kYaw], st->health().ok() ? "ok" : "FAILED"));
  }
  return lines;
}

}  // namespace

std::unique_ptr<LiveFusion::Backend> make_planar_backend(const YAML::Node& params, const std::string& where,
                                                        const std::string& node) {
  return std::make_unique<PlanarBackend>(params, where, node);
}

}  // namespace fusionmap::fusion
