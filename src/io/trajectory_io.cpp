#include "io/trajectory_io.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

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

/// A stamp written as decimal seconds ("1305031102.175304", "-0.5") in nanoseconds; false for
/// anything else (an exponent, more than 9 decimals, out of range).
bool parse_decimal_ns(std::string_view s, int64_t& ns) {
  const bool negative = !s.empty() && s.front() == '-';
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) s.remove_prefix(1);
  const std::size_t dot = s.find('.');
  const std::string_view whole = s.substr(0, dot);
  const std::string_view frac = dot == std::string_view::npos ? std::string_view() : s.substr(dot + 1);
  if ((whole.empty() && frac.empty()) || whole.size() > 10 || frac.size() > 9) return false;
  int64_t sec = 0, sub = 0;
  for (char c : whole) {
    if (c < '0' || c > '9') return false;
    sec = 10 * sec + (c - '0');
  }
  for (char c : frac) {
    if (c < '0' || c > '9') return false;
    sub = 10 * sub + (c - '0');
  }
  for (std::size_t k = frac.size(); k < 9; ++k) sub *= 10;
  if (sec > (std::numeric_limits<int64_t>::max() - sub) / 1000000000) return false;
  ns = sec * 1000000000 + sub;
  if (negative) ns = -ns;
  return true;
}

/// A whole-number nanosecond stamp (EuRoC).
bool parse_integer_ns(std::string_view s, int64_t& ns) {
  const auto res = std::from_chars(s.data(), s.data() + s.size(), ns);
  return res.ec == std::errc() && res.ptr == s.data() + s.size();
}

double relative_seconds(int64_t ns, int64_t origin_ns) { return static_cast<double>(ns - origin_ns) / 1e9; }

/// t for a stamp written as decimal seconds: `text` as written, `seconds` its value as a double.
double seconds_from_text(std::string_view text, double seconds, const StampOptions& opt) {
  if (!opt.origin_ns) return seconds;
  int64_t ns = 0;
  if (parse_decimal_ns(text, ns)) return relative_seconds(ns, *opt.origin_ns);
  return seconds - static_cast<double>(*opt.origin_ns) / 1e9;
}

/// Checks each row's stamp against the previous row's, as `order` asks.
class StampOrderCheck {
 public:
  StampOrderCheck(const std::string& path, const char* field, StampOrder order)
      : path_(path), field_(field), order_(order) {}

  void operator()(double t, std::string_view text, int line) {
    const bool back = have_previous_ && t < previous_;
    const bool equal = have_previous_ && t == previous_;
    if (back && order_ == StampOrder::kNonDecreasing) {
      throw ParseError(path_, line, field_,
                       fmt::format("timestamp {} is before the previous one ({}); the file must be sorted by time", text,
                                   previous_text_));
    }
    if ((back || equal) && order_ == StampOrder::kStrict) {
      throw ParseError(path_, line, field_,
                       fmt::format("timestamp {} does not increase (previous {}); duplicate or unsorted", text,
                                   previous_text_));
    }
    have_previous_ = true;
    previous_ = t;
    previous_text_ = text;
  }

 private:
  const std::string& path_;
  const char* field_;
  StampOrder order_;
  bool have_previous_ = false;
  double previous_ = 0.0;
  std::string previous_text_;
};

/// A line without leading and trailing blanks (spaces, tabs, carriage returns).
std::string_view trimmed(std::string_view sv) {
  const std::size_t b = sv.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  return sv.substr(b, sv.find_last_not_of(" \t\r") - b + 1);
}

/// Reads up to the next line that is neither blank nor a '#' comment; `sv` is it, trimmed.
bool next_data_line(std::istream& in, std::string& buf, int& line, std::string_view& sv) {
  while (std::getline(in, buf)) {
    ++line;
    sv = trimmed(buf);
    if (!sv.empty() && sv.front() != '#') return true;
  }
  return false;
}

bool is_csv(const std::string& path) { return path.size() >= 4 && path.substr(path.size() - 4) == ".csv"; }

std::ifstream open_or_throw(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(fmt::format("{}: file not found", path));
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{}: cannot open for reading", path));
  return in;
}

}  // namespace

Trajectory read_tum(const std::string& path, const StampOptions& stamps) {
  std::ifstream in = open_or_throw(path);
  StampOrderCheck check_order(path, "t", stamps.order);
  Trajectory traj;
  std::string buf;
  std::vector<std::string_view> f;
  int line = 0;
  while (std::getline(in, buf)) {
    ++line;
    for (char& c : buf)
      if (c == ',' || c == '\t') c = ' ';
    const std::string_view sv = trimmed(buf);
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
    StampedPose s;
    s.t = seconds_from_text(f[0], v[0], stamps);
    check_order(s.t, f[0], line);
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

Trajectory read_euroc_groundtruth(const std::string& path, const StampOptions& stamps) {
  std::ifstream in = open_or_throw(path);
  StampOrderCheck check_order(path, "timestamp_ns", stamps.order);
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
    if (!parse_integer_ns(f[0], ns)) {
      throw ParseError(path, line, "timestamp_ns", fmt::format("'{}' is not an integer nanosecond stamp", f[0]));
    }
    double v[7];
    static const char* names[] = {"p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z"};
    for (int i = 0; i < 7; ++i) {
      if (!parse_double(f[i + 1], v[i])) throw ParseError(path, line, names[i], fmt::format("'{}' is not a finite number", f[i + 1]));
    }
    StampedPose s;
    s.t = stamps.origin_ns ? relative_seconds(ns, *stamps.origin_ns) : static_cast<double>(ns) * 1e-9;
    check_order(s.t, f[0], line);
    s.p = {v[0], v[1], v[2]};
    s.q = checked_quaternion(v[3], v[4], v[5], v[6], path, line);
    traj.push_back(s);
  }
  return traj;
}

Trajectory read_kitti(const std::string& poses_path, const std::string& times_path, const StampOptions& stamps) {
  std::ifstream poses = open_or_throw(poses_path), times = open_or_throw(times_path);
  StampOrderCheck check_order(times_path, "t", stamps.order);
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
    std::string_view ts;
    if (!next_data_line(times, tl, tline, ts)) {
      throw ParseError(times_path, tline, "", fmt::format("fewer stamps than poses ({} has more)", poses_path));
    }
    double t = 0;
    if (!parse_double(ts, t)) throw ParseError(times_path, tline, "t", fmt::format("'{}' is not a finite number", ts));
    Eigen::Matrix3d R;
    R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0) {
      throw ParseError(poses_path, line, "R", "the 3x3 part is not a rotation");
    }
    StampedPose s;
    s.t = seconds_from_text(ts, t, stamps);
    check_order(s.t, ts, tline);
    s.p = {v[3], v[7], v[11]};
    s.q = Eigen::Quaterniond(R).normalized();
    traj.push_back(s);
  }
  return traj;
}

Trajectory read_trajectory(const std::string& path, const StampOptions& stamps) {
  if (is_csv(path)) return read_euroc_groundtruth(path, stamps);
  return read_tum(path, stamps);
}

int64_t first_stamp_ns(const std::string& path) {
  std::ifstream in = open_or_throw(path);
  const bool euroc = is_csv(path);
  std::string buf;
  std::string_view sv;
  int line = 0;
  if (!next_data_line(in, buf, line, sv)) throw Error(fmt::format("{}: no poses", path));
  const std::string_view field = sv.substr(0, sv.find_first_of(" ,\t"));
  int64_t ns = 0;
  if (euroc ? parse_integer_ns(field, ns) : parse_decimal_ns(field, ns)) return ns;
  double seconds = 0;
  if (!euroc && parse_double(field, seconds)) return std::llround(seconds * 1e9);
  throw ParseError(path, line, euroc ? "timestamp_ns" : "t", fmt::format("'{}' is not a stamp", field));
}

std::size_t count_duplicate_stamps(const Trajectory& traj) {
  std::size_t n = 0;
  for (std::size_t i = 1; i < traj.size(); ++i) n += traj[i].t == traj[i - 1].t;
  return n;
}

}  // namespace fusionmap
