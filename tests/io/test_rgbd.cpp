// RGB-D input: the real Open3D frames in tests/data, a TUM-layout sequence written here, and
// every bad-input case giving a reason instead of a crash.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "io/png_writer.hpp"
#include "io/rgbd.hpp"
#include "test_util.hpp"

#include <fmt/format.h>
#include <filesystem>

namespace fusionmap {

namespace {
const std::string kOpen3d = std::string(FUSIONMAP_TEST_DATA_DIR) + "/open3d-rgbd";

void write_pair(const std::string& rgb, const std::string& depth, cv::Size rgb_size, cv::Size depth_size,
                uint16_t depth_value) {
  cv::Mat c(rgb_size, CV_8UC3, cv::Scalar(40, 120, 200));
  cv::Mat d(depth_size, CV_16UC1, cv::Scalar(depth_value));
  ASSERT_TRUE(cv::imwrite(rgb, c));
  ASSERT_TRUE(cv::imwrite(depth, d));
}
}  // namespace

TEST(Rgbd, ReadsTheOpen3dFrames) {
  const RgbdSequence s = read_open3d_rgbd(kOpen3d);
  ASSERT_EQ(s.frames.size(), 5u);
  EXPECT_EQ(s.depth_scale, 1000.0);
  EXPECT_EQ(s.intrinsics.fx, 525.0);
  for (const auto& e : s.frames) {
    RgbdFrame f;
    const FrameLoad r = load_frame(e, s.depth_scale, f);
    ASSERT_TRUE(r.ok) << r.reason;
    EXPECT_EQ(f.rgb.cols, 640);
    EXPECT_EQ(f.rgb.rows, 480);
    EXPECT_EQ(f.depth.type(), CV_32FC1);
    // Real indoor depth: most pixels valid, values between 0.3 and 10 m.
    double lo, hi;
    cv::minMaxLoc(f.depth, &lo, &hi);
    EXPECT_GT(cv::countNonZero(f.depth), 640 * 480 / 2);
    EXPECT_LT(hi, 10.0);
    EXPECT_GT(hi, 0.3);
  }
}

TEST(Rgbd, Open3dLogTrajectory) {
  const auto T = read_open3d_log(kOpen3d + "/trajectory.log");
  ASSERT_EQ(T.size(), 5u);
  for (std::size_t i = 1; i < T.size(); ++i) {
    const Eigen::Isometry3d d = T[i - 1].inverse() * T[i];
    EXPECT_LT(d.translation().norm(), 0.1);  // A few centimetres between neighbours (README).
    EXPECT_LT(Eigen::AngleAxisd(d.linear()).angle() * 180 / 3.14159265, 2.0);
  }
}

TEST(Rgbd, TumLayoutAssociatesAndScalesDepth) {
  test::TempDir d;
  std::filesystem::create_directories(d.file("rgb"));
  std::filesystem::create_directories(d.file("depth"));
  std::string rgb_txt = "# color images\n", depth_txt = "# depth maps\n";
  for (int i = 0; i < 4; ++i) {
    const double t = 1.0 + 0.033 * i;
    write_pair(d.file(fmt::format("rgb/{}.png", i)), d.file(fmt::format("depth/{}.png", i)), {64, 48}, {64, 48}, 5000);
    rgb_txt += fmt::format("{:.6f} rgb/{}.png\n", t, i);
    depth_txt += fmt::format("{:.6f} depth/{}.png\n", t + 0.004, i);
  }
  depth_txt += "2.000000 depth/0.png\n";  // No colour partner: left out.
  test::write_file(d.file("rgb.txt"), rgb_txt);
  test::write_file(d.file("depth.txt"), depth_txt);
  const RgbdSequence s = read_tum_rgbd(d.str());
  ASSERT_EQ(s.frames.size(), 4u);
  EXPECT_EQ(s.depth_scale, 5000.0);
  RgbdFrame f;
  ASSERT_TRUE(load_frame(s.frames[2], s.depth_scale, f).ok);
  EXPECT_FLOAT_EQ(f.depth.at<float>(10, 10), 1.0f);  // 5000 units at scale 5000 = 1 m.
  EXPECT_NEAR(s.frames[2].t_depth - s.frames[2].t, 0.004, 1e-9);
}

TEST(Rgbd, BadFramesGiveReasons) {
  test::TempDir d;
  RgbdFrame f;
  RgbdEntry e{0.0, 0.0, d.file("none.png"), d.file("none_d.png"), nullptr, -1};
  EXPECT_NE(load_frame(e, 1000, f).reason.find("file not found"), std::string::npos);
  test::write_file(d.file("bad.png"), "this is not a PNG");
  write_pair(d.file("c.png"), d.file("dep.png"), {64, 48}, {64, 48}, 1000);
  e = {0, 0, d.file("bad.png"), d.file("dep.png"), nullptr, -1};
  EXPECT_NE(load_frame(e, 1000, f).reason.find("not a readable image"), std::string::npos);
  write_pair(d.file("c2.png"), d.file("d2.png"), {64, 48}, {32, 24}, 1000);
  e = {0, 0, d.file("c2.png"), d.file("d2.png"), nullptr, -1};
  EXPECT_NE(load_frame(e, 1000, f).reason.find("sizes differ"), std::string::npos);
  write_pair(d.file("c3.png"), d.file("d3.png"), {64, 48}, {64, 48}, 0);
  e = {0, 0, d.file("c3.png"), d.file("d3.png"), nullptr, -1};
  EXPECT_NE(load_frame(e, 1000, f).reason.find("zero everywhere"), std::string::npos);
  e = {0, 0, d.file("c3.png"), d.file("c3.png"), nullptr, -1};  // An 8-bit colour image as depth.
  EXPECT_NE(load_frame(e, 1000, f).reason.find("16-bit"), std::string::npos);
  EXPECT_NE(test::error_of<Error>([&] { read_tum_rgbd(d.str()); }).find("rgb.txt: file not found"), std::string::npos);
  test::write_file(d.file("bad.log"), "0 0 1\n1 0 0 0\n0 1 0 0\n");
  EXPECT_NE(test::error_of<ParseError>([&] { read_open3d_log(d.file("bad.log")); }).find("truncated"), std::string::npos);
}

TEST(PngWriter, RoundTripsColourGreyAndSixteenBitExactly) {
  test::TempDir d;
  cv::Mat bgr(37, 53, CV_8UC3), grey(37, 53, CV_8UC1), depth(37, 53, CV_16UC1);
  cv::randu(bgr, 0, 256);
  cv::randu(grey, 0, 256);
  cv::randu(depth, 0, 65536);
  depth.at<uint16_t>(0, 0) = 65535;
  depth.at<uint16_t>(0, 1) = 1;  // Both bytes matter: a byte-order slip would show here.
  for (const cv::Mat& m : {bgr, grey, depth}) {
    write_png_fast(d.file("x.png"), m);
    const cv::Mat back = cv::imread(d.file("x.png"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), m.type());
    EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0.0);
  }
  EXPECT_FALSE(std::filesystem::exists(d.file("x.png.tmp")));
  EXPECT_NE(test::error_of<Error>([&] { write_png_fast(d.file("f.png"), cv::Mat(4, 4, CV_32FC1)); }).find("f.png"),
            std::string::npos);
  EXPECT_NE(test::error_of<Error>([&] { write_png_fast(d.file("no/such/dir/a.png"), grey); }).find("cannot open"),
            std::string::npos);
}

}  // namespace fusionmap
