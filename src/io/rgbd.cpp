#include "io/rgbd.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/stamps.hpp"
#include "io/csv.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

namespace {

struct StampedFile {
  double t;
  std::string path;
};

std::vector<StampedFile> read_list(const fs::path& file) {
  if (!fs::exists(file)) throw Error(fmt::format("{}: file not found", file.string()));
  std::ifstream in(file);
  std::vector<StampedFile> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || line == "\r") continue;
    std::istringstream ss(line);
    std::string t_text, path;
    ss >> t_text >> path;
    double t = 0;
    if (!parse_double(t_text, t)) throw ParseError(file.string(), n, "timestamp", fmt::format("'{}' is not a number", t_text));
    if (path.empty()) throw ParseError(file.string(), n, "filename", "missing");
    if (!out.empty() && t <= out.back().t) throw ParseError(file.string(), n, "timestamp", "does not increase");
    out.push_back({t, (file.parent_path() / path).string()});
  }
  return out;
}

}  // namespace

RgbdSequence read_tum_rgbd(const std::string& dir, double max_diff_s) {
  const fs::path d(dir);
  const auto rgb = read_list(d / "rgb.txt");
  const auto depth = read_list(d / "depth.txt");
  std::vector<double> tr, td;
  for (const auto& x : rgb) tr.push_back(x.t);
  for (const auto& x : depth) td.push_back(x.t);
  RgbdSequence s;
  s.depth_scale = 5000.0;  // The TUM RGB-D benchmark's published depth scale.
  s.intrinsics = CameraIntrinsics{640, 480, 525.0, 525.0, 319.5, 239.5, 5000.0};
  if (fs::exists(d / "calibration.yaml")) {
    s.intrinsics = read_calibration((d / "calibration.yaml").string()).camera;
    s.depth_scale = s.intrinsics.depth_scale;
  }
  for (const auto& [i, j] : associate_greedy(tr, td, max_diff_s)) {
    s.frames.push_back({rgb[i].t, depth[j].t, rgb[i].path, depth[j].path});
  }
  if (s.frames.empty()) throw Error(fmt::format("{}: no colour and depth images within {} s of each other", dir, max_diff_s));
  return s;
}

RgbdSequence read_open3d_rgbd(const std::string& dir) {
  const fs::path d(dir);
  const fs::path match = d / "rgbd.match";
  if (!fs::exists(match)) throw Error(fmt::format("{}: file not found", match.string()));
  RgbdSequence s;
  s.depth_scale = 1000.0;
  s.intrinsics = CameraIntrinsics{640, 480, 525.0, 525.0, 319.5, 239.5, 1000.0};
  std::ifstream in(match);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string depth, rgb;
    ss >> depth >> rgb;
    if (rgb.empty()) throw ParseError(match.string(), n, "", "expected 'depth_path colour_path'");
    const double t = static_cast<double>(s.frames.size());
    s.frames.push_back({t, t, (d / rgb).string(), (d / depth).string()});
  }
  return s;
}

std::vector<Eigen::Isometry3d> read_open3d_log(const std::string& path) {
  if (!fs::exists(path)) throw Error(fmt::format("{}: file not found", path));
  std::ifstream in(path);
  std::vector<Eigen::Isometry3d> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      std::string row;
      if (!std::getline(in, row)) throw ParseError(path, n + r + 1, "", "truncated: expected 4 matrix rows after the id line");
      std::istringstream ss(row);
      for (int c = 0; c < 4; ++c) {
        if (!(ss >> M(r, c))) throw ParseError(path, n + r + 1, fmt::format("m{}{}", r, c), "not a number");
      }
    }
    n += 4;
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6) {
      throw ParseError(path, n, "R", "the 3x3 part is not a rotation");
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = M.topRightCorner<3, 1>();
    out.push_back(T);
  }
  return out;
}

FrameLoad load_frame(const RgbdEntry& e, double depth_scale, RgbdFrame& out) {
  cv::Mat rgb, raw;
  if (!e.provider || !e.provider->provide(e, rgb, raw)) {
    if (e.provider) e.provider->ensure(e);
    if (!fs::exists(e.rgb_path)) return {false, fmt::format("{}: file not found", e.rgb_path)};
    if (!fs::exists(e.depth_path)) return {false, fmt::format("{}: file not found", e.depth_path)};
    rgb = cv::imread(e.rgb_path, cv::IMREAD_COLOR);
    if (rgb.empty()) return {false, fmt::format("{}: not a readable image (corrupt or unknown format)", e.rgb_path)};
    raw = cv::imread(e.depth_path, cv::IMREAD_UNCHANGED);
    if (raw.empty()) return {false, fmt::format("{}: not a readable image (corrupt or unknown format)", e.depth_path)};
  }
  if (rgb.type() != CV_8UC3) return {false, fmt::format("{}: colour must be 8-bit, 3 channels", e.rgb_path)};
  if (raw.type() != CV_16UC1) return {false, fmt::format("{}: depth must be 16-bit single-channel", e.depth_path)};
  if (raw.size() != rgb.size()) {
    return {false, fmt::format("{} is {}x{} but {} is {}x{}: depth and colour sizes differ", e.depth_path, raw.cols,
                               raw.rows, e.rgb_path, rgb.cols, rgb.rows)};
  }
  if (cv::countNonZero(raw) == 0) return {false, fmt::format("{}: depth is zero everywhere", e.depth_path)};
  out.t = e.t;
  out.rgb = rgb;
  raw.convertTo(out.depth, CV_32F, 1.0 / depth_scale);
  return {true, ""};
}

}  // namespace fusionmap
