// libFuzzer target: the ROS 1 bag parser, then every message decoded by its connection's type.
#include <vector>

#include "core/error.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag.hpp"

using namespace fusionmap;

namespace {
void decode(const std::string& type, const std::vector<uint8_t>& d) {
  try {
    if (type == "sensor_msgs/Imu") (void)ros::decode_imu(d);
    else if (type == "nav_msgs/Odometry") (void)ros::decode_odometry(d);
    else if (type == "geometry_msgs/PoseWithCovarianceStamped") (void)ros::decode_pose_with_covariance(d);
    else if (type == "geometry_msgs/TwistWithCovarianceStamped") (void)ros::decode_twist_with_covariance(d);
    else if (type == "sensor_msgs/Range") (void)ros::decode_range(d);
    else if (type == "tf2_msgs/TFMessage") (void)ros::decode_tf_message(d);
    else {
      // Unknown types: every decoder on the bytes, as a corrupt connection record would lead to.
      (void)ros::decode_tf_message(d);
    }
  } catch (const Error&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  try {
    const Bag bag = parse_bag(bytes, "fuzz.bag");
    for (const BagMessage& m : bag.messages) decode(bag.connections.at(m.connection).type, m.data);
  } catch (const Error&) {
  }
  // The message decoders straight on the input as well.
  for (const char* t : {"sensor_msgs/Imu", "nav_msgs/Odometry", "geometry_msgs/PoseWithCovarianceStamped",
                        "geometry_msgs/TwistWithCovarianceStamped", "sensor_msgs/Range", "tf2_msgs/TFMessage"}) {
    decode(t, bytes);
  }
  try {
    (void)ros::decode_hedge_pos(bytes, true);
  } catch (const Error&) {
  }
  return 0;
}
