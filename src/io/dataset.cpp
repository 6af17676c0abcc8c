#include "io/dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/vo_file.hpp"
#include "io/trajectory_io.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kIpsColumns{"t_s", "x_m", "y_m", "z_m", "flags", "address", "time_since_emission_s"};
const std::vector<std::string> kRangeColumns{"t_s", "time_since_emission_s", "beacon_address", "distance_m", "valid"};
/// UWB-style ranges: each row with its anchor and the distance's variance.
const std::vector<std::string> kRangeAnchorColumns{"t_s",   "time_since_emission_s", "beacon_address", "distance_m", "valid",
                                                   "anchor_x_m", "anchor_y_m", "anchor_z_m", "variance_m2"};
const std::vector<std::string> kWheelSpeedColumns{"t_s", "left_mps", "right_mps", "left_var_m2ps2", "right_var_m2ps2"};
/// With the lateral speed's variance per row (a base whose lateral slip is known to vary).
const std::vector<std::string> kWheelSpeedLateralColumns{"t_s",           "left_mps",        "right_mps",
                                                         "left_var_m2ps2", "right_var_m2ps2", "lateral_var_m2ps2"};
const std::vector<std::string> kBodyTwistColumns{"t_s",          "vx_mps",       "vy_mps",         "vyaw_radps",
                                                 "vx_var_m2ps2", "vy_var_m2ps2", "vyaw_var_rad2ps2"};
const std::vector<std::string> kHeadingColumns{"t_s", "yaw_rad", "time_since_emission_s", "address"};
const std::vector<std::string> kWheelColumns{"t_s", "left_ticks", "right_ticks"};
const std::vector<std::string> kImuColumns{"t_s", "sensor", "x", "y", "z"};
const std::vector<std::string> kTwistColumns{"t_s", "vx_mps", "vy_mps", "wz_radps", "ax_mps2", "ay_mps2"};

std::string header(const std::vector<std::string>& cols) { return fmt::format("{}\n", fmt::join(cols, ",")); }

}  // namespace

std::vector<IpsFix> read_ips(const std::string& path) {
  CsvReader r(path, kIpsColumns);
  std::vector<IpsFix> out;
  double prev = -1e300;
  while (r.next()) {
    IpsFix f;
    f.t = r.number(0);
    check_time_order(f.t, prev, false, r, 0);
    prev = f.t;
    f.p_hedge_in_map = {r.number(1), r.number(2), r.number(3)};
    const int64_t flags = r.integer(4);
    if (flags < 0 || flags > 255) throw r.error(4, "flags must be a byte (0..255)");
    f.flags = static_cast<uint8_t>(flags);
    f.address = static_cast<int>(r.integer(5));
    f.time_since_emission_s = r.number(6);
    if (f.time_since_emission_s < 0) throw r.error(6, "must be >= 0");
    out.push_back(f);
  }
  return out;
}

std::vector<IpsRange> read_ips_ranges(const std::string& path) {
  CsvReader r(path, CsvLayouts{{kRangeColumns, kRangeAnchorColumns}});
  const bool anchors = r.layout() == 1;
  std::vector<IpsRange> out;
  double prev = -1e300;
  while (r.next()) {
    IpsRange x;
    x.t = r.number(0);
    check_time_order(x.t, prev, false, r, 0);
    prev = x.t;
    x.time_since_emission_s = r.number(1);
    if (x.time_since_emission_s < 0) throw r.error(1, "must be >= 0");
    x.beacon_address = static_cast<int>(r.integer(2));
    x.distance_m = r.number(3);
    if (x.distance_m < 0) throw r.error(3, "a distance must be >= 0");
    const int64_t v = r.integer(4);
    if (v != 0 && v != 1) throw r.error(4, "must be 0 or 1");
    x.valid = v == 1;
    if (anchors) {
      x.anchor_in_map = Eigen::Vector3d(r.number(5), r.number(6), r.number(7));
      x.variance_m2 = r.number(8);
      if (!(x.variance_m2 > 0)) throw r.error(8, "a variance must be > 0");
    }
    out.push_back(x);
  }
  return out;
}

std::vector<IpsHeading> read_ips_heading(const std::string& path) {
  CsvReader r(path, kHeadingColumns);
  std::vector<IpsHeading> out;
  double prev = -1e300;
  while (r.next()) {
    IpsHeading h;
    h.t = r.number(0);
    check_time_order(h.t, prev, false, r, 0);
    prev = h.t;
    h.yaw_rad = r.number(1);
    h.time_since_emission_s = r.number(2);
    if (h.time_since_emission_s < 0) throw r.error(2, "must be >= 0");
    h.address = static_cast<int>(r.integer(3));
    out.push_back(h);
  }
  return out;
}

std::vector<WheelSpeeds> read_wheel_speeds(const std::string& path) {
  CsvReader r(path, CsvLayouts{{kWheelSpeedColumns, kWheelSpeedLateralColumns}});
  const bool lateral = r.layout() == 1;
  std::vector<WheelSpeeds> out;
  double prev = -1e300;
  while (r.next()) {
    WheelSpeeds w;
    w.t = r.number(0);
    check_time_order(w.t, prev, true, r, 0);
    prev = w.t;
    w.left_mps = r.number(1);
    w.right_mps = r.number(2);
    w.left_var = r.number(3);
    w.right_var = r.number(4);
    if (!(w.left_var > 0)) throw r.error(3, "a variance must be > 0");
    if (!(w.right_var > 0)) throw r.error(4, "a variance must be > 0");
    if (lateral) {
      w.lateral_var = r.number(5);
      if (!(w.lateral_var > 0)) throw r.error(5, "a variance must be > 0");
    }
    out.push_back(w);
  }
  return out;
}

std::vector<TwistSample> read_body_twist(const std::string& path) {
  CsvReader r(path, kBodyTwistColumns);
  std::vector<TwistSample> out;
  double prev = -1e300;
  while (r.next()) {
    TwistSample s;
    s.t = r.number(0);
    check_time_order(s.t, prev, true, r, 0);
    prev = s.t;
    s.vx = r.number(1);
    s.vy = r.number(2);
    s.vyaw = r.number(3);
    s.vx_var = r.number(4);
    s.vy_var = r.number(5);
    s.vyaw_var = r.number(6);
    for (int c = 4; c <= 6; ++c) {
      if (!(r.number(c) > 0)) throw r.error(c, "a variance must be > 0");
    }
    out.push_back(s);
  }
  return out;
}

std::string format_wheel_speeds(const std::vector<WheelSpeeds>& v) {
  fmt::memory_buffer b;
  const bool lateral = std::any_of(v.begin(), v.end(), [](const WheelSpeeds& w) { return w.lateral_var > 0; });
  fmt::format_to(std::back_inserter(b), "{}", header(lateral ? kWheelSpeedLateralColumns : kWheelSpeedColumns));
  for (const auto& w : v) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.6f},{:.6f},{:.9g},{:.9g}", w.t, w.left_mps, w.right_mps, w.left_var,
                   w.right_var);
    if (lateral) fmt::format_to(std::back_inserter(b), ",{:.9g}", w.lateral_var);
    fmt::format_to(std::back_inserter(b), "\n");
  }
  return fmt::to_string(b);
}

std::string format_body_twist(const std::vector<TwistSample>& v) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "{}", header(kBodyTwistColumns));
  for (const auto& s : v) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.6f},{:.6f},{:.6f},{:.9g},{:.9g},{:.9g}\n", s.t, s.vx, s.vy, s.vyaw,
                   s.vx_var, s.vy_var, s.vyaw_var);
  }
  return fmt::to_string(b);
}

const char* wheel_input_file(WheelInput w) {
  switch (w) {
    case WheelInput::kTicks: return "wheels.csv";
    case WheelInput::kSpeeds: return "wheel_speeds.csv";
    case WheelInput::kTwist: return "body_twist.csv";
  }
  return "wheels.csv";
}

std::string format_ips_heading(const std::vector<IpsHeading>& v) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "{}", header(kHeadingColumns));
  for (const auto& h : v) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.6f},{:.3f},{}\n", h.t, h.yaw_rad, h.time_since_emission_s, h.address);
  }
  return fmt::to_string(b);
}

namespace {
/// The raw counter value at column `col` checked to fit a `bits`-wide counter.
int64_t raw_counter(const CsvReader& r, int col, int bits) {
  const int64_t v = r.integer(col);
  if (v < 0 || v >= (int64_t{1} << bits)) {
    throw r.error(col, fmt::format("a {}-bit encoder counter must lie in [0, {}]", bits, (int64_t{1} << bits) - 1));
  }
  return v;
}

/// prev_cum advanced by the step from prev_raw to raw on a counter that wraps at 2^bits.
int64_t unwrap(int64_t prev_cum, int64_t prev_raw, int64_t raw, int bits) {
  const int64_t m = int64_t{1} << bits;
  int64_t d = (raw - prev_raw) % m;
  if (d < 0) d += m;
  if (d >= m / 2) d -= m;  // The shorter way round.
  return prev_cum + d;
}
}  // namespace

std::vector<WheelTicks> read_wheels(const std::string& path, int counter_bits) {
  CsvReader r(path, kWheelColumns);
  std::vector<WheelTicks> out;
  double prev = -1e300;
  int64_t raw_left = 0, raw_right = 0;
  while (r.next()) {
    WheelTicks w;
    w.t = r.number(0);
    check_time_order(w.t, prev, true, r, 0);
    prev = w.t;
    if (counter_bits == 0) {
      w.left = r.integer(1);
      w.right = r.integer(2);
    } else {
      const int64_t left = raw_counter(r, 1, counter_bits), right = raw_counter(r, 2, counter_bits);
      w.left = out.empty() ? left : unwrap(out.back().left, raw_left, left, counter_bits);
      w.right = out.empty() ? right : unwrap(out.back().right, raw_right, right, counter_bits);
      raw_left = left;
      raw_right = right;
    }
    out.push_back(w);
  }
  return out;
}

std::vector<ImuSample> read_imu(const std::string& path) {
  CsvReader r(path, kImuColumns);
  std::vector<ImuSample> out;
  double prev_gyro = -1e300, prev_accel = -1e300;
  while (r.next()) {
    ImuSample s;
    s.t = r.number(0);
    const std::string_view kind = r.text(1);
    if (kind == "gyro") {
      s.kind = ImuKind::kGyro;
      check_time_order(s.t, prev_gyro, true, r, 0);
      prev_gyro = s.t;
    } else if (kind == "accel") {
      s.kind = ImuKind::kAccel;
      check_time_order(s.t, prev_accel, true, r, 0);
      prev_accel = s.t;
    } else {
      throw r.error(1, fmt::format("'{}' is not a sensor; expected 'gyro' or 'accel'", kind));
    }
    s.v = {r.number(2), r.number(3), r.number(4)};
    out.push_back(s);
  }
  return out;
}

std::vector<BodyTwist> read_twist(const std::string& path) {
  CsvReader r(path, kTwistColumns);
  std::vector<BodyTwist> out;
  double prev = -1e300;
  while (r.next()) {
    BodyTwist b;
    b.t = r.number(0);
    check_time_order(b.t, prev, true, r, 0);
    prev = b.t;
    b.vx = r.number(1);
    b.vy = r.number(2);
    b.wz = r.number(3);
    b.ax = r.number(4);
    b.ay = r.number(5);
    out.push_back(b);
  }
  return out;
}

std::string format_ips(const std::vector<IpsFix>& v) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "{}", header(kIpsColumns));
  for (const auto& f : v) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.4f},{:.4f},{:.4f},{},{},{:.3f}\n", f.t, f.p_hedge_in_map.x(),
                   f.p_hedge_in_map.y(), f.p_hedge_in_map.z(), f.flags, f.address, f.time_since_emission_s);
  }
  return fmt::to_string(b);
}

std::string format_ips_ranges(const std::vector<IpsRange>& v) {
  fmt::memory_buffer b;
  const bool anchors = std::any_of(v.begin(), v.end(), [](const IpsRange& x) { return x.anchor_in_map.has_value(); });
  fmt::format_to(std::back_inserter(b), "{}", header(anchors ? kRangeAnchorColumns : kRangeColumns));
  for (const auto& x : v) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.3f},{},{:.4f},{}", x.t, x.time_since_emission_s, x.beacon_address,
                   x.distance_m, x.valid ? 1 : 0);
    if (anchors) {
      if (!x.anchor_in_map || !(x.variance_m2 > 0)) {
        throw Error("ips_ranges.csv: when one row carries its anchor and variance, every row must");
      }
      fmt::format_to(std::back_inserter(b), ",{:.4f},{:.4f},{:.4f},{:.9g}", x.anchor_in_map->x(), x.anchor_in_map->y(),
                     x.anchor_in_map->z(), x.variance_m2);
    }
    fmt::format_to(std::back_inserter(b), "\n");
  }
  return fmt::to_string(b);
}

std::string format_wheels(const std::vector<WheelTicks>& v, int counter_bits) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "{}", header(kWheelColumns));
  auto raw = [counter_bits](int64_t cum) {
    if (counter_bits == 0) return cum;
    const int64_t m = int64_t{1} << counter_bits;
    return ((cum % m) + m) % m;
  };
  for (const auto& w : v) fmt::format_to(std::back_inserter(b), "{:.6f},{},{}\n", w.t, raw(w.left), raw(w.right));
  return fmt::to_string(b);
}

std::string format_imu(const std::vector<ImuSample>& v) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b),
                 "# gyro rows: rad/s; accel rows: m/s^2 (specific force); axes: IMU optical frame (x right, y down, "
                 "z forward)\n{}",
                 header(kImuColumns));
  for (const auto& s : v) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{},{:.9f},{:.9f},{:.9f}\n", s.t,
                   s.kind == ImuKind::kGyro ? "gyro" : "accel", s.v.x(), s.v.y(), s.v.z());
  }
  return fmt::to_string(b);
}

std::string format_twist(const std::vector<BodyTwist>& v) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), "{}", header(kTwistColumns));
  for (const auto& x : v) {
    fmt::format_to(std::back_inserter(b), "{:.6f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f}\n", x.t, x.vx, x.vy, x.wz, x.ax,
                   x.ay);
  }
  return fmt::to_string(b);
}

Dataset read_dataset(const std::string& dir, const DatasetReadOptions& opt) {
  if (!fs::is_directory(dir)) throw Error(fmt::format("{}: dataset directory not found", dir));
  const fs::path d(dir);
  Dataset ds;
  ds.calibration = read_calibration((d / "calibration.yaml").string());
  auto need = [&](const char* file, const char* sensor) {
    const fs::path p = d / file;
    if (!fs::exists(p)) {
      throw Error(fmt::format("{}: file not found{}", p.string(),
                              opt.missing_hint ? "; " + opt.missing_hint(sensor) : std::string()));
    }
    return p.string();
  };
  if (opt.ips) ds.ips = read_ips(need("ips.csv", "ips"));
  if (opt.wheels) {
    const std::string p = need(wheel_input_file(opt.wheel_input), "wheels");
    switch (opt.wheel_input) {
      case WheelInput::kTicks: ds.wheels = read_wheels(p, ds.calibration.encoder_counter_bits); break;
      case WheelInput::kSpeeds: ds.wheel_speeds = read_wheel_speeds(p); break;
      case WheelInput::kTwist: ds.body_twist = read_body_twist(p); break;
    }
  }
  if (opt.imu) ds.imu = read_imu(need("imu.csv", "imu"));
  if (opt.require_ranges) need("ips_ranges.csv", "ips");
  if (fs::exists(d / "vo.tum")) {
    ds.visual_odometry = read_tum((d / "vo.tum").string());
    ds.visual_odometry_chain_starts = read_vo_chain_starts((d / "vo.tum").string());
  }
  if (opt.ranges && fs::exists(d / "ips_ranges.csv")) ds.ips_ranges = read_ips_ranges((d / "ips_ranges.csv").string());
  if (fs::exists(d / "ips_heading.csv")) ds.ips_heading = read_ips_heading((d / "ips_heading.csv").string());
  if (opt.groundtruth && fs::exists(d / "groundtruth.txt")) ds.groundtruth = read_tum((d / "groundtruth.txt").string());
  if (opt.groundtruth && fs::exists(d / "groundtruth_twist.csv")) {
    ds.groundtruth_twist = read_twist((d / "groundtruth_twist.csv").string());
  }
  return ds;
}

void write_dataset(const std::string& dir, const Dataset& d) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("{}: cannot create directory: {}", dir, ec.message()));
  const fs::path p(dir);
  write_calibration((p / "calibration.yaml").string(), d.calibration);
  write_text_file((p / "ips.csv").string(), format_ips(d.ips));
  write_text_file((p / "ips_ranges.csv").string(), format_ips_ranges(d.ips_ranges));
  if (!d.ips_heading.empty()) {
    write_text_file((p / "ips_heading.csv").string(), format_ips_heading(d.ips_heading));
  } else {
    fs::remove(p / "ips_heading.csv", ec);  // A stale one from an earlier run would be read as this run's.
  }
  write_text_file((p / "wheels.csv").string(), format_wheels(d.wheels, d.calibration.encoder_counter_bits));
  write_text_file((p / "imu.csv").string(), format_imu(d.imu));
  if (!d.wheel_speeds.empty()) write_text_file((p / "wheel_speeds.csv").string(), format_wheel_speeds(d.wheel_speeds));
  if (!d.body_twist.empty()) write_text_file((p / "body_twist.csv").string(), format_body_twist(d.body_twist));
  if (!d.groundtruth.empty()) write_tum((p / "groundtruth.txt").string(), d.groundtruth);
  if (!d.groundtruth_twist.empty()) write_text_file((p / "groundtruth_twist.csv").string(), format_twist(d.groundtruth_twist));
}

}  // namespace fusionmap
