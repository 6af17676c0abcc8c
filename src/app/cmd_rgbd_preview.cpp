// fusionmap rgbd-preview: a contact sheet of an RGB-D sequence, colour beside colour-mapped depth,
// for a person to look at (docs/ uses it for the rendered frames).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "io/rgbd.hpp"

namespace fusionmap::app {

namespace {

/// Depth in metres to a colour image: TURBO from 0 to max_depth_m, black where there is no depth.
cv::Mat colour_depth(const cv::Mat& depth_m, double max_depth_m) {
  cv::Mat scaled, bgr;
  depth_m.convertTo(scaled, CV_8U, 255.0 / max_depth_m);
  cv::applyColorMap(scaled, bgr, cv::COLORMAP_TURBO);
  bgr.setTo(cv::Scalar(0, 0, 0), depth_m == 0);
  return bgr;
}

cv::Mat labelled(cv::Mat img, const std::string& text) {
  cv::putText(img, text, {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(img, text, {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {255, 255, 255}, 1, cv::LINE_AA);
  return img;
}

}  // namespace

Runner add_rgbd_preview(CLI::App& app) {
  struct Opts {
    std::string dir;
    std::string out;
    int frames = 3;
    double max_depth = 6.0;
    std::vector<double> times;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("DIR", o->dir, "RGB-D sequence in the TUM layout (rgb.txt, depth.txt)")->required();
  app.add_option("--out", o->out, "Output PNG")->required();
  app.add_option("--frames", o->frames, "Frames spread evenly over the sequence")->capture_default_str();
  app.add_option("--at", o->times, "Show the frames nearest these stamps instead, s");
  app.add_option("--max-depth", o->max_depth, "Depth at the top of the colour map, m")->capture_default_str();
  return [o]() {
    const RgbdSequence seq = read_tum_rgbd(o->dir);
    std::vector<std::size_t> pick;
    if (!o->times.empty()) {
      for (double t : o->times) {
        std::size_t best = 0;
        for (std::size_t i = 0; i < seq.frames.size(); ++i) {
          if (std::abs(seq.frames[i].t - t) < std::abs(seq.frames[best].t - t)) best = i;
        }
        pick.push_back(best);
      }
    } else {
      const int n = std::max(1, o->frames);
      for (int k = 0; k < n; ++k) pick.push_back(k * (seq.frames.size() - 1) / std::max(1, n - 1));
    }
    std::vector<cv::Mat> rows;
    for (std::size_t i : pick) {
      RgbdFrame f;
      const FrameLoad load = load_frame(seq.frames[i], seq.depth_scale, f);
      if (!load.ok) throw Error(load.reason);
      cv::Mat row;
      cv::hconcat(labelled(f.rgb.clone(), fmt::format("colour t={:.2f} s", f.t)),
                  labelled(colour_depth(f.depth, o->max_depth), fmt::format("depth 0-{:.0f} m", o->max_depth)), row);
      rows.push_back(row);
    }
    cv::Mat sheet;
    cv::vconcat(rows, sheet);
    cv::resize(sheet, sheet, {}, 0.5, 0.5, cv::INTER_AREA);
    if (!cv::imwrite(o->out, sheet)) throw Error(fmt::format("{}: could not write the image", o->out));
    spdlog::info("wrote {} ({} frames)", o->out, pick.size());
    return 0;
  };
}

}  // namespace fusionmap::app
