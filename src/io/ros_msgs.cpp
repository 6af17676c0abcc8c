#include "io/ros_msgs.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.hpp"

namespace fusionmap::ros {

namespace {

class Reader {
 public:
  Reader(const std::vector<uint8_t>& d, const char* type) : d_(d), type_(type) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  double f64() { return get<double>(); }
  std::string str() {
    const uint32_t n = get<uint32_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(d_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  Header header() {
    Header h;
    h.seq = get<uint32_t>();
    const uint32_t sec = get<uint32_t>(), nsec = get<uint32_t>();
    h.stamp = static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
    h.frame_id = str();
    return h;
  }
  Eigen::Vector3d vec3() {
    const double x = f64(), y = f64(), z = f64();
    return {x, y, z};
  }
  Eigen::Quaterniond quat() {
    const double x = f64(), y = f64(), z = f64(), w = f64();
    return {w, x, y, z};
  }
  template <int N>
  Eigen::Matrix<double, N, N> cov() {
    Eigen::Matrix<double, N, N> m;
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) m(r, c) = f64();  // Row-major in the message.
    return m;
  }
  void finish() const {
    if (pos_ != d_.size()) throw Error(fmt::format("{}: {} trailing bytes after the message", type_, d_.size() - pos_));
  }

 private:
  void need(std::size_t n) const {
    if (pos_ + n > d_.size()) throw Error(fmt::format("{}: message truncated at byte {} of {}", type_, pos_, d_.size()));
  }
  const std::vector<uint8_t>& d_;
  const char* type_;
  std::size_t pos_ = 0;
};

/// The little-endian writes that mirror Reader.
class Writer {
 public:
  template <typename T>
  void put(T v) {
    const std::size_t n = out.size();
    out.resize(n + sizeof(T));
    std::memcpy(out.data() + n, &v, sizeof(T));
  }
  void f64(double v) { put<double>(v); }
  void str(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size()));
    out.insert(out.end(), s.begin(), s.end());
  }
  void header(const Header& h) {
    put<uint32_t>(h.seq);
    const double sec = std::floor(h.stamp);
    put<uint32_t>(static_cast<uint32_t>(sec));
    put<uint32_t>(static_cast<uint32_t>(std::min<long long>(std::llround((h.stamp - sec) * 1e9), 999999999LL)));
    str(h.frame_id);
  }
  void vec3(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) f64(v[i]);
  }
  void quat(const Eigen::Quaterniond& q) {
    f64(q.x());
    f64(q.y());
    f64(q.z());
    f64(q.w());
  }
  template <int N>
  void cov(const Eigen::Matrix<double, N, N>& m) {
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) f64(m(r, c));
  }
  std::vector<uint8_t> out;
};

}  // namespace

Imu decode_imu(const std::vector<uint8_t>& data) {
  Reader r(data, "sensor_msgs/Imu");
  Imu m;
  m.header = r.header();
  m.orientation = r.quat();
  m.orientation_covariance = r.cov<3>();
  m.angular_velocity = r.vec3();
  m.angular_velocity_covariance = r.cov<3>();
  m.linear_acceleration = r.vec3();
  m.linear_acceleration_covariance = r.cov<3>();
  r.finish();
  return m;
}

Odometry decode_odometry(const std::vector<uint8_t>& data) {
  Reader r(data, "nav_msgs/Odometry");
  Odometry m;
  m.header = r.header();
  m.child_frame_id = r.str();
  m.position = r.vec3();
  m.orientation = r.quat();
  m.pose_covariance = r.cov<6>();
  m.linear = r.vec3();
  m.angular = r.vec3();
  m.twist_covariance = r.cov<6>();
  r.finish();
  return m;
}

Image decode_image(const std::vector<uint8_t>& data) {
  Reader r(data, "sensor_msgs/Image");
  Image m;
  m.header = r.header();
  m.height = r.get<uint32_t>();
  m.width = r.get<uint32_t>();
  m.encoding = r.str();
  m.is_bigendian = r.get<uint8_t>();
  m.step = r.get<uint32_t>();
  const std::string bytes = r.str();
  m.data.assign(bytes.begin(), bytes.end());
  r.finish();
  if (static_cast<uint64_t>(m.step) * m.height != m.data.size()) {
    throw Error(fmt::format("sensor_msgs/Image: {} rows of {} bytes do not make its {} data bytes", m.height, m.step,
                            m.data.size()));
  }
  return m;
}

CameraInfo decode_camera_info(const std::vector<uint8_t>& data) {
  Reader r(data, "sensor_msgs/CameraInfo");
  CameraInfo m;
  m.header = r.header();
  m.height = r.get<uint32_t>();
  m.width = r.get<uint32_t>();
  m.distortion_model = r.str();
  const uint32_t nd = r.get<uint32_t>();
  if (nd > data.size() / 8) throw Error(fmt::format("sensor_msgs/CameraInfo: {} distortion values cannot fit", nd));
  for (uint32_t i = 0; i < nd; ++i) m.D.push_back(r.f64());
  for (double& v : m.K) v = r.f64();
  for (double& v : m.R) v = r.f64();
  for (double& v : m.P) v = r.f64();
  m.binning_x = r.get<uint32_t>();
  m.binning_y = r.get<uint32_t>();
  m.roi_x_offset = r.get<uint32_t>();
  m.roi_y_offset = r.get<uint32_t>();
  m.roi_height = r.get<uint32_t>();
  m.roi_width = r.get<uint32_t>();
  m.roi_do_rectify = r.get<uint8_t>();
  r.finish();
  return m;
}

PoseWithCovarianceStamped decode_pose_with_covariance(const std::vector<uint8_t>& data) {
  Reader r(data, "geometry_msgs/PoseWithCovarianceStamped");
  PoseWithCovarianceStamped m;
  m.header = r.header();
  m.position = r.vec3();
  m.orientation = r.quat();
  m.covariance = r.cov<6>();
  r.finish();
  return m;
}

TwistWithCovarianceStamped decode_twist_with_covariance(const std::vector<uint8_t>& data) {
  Reader r(data, "geometry_msgs/TwistWithCovarianceStamped");
  TwistWithCovarianceStamped m;
  m.header = r.header();
  m.linear = r.vec3();
  m.angular = r.vec3();
  m.covariance = r.cov<6>();
  r.finish();
  return m;
}

Range decode_range(const std::vector<uint8_t>& data) {
  Reader r(data, "sensor_msgs/Range");
  Range m;
  m.header = r.header();
  m.radiation_type = r.get<uint8_t>();
  m.field_of_view = r.get<float>();
  m.min_range = r.get<float>();
  m.max_range = r.get<float>();
  m.range = r.get<float>();
  r.finish();
  return m;
}

TfMessage decode_tf_message(const std::vector<uint8_t>& data) {
  Reader r(data, "tf2_msgs/TFMessage");
  TfMessage m;
  const uint32_t n = r.get<uint32_t>();
  // Each transform takes at least 72 bytes: a count beyond the message is corrupt, not a reason
  // to reserve gigabytes.
  if (n > data.size() / 72) throw Error(fmt::format("tf2_msgs/TFMessage: {} transforms cannot fit in {} bytes", n, data.size()));
  for (uint32_t i = 0; i < n; ++i) {
    TransformStamped t;
    t.header = r.header();
    t.child_frame_id = r.str();
    t.translation = r.vec3();
    t.rotation = r.quat();
    m.transforms.push_back(std::move(t));
  }
  r.finish();
  return m;
}

HedgePos decode_hedge_pos(const std::vector<uint8_t>& data, bool with_angle) {
  Reader r(data, with_angle ? "marvelmind_nav/hedge_pos_ang" : "marvelmind_nav/hedge_pos_a");
  HedgePos m;
  m.address = r.get<uint8_t>();
  m.timestamp_ms = r.get<int64_t>();
  m.x_m = r.f64();
  m.y_m = r.f64();
  m.z_m = r.f64();
  m.flags = r.get<uint8_t>();
  if (with_angle) m.angle_deg = r.f64();
  r.finish();
  return m;
}

std::vector<uint8_t> encode(const Imu& m) {
  Writer w;
  w.header(m.header);
  w.quat(m.orientation);
  w.cov<3>(m.orientation_covariance);
  w.vec3(m.angular_velocity);
  w.cov<3>(m.angular_velocity_covariance);
  w.vec3(m.linear_acceleration);
  w.cov<3>(m.linear_acceleration_covariance);
  return w.out;
}

std::vector<uint8_t> encode(const Image& m) {
  Writer w;
  w.header(m.header);
  w.put<uint32_t>(m.height);
  w.put<uint32_t>(m.width);
  w.str(m.encoding);
  w.put<uint8_t>(m.is_bigendian);
  w.put<uint32_t>(m.step);
  w.str(std::string(m.data.begin(), m.data.end()));
  return w.out;
}

std::vector<uint8_t> encode(const CameraInfo& m) {
  Writer w;
  w.header(m.header);
  w.put<uint32_t>(m.height);
  w.put<uint32_t>(m.width);
  w.str(m.distortion_model);
  w.put<uint32_t>(static_cast<uint32_t>(m.D.size()));
  for (double v : m.D) w.f64(v);
  for (double v : m.K) w.f64(v);
  for (double v : m.R) w.f64(v);
  for (double v : m.P) w.f64(v);
  for (uint32_t v : {m.binning_x, m.binning_y, m.roi_x_offset, m.roi_y_offset, m.roi_height, m.roi_width}) w.put<uint32_t>(v);
  w.put<uint8_t>(m.roi_do_rectify);
  return w.out;
}

std::vector<uint8_t> encode(const Odometry& m) {
  Writer w;
  w.header(m.header);
  w.str(m.child_frame_id);
  w.vec3(m.position);
  w.quat(m.orientation);
  w.cov<6>(m.pose_covariance);
  w.vec3(m.linear);
  w.vec3(m.angular);
  w.cov<6>(m.twist_covariance);
  return w.out;
}

std::vector<uint8_t> encode(const PoseWithCovarianceStamped& m) {
  Writer w;
  w.header(m.header);
  w.vec3(m.position);
  w.quat(m.orientation);
  w.cov<6>(m.covariance);
  return w.out;
}

std::vector<uint8_t> encode(const TwistWithCovarianceStamped& m) {
  Writer w;
  w.header(m.header);
  w.vec3(m.linear);
  w.vec3(m.angular);
  w.cov<6>(m.covariance);
  return w.out;
}

std::vector<uint8_t> encode(const Range& m) {
  Writer w;
  w.header(m.header);
  w.put<uint8_t>(m.radiation_type);
  w.put<float>(m.field_of_view);
  w.put<float>(m.min_range);
  w.put<float>(m.max_range);
  w.put<float>(m.range);
  return w.out;
}

std::vector<uint8_t> encode(const TfMessage& m) {
  Writer w;
  w.put<uint32_t>(static_cast<uint32_t>(m.transforms.size()));
  for (const TransformStamped& t : m.transforms) {
    w.header(t.header);
    w.str(t.child_frame_id);
    w.vec3(t.translation);
    w.quat(t.rotation);
  }
  return w.out;
}

std::vector<uint8_t> encode(const HedgePos& m) {
  Writer w;
  w.put<uint8_t>(m.address);
  w.put<int64_t>(m.timestamp_ms);
  w.f64(m.x_m);
  w.f64(m.y_m);
  w.f64(m.z_m);
  w.put<uint8_t>(m.flags);
  if (m.angle_deg) w.f64(*m.angle_deg);
  return w.out;
}

std::string hedge_pos_definition(bool with_angle) {
  std::string d = "uint8 address\nint64 timestamp_ms\nfloat64 x_m\nfloat64 y_m\nfloat64 z_m\nuint8 flags\n";
  if (with_angle) d += "float64 angle\n";
  return d;
}

void check_hedge_pos_definition(const std::string& definition, bool with_angle, const std::string& where) {
  if (definition.empty()) return;
  auto fields = [](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      line = line.substr(0, line.find('#'));
      std::istringstream words(line);
      std::string type, name;
      if (words >> type >> name) out.push_back(type + " " + name);
    }
    return out;
  };
  const std::vector<std::string> got = fields(definition), want = fields(hedge_pos_definition(with_angle));
  for (std::size_t i = 0; i < std::max(got.size(), want.size()); ++i) {
    const std::string g = i < got.size() ? got[i] : "(nothing)", w = i < want.size() ? want[i] : "(nothing)";
    if (g != w) {
      throw Error(fmt::format("{}: the recorded message definition has '{}' as field {}, where this reader expects '{}'",
                              where, g, i + 1, w));
    }
  }
}

}  // namespace fusionmap::ros
