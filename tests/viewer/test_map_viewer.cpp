// The map viewer: a map directory round-trips into a view, bad input is refused with a reason,
// and the page loads in headless Chromium (WebGL through SwiftShader) without a JavaScript error
// and draws: the screenshot of the canvas is not blank.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/trajectory_io.hpp"
#include "mapping/ply.hpp"
#include "test_util.hpp"
#include "viewer/map_viewer.hpp"

namespace fusionmap::viewer {
namespace {

/// A room's worth of points: a floor and two walls, coloured by height; a square trajectory; a
/// small grid with occupied walls.
std::string write_map_dir(const test::TempDir& dir) {
  mapping::Cloud cloud;
  for (int i = 0; i < 200; ++i) {
    for (int j = 0; j < 150; ++j) {
      const float x = 0.03f * i, y = 0.03f * j;
      cloud.push_back({Eigen::Vector3f(x, y, 0.0f), 120, 110, 90});
      if (j < 90) cloud.push_back({Eigen::Vector3f(x, 0.0f, y), 40, 90, static_cast<uint8_t>(100 + j)});
      if (i < 90 && j < 150) cloud.push_back({Eigen::Vector3f(0.0f, y, 0.03f * i), 200, 60, 60});
    }
  }
  mapping::write_ply(dir.file("cloud.ply"), cloud);
  Trajectory t;
  for (int k = 0; k < 40; ++k) {
    StampedPose p;
    p.t = 0.1 * k;
    p.p = {1.0 + 0.05 * k, 2.0, 0.0};
    t.push_back(p);
  }
  write_tum(dir.file("optimized.tum"), t);
  mapping::GlobalGrid g;
  g.cell_size_m = 0.1;
  g.width = 60;
  g.height = 45;
  g.log_odds.assign(static_cast<std::size_t>(g.width) * g.height, -2.0f);  // Free.
  for (int ix = 0; ix < g.width; ++ix) g.log_odds[ix] = 2.0f;  // The wall y = 0 occupied.
  mapping::write_grid(dir.file("grid"), g);
  return dir.str();
}

TEST(MapViewer, LoadsAMapDirectoryAndRefusesWhatIsMissing) {
  test::TempDir dir;
  write_map_dir(dir);
  const MapView v = load_map_dir(dir.str(), 10000, "test");
  EXPECT_LE(v.points.size(), 10000u);
  EXPECT_GT(v.points.size(), 8000u);  // Every 7th of 61,500.
  EXPECT_EQ(v.rgb.size(), 3 * v.points.size());
  ASSERT_EQ(v.trajectories.size(), 1u);
  EXPECT_EQ(v.trajectories[0].poses.size(), 40u);
  EXPECT_EQ(v.grid.width, 60);
  EXPECT_EQ(v.grid.height, 45);
  EXPECT_NEAR(v.grid.cell_size_m, 0.1, 1e-9);
  EXPECT_EQ(v.grid.pgm[static_cast<std::size_t>(44) * 60], 0);  // Bottom row (y = 0) occupied: the image's last row.
  EXPECT_EQ(v.grid.pgm[0], 254);
  test::TempDir empty;
  try {
    load_map_dir(empty.str(), 1000);
    FAIL() << "a directory without cloud.ply was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cloud.ply"), std::string::npos) << e.what();
  }
  try {
    viewer_html({v}, "t", empty.str());
    FAIL() << "no three.js, no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("libjs-three"), std::string::npos) << e.what();
  }
}

int run(const std::string& cmd) { return std::system(cmd.c_str()); }

TEST(MapViewer, ThePageRendersInHeadlessChromiumWithoutAnError) {
  test::TempDir dir;
  write_map_dir(dir);
  const MapView v = load_map_dir(dir.str(), 50000, "test");
  write_text_file(dir.file("map.html"), viewer_html({v, v}, "viewer test"));
  const std::string chromium =
      "chromium --headless --no-sandbox --disable-dev-shm-usage --use-angle=swiftshader --enable-unsafe-swiftshader "
      "--window-size=1000,800 --virtual-time-budget=8000 --user-data-dir=" + dir.file("profile") + " ";
  const std::string page = "file://" + dir.file("map.html");
  ASSERT_EQ(run(chromium + "--dump-dom " + page + " > " + dir.file("dom.html") + " 2> " + dir.file("dom.log")), 0)
      << test::read_file(dir.file("dom.log"));
  const std::string dom = test::read_file(dir.file("dom.html"));
  EXPECT_NE(dom.find("data-fm-status=\"rendered\""), std::string::npos)
      << "the page did not render; its status: " << dom.substr(0, std::min<std::size_t>(dom.find("<div"), 400));
  ASSERT_EQ(run(chromium + "--screenshot=" + dir.file("shot.png") + " " + page + " 2> " + dir.file("shot.log")), 0)
      << test::read_file(dir.file("shot.log"));
  const cv::Mat shot = cv::imread(dir.file("shot.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(shot.empty());
  // Pixels of the canvas area that are neither the page's white nor the canvas's clear grey.
  int drawn = 0, total = 0;
  for (int y = 120; y < shot.rows; ++y) {
    for (int x = 0; x < shot.cols; ++x) {
      const cv::Vec3b p = shot.at<cv::Vec3b>(y, x);
      ++total;
      const bool white = p[0] > 250 && p[1] > 250 && p[2] > 250;
      const bool clear = std::abs(p[0] - 0xf4) < 3 && std::abs(p[1] - 0xf4) < 3 && std::abs(p[2] - 0xf4) < 3;
      drawn += !white && !clear;
    }
  }
  std::printf("screenshot %dx%d: %.1f %% of the pixels below the title drawn\n", shot.cols, shot.rows, 100.0 * drawn / total);
  if (const char* keep = std::getenv("FUSIONMAP_KEEP_SCREENSHOT")) std::filesystem::copy_file(dir.file("shot.png"), keep,
                                                                      std::filesystem::copy_options::overwrite_existing);
  EXPECT_GT(drawn, total / 50) << "the canvas is blank";
}

}  // namespace
}  // namespace fusionmap::viewer
