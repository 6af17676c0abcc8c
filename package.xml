<?xml version="1.0"?>
<!-- Lets roslaunch find fusionmap_node: put this repository on ROS_PACKAGE_PATH (docs/ros_node.md).
     The build is plain CMake (scripts/build.sh), not catkin. -->
<package format="2">
  <name>fusionmap</name>
  <version>0.1.0</version>
  <description>Indoor 3D mapping with multi-sensor fusion: the EKF of IPS, wheels and IMU as a ROS 1 node.</description>
  <maintainer email="fusionmap@example.org">fusionmap developers</maintainer>
  <license>not yet chosen</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nav_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>topic_tools</depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
