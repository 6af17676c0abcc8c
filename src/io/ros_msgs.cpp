#include "io/ros_msgs.hpp"

#include <fmt/format.h>

#include <cstring>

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

}  // namespace fusionmap::ros
