// ROS 1 bags as robots leave them: test2.bag rewritten uncompressed, bz2 and lz4, with and without
// its index, must read back message for message; a bag cut short reads up to its last whole
// record and counts the rest; a corrupt lz4 chunk is an error naming the byte. Every message type
// fusionmap reads round-trips through its encoder, and the encoder reproduces the recorder's bytes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag_writer.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;
using test::TempDir;

namespace {

const std::string kBag = std::string(FUSIONMAP_TEST_DATA_DIR) + "/robot_localization/test2.bag";

void expect_same_messages(const Bag& a, const Bag& b) {
  ASSERT_EQ(a.messages.size(), b.messages.size());
  for (std::size_t i = 0; i < a.messages.size(); ++i) {
    const BagMessage &x = a.messages[i], &y = b.messages[i];
    ASSERT_EQ(a.connections.at(x.connection).topic, b.connections.at(y.connection).topic) << i;
    ASSERT_EQ(x.data, y.data) << i;
    ASSERT_NEAR(x.t_record, y.t_record, 1e-9) << i;
  }
}

ros::Header header(double t, const std::string& frame) {
  ros::Header h;
  h.seq = 7;
  h.stamp = t;
  h.frame_id = frame;
  return h;
}

}  // namespace

TEST(RosbagWrite, EveryCompressionWithAndWithoutIndexReadsBackTheSame) {
  const Bag original = read_bag(kBag);
  TempDir dir;
  for (const std::string comp : {"none", "bz2", "lz4"}) {
    for (const bool index : {true, false}) {
      const std::string path = dir.file(comp + (index ? "_indexed.bag" : "_unindexed.bag"));
      BagWriteOptions o;
      o.compression = comp;
      o.index = index;
      o.chunk_size = 64 * 1024;  // Several chunks.
      write_bag(path, original, o);
      const Bag back = read_bag(path);
      SCOPED_TRACE(path);
      EXPECT_GT(back.chunks, 5);
      EXPECT_EQ(back.truncated_bytes, 0);
      expect_same_messages(original, back);
      for (const auto& [id, c] : original.connections) {
        EXPECT_EQ(back.connections.at(id).type, c.type);
        EXPECT_EQ(back.connections.at(id).definition, c.definition);
      }
    }
  }
}

TEST(RosbagWrite, ABagCutShortKeepsItsWholeRecordsAndCountsTheRest) {
  const Bag original = read_bag(kBag);
  TempDir dir;
  const std::string path = dir.file("cut.bag");
  BagWriteOptions o;
  o.compression = "lz4";
  o.index = false;  // A recorder that died leaves no index.
  o.chunk_size = 32 * 1024;
  write_bag(path, original, o);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 5000);  // Into the last chunk.
  const Bag cut = read_bag(path);
  EXPECT_GT(cut.truncated_bytes, 0);
  EXPECT_LT(cut.messages.size(), original.messages.size());
  EXPECT_GT(cut.messages.size(), original.messages.size() * 8 / 10);
  for (std::size_t i = 0; i < cut.messages.size(); ++i) ASSERT_EQ(cut.messages[i].data, original.messages[i].data);
}

TEST(RosbagWrite, ACorruptLz4ChunkIsAnErrorNamingTheByte) {
  const Bag original = read_bag(kBag);
  TempDir dir;
  const std::string path = dir.file("bad.bag");
  BagWriteOptions o;
  o.compression = "lz4";
  write_bag(path, original, o);
  {
    // The first chunk's LZ4 frame: its magic number, then a stretch of its blocks.
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t frame = bytes.find(std::string("\x04\x22\x4D\x18", 4));
    ASSERT_NE(frame, std::string::npos);
    std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(frame + 40));
    for (int i = 0; i < 64; ++i) io.put(static_cast<char>(0xA5));
  }
  const std::string e = error_of<Error>([&] { read_bag(path); });
  EXPECT_NE(e.find("bad.bag"), std::string::npos) << e;
  EXPECT_NE(e.find("byte"), std::string::npos) << e;
  EXPECT_NE(e.find("lz4"), std::string::npos) << e;
}

// The encoders write test2.bag's messages back byte for byte: they follow the real serialisation.
TEST(RosMessages, EncodersReproduceTheRecordersBytes) {
  const Bag bag = read_bag(kBag);
  for (const BagMessage* m : bag.on_topic("/imu/data")) ASSERT_EQ(ros::encode(ros::decode_imu(m->data)), m->data);
  for (const BagMessage* m : bag.on_topic("/jackal_velocity_controller/odom")) {
    ASSERT_EQ(ros::encode(ros::decode_odometry(m->data)), m->data);
  }
}

TEST(RosMessages, EveryReadTypeRoundTrips) {
  ros::PoseWithCovarianceStamped p;
  p.header = header(12.25, "map");
  p.position = {1, 2, 3};
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  p.covariance(5, 5) = 0.04;
  p.covariance(0, 1) = 0.001;
  const auto p2 = ros::decode_pose_with_covariance(ros::encode(p));
  EXPECT_EQ(p2.header.frame_id, "map");
  EXPECT_NEAR(p2.header.stamp, 12.25, 1e-9);
  EXPECT_EQ(p2.position, p.position);
  EXPECT_NEAR(p2.orientation.angularDistance(p.orientation), 0.0, 1e-12);
  EXPECT_EQ(p2.covariance, p.covariance);

  ros::TwistWithCovarianceStamped t;
  t.header = header(3.5, "base_link");
  t.linear = {0.3, 0, 0};
  t.angular = {0, 0, 0.7};
  t.covariance(0, 0) = 1e-4;
  const auto t2 = ros::decode_twist_with_covariance(ros::encode(t));
  EXPECT_EQ(t2.linear, t.linear);
  EXPECT_EQ(t2.angular, t.angular);
  EXPECT_EQ(t2.covariance, t.covariance);

  ros::Range r;
  r.header = header(4.0, "sonar");
  r.field_of_view = 0.5f;
  r.min_range = 0.02f;
  r.max_range = 4.0f;
  r.range = 1.25f;
  const auto r2 = ros::decode_range(ros::encode(r));
  EXPECT_EQ(r2.range, 1.25f);
  EXPECT_EQ(r2.max_range, 4.0f);

  ros::TfMessage tf;
  for (int i = 0; i < 3; ++i) {
    ros::TransformStamped ts;
    ts.header = header(1.0 + i, "base_link");
    ts.child_frame_id = "sensor_" + std::to_string(i);
    ts.translation = {0.1 * i, 0.2, 0.3};
    tf.transforms.push_back(ts);
  }
  const auto tf2 = ros::decode_tf_message(ros::encode(tf));
  ASSERT_EQ(tf2.transforms.size(), 3u);
  EXPECT_EQ(tf2.transforms[2].child_frame_id, "sensor_2");
  EXPECT_EQ(tf2.transforms[2].translation, tf.transforms[2].translation);

  ros::HedgePos h;
  h.address = 5;
  h.timestamp_ms = 1765700000123;
  h.x_m = 1.5;
  h.y_m = -0.25;
  h.z_m = 0.3;
  h.flags = 2;
  EXPECT_EQ(ros::encode(h).size(), 34u);  // 1 + 8 + 24 + 1.
  const auto h2 = ros::decode_hedge_pos(ros::encode(h), false);
  EXPECT_EQ(h2.timestamp_ms, h.timestamp_ms);
  EXPECT_FALSE(h2.angle_deg.has_value());
  h.angle_deg = 123.4;
  const auto h3 = ros::decode_hedge_pos(ros::encode(h), true);
  EXPECT_EQ(*h3.angle_deg, 123.4);
  EXPECT_THROW(ros::decode_hedge_pos(ros::encode(h), false), Error);  // Trailing angle.

  // A corrupt transform count cannot make the decoder reserve the impossible.
  std::vector<uint8_t> bad = ros::encode(tf);
  bad[3] = 0x7F;
  EXPECT_THROW(ros::decode_tf_message(bad), Error);
}

TEST(RosMessages, HedgePosDefinitionIsChecked) {
  EXPECT_NO_THROW(ros::check_hedge_pos_definition(ros::hedge_pos_definition(true), true, "/hedge_pos_ang"));
  EXPECT_NO_THROW(ros::check_hedge_pos_definition("# a comment\nuint8 address\nint64 timestamp_ms\n\nfloat64 x_m\n"
                                                  "float64 y_m\nfloat64 z_m  # m\nuint8 flags\n",
                                                  false, "/hedge_pos_a"));
  EXPECT_NO_THROW(ros::check_hedge_pos_definition("", true, "/hedge_pos_ang"));
  const std::string e = error_of<Error>([] {
    ros::check_hedge_pos_definition("uint8 address\nint32 timestamp_ms\n", true, "/hedge_pos_ang");
  });
  EXPECT_NE(e.find("/hedge_pos_ang"), std::string::npos) << e;
  EXPECT_NE(e.find("'int32 timestamp_ms' as field 2"), std::string::npos) << e;
}

}  // namespace fusionmap
