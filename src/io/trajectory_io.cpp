#include "io/trajectory_io.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/csv.hpp"

namespace fusionmap {

namespace {

constexpr const char* kTumFields[] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};

Eigen::Quaterniond checked_quaternion(double w, double x, double y, double z, const std::string& path, int line) {
  Eigen::Quaterniond q(w, x, y, z);
  const double n = q.norm();
  if (std::abs(n - 1.0) > 1e-3) {
    throw ParseError(path, line, "q", fmt::format("quaternion norm is {:.6f}; expected a unit quaternion", n));
  }
  // Files printed with 9 decimals are unit to ~1e-9: keep those values as written, so that a
  // read-write round trip is byte-identical; normalise anything further off.
  if (std::abs(n - 1.0) > 1e-8) q.normalize();
  return q;
}

void check_order(const Trajectory& traj, double t, const std::string& path, int line) {
  if (!traj.empty() && t <= traj.back().t) {
    throw ParseError(path, line, "t",
                     fmt::format("timestamp {:.9f} does not increase (previous {:.9f}); duplicate or unsorted",
                                 t, traj.back().t));
  }
}

std::ifstream open_or_throw(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(fmt::format("{}: file not found", path));
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{}: cannot open for reading", path));
  return in;
}

}  // namespace

Trajectory read_tum(const std::string& path) {
  std::ifstream in = open_or_throw(path);
  Trajectory traj;
  std::string buf;
  std::vector<std::string_view> f;
  int line = 0;
  while (std::getline(in, buf)) {
    ++line;
    for (char& c : buf)
      if (c == ',' || c == '\t') c = ' ';
    std::string_view sv(buf);
    while (!sv.empty() && (sv.front() == ' ' || sv.back() == ' ' || sv.back() == '\r')) {
      if (sv.front() == ' ') sv.remove_prefix(1);
      else sv.remove_suffix(1);
    }
    if (sv.empty() || sv.front() == '#') continue;
    std::vector<std::string_view> raw;
    split_fields(sv, ' ', raw);
    f.clear();
    for (auto s : raw)
      if (!s.empty()) f.push_back(s);
    if (f.size() != 8) throw ParseError(path, line, "", fmt::format("expected 8 fields (t tx ty tz qx qy qz qw), got {}", f.size()));
    double v[8];
    for (int i = 0; i < 8; ++i) {
      if (!parse_double(f[i], v[i])) throw ParseError(path, line, kTumFields[i], fmt::format("'{}' is not a finite number", f[i]));
    }
    check_order(traj, v[0], path, line);
    StampedPose s;
    s.t = v[0];
    s.p = {v[1], v[2], v[3]};
    s.q = checked_quaternion(v[7], v[4], v[5], v[6], path, line);
    traj.push_back(s);
  }
  return traj;
}

std::string format_tum(const Trajectory& traj) {
  fmt::memory_buffer buf;
  buf.reserve(traj.size() * 100);
  for (const auto& s : traj) {
    fmt::format_to(std::back_inserter(buf), "{:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}\n", s.t, s.p.x(),
                   s.p.y(), s.p.z(), s.q.x(), s.q.y(), s.q.z(), s.q.w());
  }
  return fmt::to_string(buf);
}

void write_tum(const std::string& path, const Trajectory& traj) { write_text_file(path, format_tum(traj)); }

Trajectory read_euroc_groundtruth(const std::string& path) {
  std::ifstream in = open_or_throw(path);
  Trajectory traj;
  std::string buf;
  std::vector<std::string_view> f;
  int line = 0;
  while (std::getline(in, buf)) {
    ++line;
    if (buf.empty() || buf[0] == '#' || buf == "\r") continue;
    split_fields(buf, ',', f);
    if (f.size() < 8) throw ParseError(path, line, "", fmt::format("expected at least 8 fields (t_ns, p xyz, q wxyz), got {}", f.size()));
    int64_t ns = 0;
    const auto res = std::from_chars(f[0].data(), f[0].data() + f[0].size(), ns);
    if (res.ec != std::errc() || res.ptr != f[0].data() + f[0].size()) {
      throw ParseError(path, line, "timestamp_ns", fmt::format("'{}' is not an integer nanosecond stamp", f[0]));
    }
    double v[7];
    static const char* names[] = {"p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z"};
    for (int i = 0; i < 7; ++i) {
      if (!parse_double(f[i + 1], v[i])) throw ParseError(path, line, names[i], fmt::format("'{}' is not a finite number", f[i + 1]));
    }
    const double t = static_cast<double>(ns) * 1e-9;
    check_order(traj, t, path, line);
    StampedPose s;
    s.t = t;
    s.p = {v[0], v[1], v[2]};
    s.q = checked_quaternion(v[3], v[4], v[5], v[6], path, line);
    traj.push_back(s);
  }
  return traj;
}

Trajectory read_kitti(const std::string& poses_path, const std::string& times_path) {
  std::ifstream poses = open_or_throw(poses_path), times = open_or_throw(times_path);
  Trajectory traj;
  std::string pl, tl;
  int line = 0, tline = 0;
  std::vector<std::string_view> f;
  while (std::getline(poses, pl)) {
    ++line;
    std::string_view sv(pl);
    while (!sv.empty() && (sv.back() == '\r' || sv.back() == ' ')) sv.remove_suffix(1);
    if (sv.empty() || sv.front() == '#') continue;
    std::vector<std::string_view> raw;
    split_fields(sv, ' ', raw);
    f.clear();
    for (auto x : raw)
      if (!x.empty()) f.push_back(x);
    if (f.size() != 12) throw ParseError(poses_path, line, "", fmt::format("expected 12 numbers (3x4 [R|t]), got {}", f.size()));
    double v[12];
    for (int i = 0; i < 12; ++i) {
      if (!parse_double(f[i], v[i])) throw ParseError(poses_path, line, fmt::format("m{}{}", i / 4, i % 4), fmt::format("'{}' is not a finite number", f[i]));
    }
    double t = 0;
    bool got = false;
    while (!got && std::getline(times, tl)) {
      ++tline;
      std::string_view ts(tl);
      while (!ts.empty() && (ts.back() == '\r' || ts.back() == ' ')) ts.remove_suffix(1);
      if (ts.empty() || ts.front() == '#') continue;
      if (!parse_double(ts, t)) throw ParseError(times_path, tline, "t", fmt::format("'{}' is not a finite number", ts));
      got = true;
    }
    if (!got) throw ParseError(times_path, tline, "", fmt::format("fewer stamps than poses ({} has more)", poses_path));
    Eigen::Matrix3d R;
    R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0) {
      throw ParseError(poses_path, line, "R", "the 3x3 part is not a rotation");
    }
    check_order(traj, t, times_path, tline);
    StampedPose s;
    s.t = t;
    s.p = {v[3], v[7], v[11]};
    s.q = Eigen::Quaterniond(R).normalized();
    traj.push_back(s);
  }
  return traj;
}

Trajectory read_trajectory(const std::string& path) {
  if (path.size() >= 4 && path.substr(path.size() - 4) == ".csv") return read_euroc_groundtruth(path);
  return read_tum(path);
}

}  // namespace fusionmap
