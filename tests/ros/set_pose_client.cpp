// Calls fusionmap_node's set_pose service as a robot_localization client would: the type
// robot_localization/SetPose (src/ros/set_pose_srv.h). Prints the MD5 text genmsg hashes for the
// request, so that the test script can check the declared MD5 sum against it.
//   set_pose_client SERVICE FRAME X Y YAW     (exit 0: the node accepted the pose)
//   set_pose_client --md5                    (prints "<md5text>\n<declared md5>")
#include <ros/ros.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ros/set_pose_srv.h"

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--md5") {
    std::printf("%s pose\n%s\n", ros::message_traits::MD5Sum<geometry_msgs::PoseWithCovarianceStamped>::value(),
                ros::service_traits::MD5Sum<robot_localization::SetPose>::value());
    return 0;
  }
  if (argc != 6) {
    std::fprintf(stderr, "usage: set_pose_client SERVICE FRAME X Y YAW | --md5\n");
    return 2;
  }
  ros::init(argc, argv, "set_pose_client", ros::init_options::AnonymousName);
  ros::NodeHandle nh;
  ros::ServiceClient c = nh.serviceClient<robot_localization::SetPose>(argv[1]);
  if (!c.waitForExistence(ros::Duration(10.0))) {
    std::fprintf(stderr, "set_pose_client: no service %s\n", argv[1]);
    return 1;
  }
  robot_localization::SetPose srv;
  auto& p = srv.request.pose;
  p.header.frame_id = argv[2];
  p.pose.pose.position.x = std::atof(argv[3]);
  p.pose.pose.position.y = std::atof(argv[4]);
  const double yaw = std::atof(argv[5]);
  p.pose.pose.orientation.z = std::sin(yaw / 2);
  p.pose.pose.orientation.w = std::cos(yaw / 2);
  for (int i = 0; i < 6; ++i) p.pose.covariance[7 * i] = 1e-4;
  if (!c.call(srv)) {
    std::fprintf(stderr, "set_pose_client: the call failed or was refused\n");
    return 1;
  }
  std::printf("set_pose_client: %s accepted (%s, %.3f, %.3f, yaw %.3f)\n", argv[1], argv[2], std::atof(argv[3]),
              std::atof(argv[4]), yaw);
  return 0;
}
