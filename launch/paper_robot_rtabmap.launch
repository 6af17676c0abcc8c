<!-- The paper's proposed method on a real robot with the real RTAB-Map: fusionmap_node's fused
     odometry (launch/paper_robot.launch) drives rtabmap_ros, whose detection rate and short-term
     memory follow the fused rate (config/rtabmap_paper_robot.yaml, written by
       fusionmap rtabmap-params (config option: config/paper_robot.yaml) (out option: that file)
     and checked by the test LaunchFiles). rtabmap_ros is not a Debian package: install it from
     ROS (Noetic) yourself. Its node is rtabmap_ros/rtabmap up to 0.20 and rtabmap_slam/rtabmap from
     0.21: set the rtabmap_pkg argument to match. The D435i topics are realsense2_camera's with
     align_depth true. docs/rtabmap.md says why the odometry comes from the topic, not TF. -->
<launch>
  <arg name="rtabmap_pkg" default="rtabmap_ros"/>
  <arg name="rgb" default="/camera/color/image_raw"/>
  <arg name="depth" default="/camera/aligned_depth_to_color/image_raw"/>
  <arg name="camera_info" default="/camera/color/camera_info"/>
  <arg name="odom" default="/odom"/>
  <arg name="imu" default="/imu/data"/>
  <arg name="ips" default="/hedge_pos_a"/>

  <include file="$(dirname)/paper_robot.launch">
    <arg name="odom" value="$(arg odom)"/>
    <arg name="imu" value="$(arg imu)"/>
    <arg name="ips" value="$(arg ips)"/>
  </include>

  <node pkg="$(arg rtabmap_pkg)" type="rtabmap" name="rtabmap" output="screen" args="--delete_db_on_start">
    <rosparam command="load" file="$(dirname)/../config/rtabmap_paper_robot.yaml"/>
    <!-- The links' covariance is each odometry message's twist covariance. -->
    <remap from="odom" to="/odometry/filtered"/>
    <remap from="rgb/image" to="$(arg rgb)"/>
    <remap from="depth/image" to="$(arg depth)"/>
    <remap from="rgb/camera_info" to="$(arg camera_info)"/>
  </node>
</launch>
