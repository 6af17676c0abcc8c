<!-- fusionmap_node with the planar engine (the filter of `fusionmap fuse`, docs/ros_node.md) on
     the paper's robot: wheel odometry, the D435i's gyro and accelerometer as realsense2_camera
     publishes them without unite_imu_method, and a Marvelmind IPS. Publishes odom -> base_link
     and map -> odom (REP-105). The robot's calibration.yaml is required:
       roslaunch launch/paper_robot_planar.launch calibration:=$HOME/robot/calibration.yaml -->
<launch>
  <arg name="calibration"/>
  <arg name="fusion_config" default="$(dirname)/../config/paper_robot.yaml"/>
  <arg name="odom" default="/odom"/>
  <arg name="gyro" default="/camera/gyro/sample"/>
  <arg name="accel" default="/camera/accel/sample"/>
  <arg name="ips" default="/hedge_pos_a"/>
  <arg name="params" default="$(dirname)/../config/fusionmap_node_planar.yaml"/>
  <node pkg="fusionmap" type="fusionmap_node" name="fusionmap_node" output="screen" clear_params="true">
    <rosparam command="load" file="$(arg params)"/>
    <param name="fusion_config" value="$(arg fusion_config)"/>
    <param name="calibration" value="$(arg calibration)"/>
    <param name="wheels_topic" value="$(arg odom)"/>
    <param name="gyro_topic" value="$(arg gyro)"/>
    <param name="accel_topic" value="$(arg accel)"/>
    <param name="ips_topic" value="$(arg ips)"/>
  </node>
</launch>
