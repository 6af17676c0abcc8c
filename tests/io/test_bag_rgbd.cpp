// A recorded RGB-D camera out of a bag: colour in rgb8 and bgr8, depth in 16UC1 (mm) and 32FC1
// (m, with NaN holes), and CameraInfo, must come out in the TUM layout as the same pixels, the
// same depths in mm, and the camera's intrinsics; unsupported encodings are skipped and counted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "io/bag_rgbd.hpp"
#include "io/rgbd.hpp"
#include "io/ros_msgs.hpp"
#include "test_util.hpp"

namespace fusionmap {

namespace {

constexpr int kW = 32, kH = 24;

ros::Image color_image(int k, const std::string& encoding) {
  ros::Image m;
  m.header.stamp = 10.0 + 0.1 * k;
  m.header.frame_id = "camera_color_optical_frame";
  m.height = kH;
  m.width = kW;
  m.encoding = encoding;
  m.step = kW * 3 + 4;  // Padded rows, as some drivers send them.
  m.data.assign(static_cast<std::size_t>(m.step) * kH, 0);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c)
      for (int ch = 0; ch < 3; ++ch) m.data[r * m.step + c * 3 + ch] = static_cast<uint8_t>(r * 7 + c * 3 + ch * 50 + k);
  return m;
}

/// The true depth of pixel (r, c) in frame k, mm (0 = none).
uint16_t depth_mm(int k, int r, int c) { return (r + c) % 11 == 0 ? 0 : static_cast<uint16_t>(500 + 10 * r + c + k); }

ros::Image depth_image(int k, bool as_float) {
  ros::Image m;
  m.header.stamp = 10.0 + 0.1 * k + 0.003;
  m.height = kH;
  m.width = kW;
  m.encoding = as_float ? "32FC1" : "16UC1";
  m.step = kW * (as_float ? 4 : 2);
  m.data.resize(static_cast<std::size_t>(m.step) * kH);
  for (int r = 0; r < kH; ++r) {
    for (int c = 0; c < kW; ++c) {
      const uint16_t d = depth_mm(k, r, c);
      uint8_t* p = m.data.data() + r * m.step + c * (as_float ? 4 : 2);
      if (as_float) {
        const float z = d == 0 ? std::nanf("") : static_cast<float>(d) / 1000.0f;
        std::memcpy(p, &z, 4);
      } else {
        std::memcpy(p, &d, 2);
      }
    }
  }
  return m;
}

Bag camera_bag(bool float_depth) {
  Bag bag;
  bag.connections[1] = {1, "/camera/color/image_raw", "sensor_msgs/Image", "*", ""};
  bag.connections[2] = {2, "/camera/aligned_depth_to_color/image_raw", "sensor_msgs/Image", "*", ""};
  bag.connections[3] = {3, "/camera/color/camera_info", "sensor_msgs/CameraInfo", "*", ""};
  ros::CameraInfo info;
  info.width = kW;
  info.height = kH;
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  info.K = {30.5, 0, 15.5, 0, 31.0, 11.5, 0, 0, 1};
  bag.messages.push_back({3, 10.0, ros::encode(info)});
  for (int k = 0; k < 5; ++k) {
    bag.messages.push_back({1, 10.0 + 0.1 * k, ros::encode(color_image(k, k % 2 ? "bgr8" : "rgb8"))});
    bag.messages.push_back({2, 10.0 + 0.1 * k, ros::encode(depth_image(k, float_depth))});
  }
  ros::Image odd = color_image(9, "yuv422");
  bag.messages.push_back({1, 11.0, ros::encode(odd)});
  return bag;
}

}  // namespace

TEST(BagRgbd, ImagesAndIntrinsicsComeOutExactly) {
  for (const bool float_depth : {false, true}) {
    test::TempDir dir;
    const BagRgbdResult r = extract_bag_rgbd(camera_bag(float_depth), {}, dir.str(), std::nullopt);
    EXPECT_EQ(r.color_frames, 5);
    EXPECT_EQ(r.depth_frames, 5);
    EXPECT_EQ(r.skipped.at("colour encoding yuv422 not supported"), 1);
    EXPECT_EQ(r.color_frame_id, "camera_color_optical_frame");
    const RgbdSequence seq = read_tum_rgbd(dir.str());
    ASSERT_EQ(seq.frames.size(), 5u);
    EXPECT_EQ(seq.intrinsics.fx, 30.5);
    EXPECT_EQ(seq.intrinsics.cy, 11.5);
    EXPECT_EQ(seq.depth_scale, 1000.0);
    for (int k = 0; k < 5; ++k) {
      RgbdFrame f;
      ASSERT_TRUE(load_frame(seq.frames[k], seq.depth_scale, f).ok);
      const ros::Image c = color_image(k, "rgb8");
      for (int row = 0; row < kH; ++row) {
        for (int col = 0; col < kW; ++col) {
          const cv::Vec3b bgr = f.rgb.at<cv::Vec3b>(row, col);
          const uint8_t* px = c.data.data() + row * c.step + col * 3;
          // Frames sent as rgb8 carry R G B; those sent as bgr8 carried the same bytes as B G R.
          if (k % 2 == 0) ASSERT_EQ(bgr, cv::Vec3b(px[2], px[1], px[0])) << k;
          else ASSERT_EQ(bgr, cv::Vec3b(px[0], px[1], px[2])) << k;
          ASSERT_NEAR(f.depth.at<float>(row, col), depth_mm(k, row, col) / 1000.0, 1e-6) << k << " " << row << " " << col;
        }
      }
    }
  }
}

TEST(BagRgbd, MissingTopicsAreErrorsThatNameThem) {
  test::TempDir dir;
  Bag bag = camera_bag(false);
  BagRgbdTopics t;
  t.camera_info = "/nope/camera_info";
  EXPECT_NE(test::error_of<Error>([&] { extract_bag_rgbd(bag, t, dir.str(), std::nullopt); }).find("/nope/camera_info"),
            std::string::npos);
  t = BagRgbdTopics{};
  t.depth = "/nope/depth";
  EXPECT_NE(test::error_of<Error>([&] { extract_bag_rgbd(bag, t, dir.str(), std::nullopt); }).find("/nope/depth"),
            std::string::npos);
}

}  // namespace fusionmap
