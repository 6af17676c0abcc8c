#include "io/librsf.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string_view>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/trajectory_io.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

namespace {

/// A field as an error message shows it: at most 32 characters, anything unprintable as '?' (a
/// binary file's bytes would otherwise go to the terminal).
std::string shown(std::string_view v) {
  std::string out(v.substr(0, 32));
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  return v.size() > 32 ? out + "..." : out;
}


/// The columns of each line type, the type first (the names used in error messages).
const std::vector<std::string> kRangeFields{"type", "t_s", "range_m", "variance_m2", "anchor_x_m", "anchor_y_m", "anchor_id", "snr"};
// The wheel columns as libRSF's own OdometryFactor2DDifferential reads them (its readme names the
// first "right"): the first is vx - b vyaw, the left wheel's for a counter-clockwise yaw, and b is
// the distance from the robot's centre to each wheel, half the track.
const std::vector<std::string> kOdomFields{"type",         "t_s",      "v_left_mps", "v_right_mps", "v_y_mps",
                                           "half_track_m", "var_left", "var_right",  "var_y"};
const std::vector<std::string> kPointFields{"type", "t_s", "x_m", "y_m", "c_xx", "c_xy", "c_yx", "c_yy"};

/// The fields of one line, split on spaces and tabs.
void split_ws(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
}

class LineParser {
 public:
  LineParser(const std::string& path, int line, const std::vector<std::string_view>& fields,
             const std::vector<std::string>& names)
      : path_(path), line_(line), fields_(fields), names_(names) {
    if (fields.size() != names.size()) {
      std::string layout;
      for (std::size_t k = 1; k < names.size(); ++k) layout += " " + names[k];
      throw ParseError(path, line, "",
                       fmt::format("{} needs {} fields ({}{}), found {}", fields[0], names.size(), fields[0], layout,
                                   fields.size()));
    }
  }

  double number(std::size_t k) const {
    const std::string_view s = fields_[k];
    double v = 0;
    const char* b = s.data();
    const char* e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    const auto res = std::from_chars(b, e, v);
    if (b == e || res.ec != std::errc() || res.ptr != e) throw error(k, fmt::format("'{}' is not a number", shown(s)));
    if (!std::isfinite(v)) throw error(k, fmt::format("'{}' is not finite (NaN or Inf)", shown(s)));
    return v;
  }

  int integer(std::size_t k) const {
    const std::string_view s = fields_[k];
    int v = 0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size()) {
      throw error(k, fmt::format("'{}' is not an integer", shown(s)));
    }
    return v;
  }

  double variance(std::size_t k) const {
    const double v = number(k);
    if (!(v > 0)) throw error(k, fmt::format("a variance must be > 0, is {}", v));
    return v;
  }

  [[nodiscard]] ParseError error(std::size_t k, const std::string& why) const {
    return ParseError(path_, line_, names_[k], why);
  }

 private:
  const std::string& path_;
  int line_;
  const std::vector<std::string_view>& fields_;
  const std::vector<std::string>& names_;
};

/// Stamps of one line type must not go backwards (strict: nor repeat).
struct TimeOrder {
  const char* type;
  bool strict;
  double previous = -std::numeric_limits<double>::infinity();
  int previous_line = 0;

  void check(double t, const LineParser& p, int line) {
    if (t < previous || (strict && t == previous)) {
      throw p.error(1, fmt::format("time {} is {} the previous {} line's ({}, line {}): time must {}", t,
                                   t == previous ? "equal to" : "before", type, previous, previous_line,
                                   strict ? "increase" : "not go backwards"));
    }
    previous = t;
    previous_line = line;
  }
};

bool dir_has_entries(const fs::path& p) {
  std::error_code ec;
  fs::directory_iterator it(p, ec);
  if (ec) throw Error(fmt::format("{}: cannot list the directory: {}", p.string(), ec.message()));
  return it != fs::directory_iterator();
}

}  // namespace

RsfRecording read_librsf(const std::string& path) {
  if (!fs::exists(path)) throw Error(fmt::format("{}: file not found", path));
  if (fs::is_directory(path)) throw Error(fmt::format("{}: is a directory, not a libRSF text file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open for reading", path));
  RsfRecording rec;
  TimeOrder range_order{"range2", false};
  TimeOrder odom_order{"odom2diff", true};
  TimeOrder point_order{"point2", true};
  std::optional<double> wheelbase;
  int wheelbase_line = 0;
  std::string buf;
  std::vector<std::string_view> f;
  int line = 0;
  while (std::getline(in, buf)) {
    ++line;
    std::string_view s(buf);
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    split_ws(s, f);
    if (f.empty()) continue;
    if (f[0] == "range2") {
      const LineParser p(path, line, f, kRangeFields);
      RsfRange r;
      r.t = p.number(1);
      range_order.check(r.t, p, line);
      r.range_m = p.number(2);
      if (r.range_m < 0) throw p.error(2, fmt::format("a range must be >= 0, is {}", r.range_m));
      r.variance_m2 = p.variance(3);
      r.anchor = {p.number(4), p.number(5)};
      r.anchor_id = p.integer(6);
      r.snr = p.number(7);
      rec.ranges.push_back(r);
    } else if (f[0] == "odom2diff") {
      const LineParser p(path, line, f, kOdomFields);
      RsfOdometry o;
      o.t = p.number(1);
      odom_order.check(o.t, p, line);
      o.v_left_mps = p.number(2);
      o.v_right_mps = p.number(3);
      o.v_y_mps = p.number(4);
      o.half_track_m = p.number(5);
      if (!(o.half_track_m > 0)) throw p.error(5, fmt::format("the half track must be > 0, is {}", o.half_track_m));
      if (!wheelbase) {
        wheelbase = o.half_track_m;
        wheelbase_line = line;
      } else if (o.half_track_m != *wheelbase) {
        throw p.error(5, fmt::format("half track {} differs from {} on line {}: all odom2diff lines must agree",
                                     o.half_track_m, *wheelbase, wheelbase_line));
      }
      o.var_left = p.variance(6);
      o.var_right = p.variance(7);
      o.var_y = p.variance(8);
      rec.odometry.push_back(o);
    } else if (f[0] == "point2") {
      const LineParser p(path, line, f, kPointFields);
      RsfPoint pt;
      pt.t = p.number(1);
      point_order.check(pt.t, p, line);
      pt.p = {p.number(2), p.number(3)};
      for (std::size_t k = 4; k < 8; ++k) p.number(k);  // The covariance: unused, but it must be numbers.
      rec.points.push_back(pt);
    } else {
      throw ParseError(path, line, "type",
                       fmt::format("unknown measurement type '{}' (expected range2, odom2diff or point2)", shown(f[0])));
    }
  }
  if (in.bad()) throw Error(fmt::format("{}: read failed", path));
  return rec;
}

RsfImport librsf_to_dataset(const RsfRecording& input, const std::optional<RsfRecording>& truth,
                            const std::string& source, const std::string& truth_source) {
  if (input.ranges.empty() && input.odometry.empty()) {
    throw Error(fmt::format("{}: no range2 or odom2diff lines: nothing to import", source));
  }
  const std::vector<RsfPoint>* points = &input.points;
  if (truth) {
    if (!truth->ranges.empty() || !truth->odometry.empty()) {
      throw Error(fmt::format("{}: a ground-truth file holds point2 lines only; it has {} range2 and {} odom2diff lines",
                              truth_source, truth->ranges.size(), truth->odometry.size()));
    }
    if (!input.points.empty()) {
      throw Error(fmt::format("{}: has point2 lines, and so has the ground-truth file {}: give the ground truth once",
                              source, truth_source));
    }
    points = &truth->points;
  }
  RsfImport imp;
  Dataset& d = imp.dataset;
  d.calibration.beacons.clear();                          // The anchors come with each range.
  d.calibration.p_hedge_in_base = Eigen::Vector3d::Zero();  // Planar: the tag at the anchors' height.
  for (const RsfRange& r : input.ranges) {
    IpsRange x;
    x.t = r.t;
    x.time_since_emission_s = 0.0;
    x.beacon_address = r.anchor_id;
    x.distance_m = r.range_m;
    x.valid = true;
    x.anchor_in_map = Eigen::Vector3d(r.anchor.x(), r.anchor.y(), 0.0);
    x.variance_m2 = r.variance_m2;
    imp.anchors.emplace(r.anchor_id, *x.anchor_in_map);
    d.ips_ranges.push_back(x);
  }
  for (const RsfOdometry& o : input.odometry) {
    d.wheel_speeds.push_back({o.t, o.v_left_mps, o.v_right_mps, o.var_left, o.var_right});
    if (o.v_y_mps != 0.0) ++imp.lateral_speeds_dropped;
  }
  if (!input.odometry.empty()) {
    imp.wheelbase_m = 2.0 * input.odometry.front().half_track_m;  // The track: wheel to wheel.
    d.calibration.wheelbase_m = *imp.wheelbase_m;
  }
  for (const RsfPoint& p : *points) {
    StampedPose s;
    s.t = p.t;
    s.p = Eigen::Vector3d(p.p.x(), p.p.y(), 0.0);
    d.groundtruth.push_back(s);
  }
  return imp;
}

std::string format_librsf_calibration(const RsfImport& imp) {
  std::string s;
  s += "# fusionmap calibration of a recording imported from libRSF (fusionmap import-rsf).\n";
  s += "# Planar data: the anchors come with each range (ips_ranges.csv, z = 0), and the UWB tag is taken\n";
  s += "# to be at base_link's origin, at the anchors' height. Everything else is the defaults.\n";
  s += "ips:\n";
  s += "  p_hedge_in_base: [0, 0, 0]\n";
  s += "  beacons: []  # none: the ranges carry their anchors\n";
  if (imp.wheelbase_m) {
    s += "wheels:\n";
    s += fmt::format("  wheelbase_m: {}  # twice the odom2diff lines' half track\n", *imp.wheelbase_m);
  }
  return s;
}

RsfImport import_librsf(const std::string& input, const std::string& out_dir, const RsfImportOptions& opt) {
  const fs::path out(out_dir);
  if (fs::exists(out)) {
    if (!fs::is_directory(out)) throw Error(fmt::format("{}: exists and is not a directory", out_dir));
    if (!opt.force && dir_has_entries(out)) {
      throw Error(fmt::format("{}: exists and is not empty; an import never overwrites one (pass --force to write into it)",
                              out_dir));
    }
  }
  const RsfRecording rec = read_librsf(input);
  std::optional<RsfRecording> truth;
  if (opt.truth) truth = read_librsf(*opt.truth);
  RsfImport imp = librsf_to_dataset(rec, truth, input, opt.truth.value_or(""));

  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw Error(fmt::format("{}: cannot create directory: {}", out_dir, ec.message()));
  const Dataset& d = imp.dataset;
  // Each file whole or not at all (write_text_file renames a finished temporary into place). A
  // file this import has no content for is removed, so that a stale one from an earlier import
  // (with --force) is not read as this recording's.
  auto put = [&](const char* name, bool have, const auto& text) {
    const fs::path p = out / name;
    if (have) {
      write_text_file(p.string(), text());
      imp.files.push_back(name);
    } else {
      fs::remove(p, ec);
    }
  };
  put("calibration.yaml", true, [&] { return format_librsf_calibration(imp); });
  put("ips_ranges.csv", !d.ips_ranges.empty(), [&] { return format_ips_ranges(d.ips_ranges); });
  put("wheel_speeds.csv", !d.wheel_speeds.empty(), [&] { return format_wheel_speeds(d.wheel_speeds); });
  put("groundtruth.txt", !d.groundtruth.empty(), [&] { return format_tum(d.groundtruth); });
  return imp;
}

}  // namespace fusionmap
