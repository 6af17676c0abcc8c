#include "io/bag_rgbd.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "io/calibration.hpp"
#include "io/csv.hpp"
#include "io/ros_msgs.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

namespace {

/// The image's rows as an OpenCV matrix of `type` (a view of m.data; rows may be padded).
cv::Mat view(const ros::Image& m, int type) {
  return cv::Mat(static_cast<int>(m.height), static_cast<int>(m.width), type, const_cast<uint8_t*>(m.data.data()), m.step);
}

/// Colour as OpenCV's BGR, or the reason it cannot be.
std::optional<cv::Mat> to_bgr(const ros::Image& m, std::string& why) {
  const std::size_t px = static_cast<std::size_t>(m.width);
  auto fits = [&](int channels) { return m.step >= px * static_cast<std::size_t>(channels); };
  cv::Mat out;
  if ((m.encoding == "rgb8" || m.encoding == "bgr8") && fits(3)) {
    view(m, CV_8UC3).copyTo(out);
    if (m.encoding == "rgb8") cv::cvtColor(out, out, cv::COLOR_RGB2BGR);
  } else if ((m.encoding == "rgba8" || m.encoding == "bgra8") && fits(4)) {
    cv::cvtColor(view(m, CV_8UC4), out, m.encoding == "rgba8" ? cv::COLOR_RGBA2BGR : cv::COLOR_BGRA2BGR);
  } else if (m.encoding == "mono8" && fits(1)) {
    cv::cvtColor(view(m, CV_8UC1), out, cv::COLOR_GRAY2BGR);
  } else {
    why = fits(1) ? "colour encoding " + m.encoding + " not supported" : "image rows shorter than its width";
    return std::nullopt;
  }
  return out;
}

/// Depth as 16-bit millimetres (0 = none), or the reason it cannot be.
std::optional<cv::Mat> to_depth_mm(const ros::Image& m, std::string& why, long& out_of_range) {
  if (m.is_bigendian) {
    why = "big-endian depth not supported";
    return std::nullopt;
  }
  cv::Mat out;
  if (m.encoding == "16UC1" || m.encoding == "mono16") {
    if (m.step < m.width * 2u) {
      why = "image rows shorter than its width";
      return std::nullopt;
    }
    view(m, CV_16UC1).copyTo(out);
  } else if (m.encoding == "32FC1") {
    if (m.step < m.width * 4u) {
      why = "image rows shorter than its width";
      return std::nullopt;
    }
    const cv::Mat f = view(m, CV_32FC1);
    out.create(f.rows, f.cols, CV_16UC1);
    for (int r = 0; r < f.rows; ++r) {
      for (int c = 0; c < f.cols; ++c) {
        const float z = f.at<float>(r, c);
        const double mm = std::round(static_cast<double>(z) * 1000.0);
        // NaN, infinity and non-positive depths mean "no depth"; beyond 65.535 m does not fit.
        const bool ok = std::isfinite(z) && mm > 0 && mm <= 65535;
        if (std::isfinite(z) && mm > 65535) ++out_of_range;
        out.at<uint16_t>(r, c) = ok ? static_cast<uint16_t>(mm) : 0;
      }
    }
  } else {
    why = "depth encoding " + m.encoding + " not supported (16UC1 or 32FC1)";
    return std::nullopt;
  }
  return out;
}

std::string stamp_name(double t) { return fmt::format("{:.6f}", t); }

}  // namespace

BagRgbdResult extract_bag_rgbd(const Bag& bag, const BagRgbdTopics& topics, const std::string& out_dir,
                               const std::optional<Eigen::Isometry3d>& T_base_camera) {
  const auto infos = bag.on_topic(topics.camera_info);
  if (infos.empty()) throw Error(fmt::format("bag: no sensor_msgs/CameraInfo on {}", topics.camera_info));
  const ros::CameraInfo info = ros::decode_camera_info(infos.front()->data);
  if (!(info.K[0] > 0 && info.K[4] > 0)) throw Error(fmt::format("bag: {}: the camera matrix K has no focal length", topics.camera_info));
  BagRgbdResult res;
  for (double d : info.D) res.distortion = res.distortion || d != 0.0;

  const fs::path dir(out_dir);
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  std::string rgb_txt = "# colour images from " + topics.color + "\n", depth_txt = "# depth images (mm) from " + topics.depth + "\n";
  long out_of_range = 0;
  for (const BagMessage* msg : bag.on_topic(topics.color)) {
    const ros::Image m = ros::decode_image(msg->data);
    std::string why;
    const auto bgr = to_bgr(m, why);
    if (!bgr) {
      ++res.skipped[why];
      continue;
    }
    res.color_frame_id = m.header.frame_id;
    const std::string name = "rgb/" + stamp_name(m.header.stamp) + ".png";
    if (!cv::imwrite((dir / name).string(), *bgr)) throw Error(fmt::format("{}: cannot write", (dir / name).string()));
    rgb_txt += stamp_name(m.header.stamp) + " " + name + "\n";
    ++res.color_frames;
  }
  for (const BagMessage* msg : bag.on_topic(topics.depth)) {
    const ros::Image m = ros::decode_image(msg->data);
    std::string why;
    const auto depth = to_depth_mm(m, why, out_of_range);
    if (!depth) {
      ++res.skipped[why];
      continue;
    }
    const std::string name = "depth/" + stamp_name(m.header.stamp) + ".png";
    if (!cv::imwrite((dir / name).string(), *depth)) throw Error(fmt::format("{}: cannot write", (dir / name).string()));
    depth_txt += stamp_name(m.header.stamp) + " " + name + "\n";
    ++res.depth_frames;
  }
  if (out_of_range > 0) res.skipped["depth pixels beyond 65.535 m (set to no depth)"] = out_of_range;
  if (res.color_frames == 0) throw Error(fmt::format("bag: no usable colour image on {}", topics.color));
  if (res.depth_frames == 0) throw Error(fmt::format("bag: no usable depth image on {}", topics.depth));
  write_text_file((dir / "rgb.txt").string(), rgb_txt);
  write_text_file((dir / "depth.txt").string(), depth_txt);

  Calibration c;
  c.camera.width = static_cast<int>(info.width);
  c.camera.height = static_cast<int>(info.height);
  c.camera.fx = info.K[0];
  c.camera.fy = info.K[4];
  c.camera.cx = info.K[2];
  c.camera.cy = info.K[5];
  c.camera.depth_scale = 1000.0;
  if (T_base_camera) c.T_base_camera = *T_base_camera;
  write_calibration((dir / "calibration.yaml").string(), c);
  return res;
}

}  // namespace fusionmap
