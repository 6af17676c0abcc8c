// The evaluation report: plots that decode and are not blank, an HTML file that renders in headless
// Chromium (Debian's chromium package) to a screenshot that is not blank.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "core/angles.hpp"
#include "eval/report.hpp"
#include "test_util.hpp"

namespace fusionmap {

namespace {

struct Decoded {
  int width = 0, height = 0;
  std::size_t distinct_colours = 0;
  double non_white_fraction = 0.0;
};

/// Decodes a PNG with libpng into RGBA; throws on a corrupt file.
Decoded decode_png(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) throw std::runtime_error(path + ": " + img.message);
  img.format = PNG_FORMAT_RGBA;
  std::vector<uint8_t> px(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, px.data(), 0, nullptr)) throw std::runtime_error(path + ": " + img.message);
  Decoded d;
  d.width = static_cast<int>(img.width);
  d.height = static_cast<int>(img.height);
  std::set<uint32_t> colours;
  std::size_t non_white = 0;
  for (std::size_t i = 0; i + 3 < px.size(); i += 4) {
    colours.insert((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
    non_white += (px[i] < 250 || px[i + 1] < 250 || px[i + 2] < 250);
  }
  d.distinct_colours = colours.size();
  d.non_white_fraction = static_cast<double>(non_white) / (px.size() / 4);
  return d;
}

std::vector<EstimateReport> sample_reports() {
  Trajectory gt, est;
  for (int i = 0; i < 300; ++i) {
    const double a = 0.02 * i;
    gt.push_back({0.1 * i, {2 * std::cos(a), 1.5 * std::sin(a), 0}, quat_from_yaw(a)});
    est.push_back({0.1 * i, gt.back().p + Eigen::Vector3d(0.01 * std::sin(0.3 * i), 0.005, 0), gt.back().q});
  }
  AteOptions o;
  o.align = AlignMode::kNone;
  EstimateReport r;
  r.name = "fused";
  r.ate = compute_ate(gt, est, o);
  r.rpe = compute_rpe(r.ate.gt_matched, r.ate.est_aligned, {});
  r.segments = compute_segment_errors(r.ate.gt_matched, r.ate.est_aligned);
  EstimateReport raw = r;
  raw.name = "raw";
  return {r, raw};
}

}  // namespace

TEST(Report, PlotsDecodeAndAreNotBlank) {
  test::TempDir d;
  const ReportFiles f = write_report(d.str(), "test", sample_reports());
  ASSERT_EQ(f.png.size(), 5u);  // Top view, error over time, per axis, ATE bars, segment box plots.
  for (const auto& png : f.png) {
    const Decoded img = decode_png(png);
    EXPECT_EQ(img.width, 1000) << png;
    EXPECT_EQ(img.height, 700) << png;
    EXPECT_GT(img.distinct_colours, 10u) << png;
    EXPECT_GT(img.non_white_fraction, 0.005) << png;
  }
  for (const auto& svg : f.svg) EXPECT_NE(test::read_file(svg).find("<svg"), std::string::npos) << svg;
  const std::string html = test::read_file(f.html);
  EXPECT_NE(html.find("<table>"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(html.find("src='plots/"), std::string::npos) << "the report must not depend on other files";
}

TEST(Report, RendersInHeadlessChromium) {
  ASSERT_EQ(std::system("command -v chromium > /dev/null 2>&1"), 0)
      << "chromium is not installed: scripts/setup.sh installs Debian's chromium package";
  test::TempDir d;
  const ReportFiles f = write_report(d.str(), "test", sample_reports());
  const std::string shot = d.file("shot.png");
  const std::string cmd =
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync --user-data-dir='" + d.file("profile") +
      "' --window-size=1100,1400 --screenshot='" + shot + "' 'file://" + f.html + "' > '" + d.file("chromium.log") +
      "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_file(d.file("chromium.log"));
  const Decoded img = decode_png(shot);
  EXPECT_EQ(img.width, 1100);
  EXPECT_GT(img.distinct_colours, 50u) << "the screenshot looks blank";
  EXPECT_GT(img.non_white_fraction, 0.02) << "the screenshot looks blank";
}

TEST(Report, Base64) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
}

}  // namespace fusionmap
