<!-- The paper's robot mapping live: fusionmap_node's planar engine (wheels, the D435i's gyro and
     accelerometer, the Marvelmind IPS) publishes odom -> base_link and its global estimate on
     odometry/filtered_map; fusionmap_mapper_node takes that estimate and realsense2_camera's
     colour and aligned depth, builds the graph, and publishes map -> odom (corrected at each loop
     closure), /map, mapper/cloud and mapper/path, writing map.db as it goes. REP-105: odom stays
     continuous, map -> odom has one publisher (the mapper). Start realsense2_camera with
     align_depth:=true.
       roslaunch launch/paper_robot_mapping.launch calibration:=$HOME/robot/calibration.yaml database:=$HOME/maps/room.db -->
<launch>
  <arg name="calibration"/>
  <arg name="database" default="map.db"/>
  <arg name="fusion_config" default="$(dirname)/../config/paper_robot.yaml"/>
  <arg name="mapper_config" default=""/>
  <arg name="odom" default="/odom"/>
  <arg name="gyro" default="/camera/gyro/sample"/>
  <arg name="accel" default="/camera/accel/sample"/>
  <arg name="ips" default="/hedge_pos_a"/>
  <node pkg="fusionmap" type="fusionmap_node" name="fusionmap_node" output="screen" clear_params="true">
    <rosparam command="load" file="$(dirname)/../config/fusionmap_node_planar.yaml"/>
    <param name="fusion_config" value="$(arg fusion_config)"/>
    <param name="calibration" value="$(arg calibration)"/>
    <param name="wheels_topic" value="$(arg odom)"/>
    <param name="gyro_topic" value="$(arg gyro)"/>
    <param name="accel_topic" value="$(arg accel)"/>
    <param name="ips_topic" value="$(arg ips)"/>
    <param name="publish_map_tf" value="false"/>
  </node>
  <node pkg="fusionmap" type="fusionmap_mapper_node" name="fusionmap_mapper_node" output="screen" clear_params="true">
    <rosparam command="load" file="$(dirname)/../config/fusionmap_mapper_node.yaml"/>
    <param name="calibration" value="$(arg calibration)"/>
    <param name="database" value="$(arg database)"/>
    <param name="mapper_config" value="$(arg mapper_config)"/>
    <param name="rgb_topic" value="/camera/color/image_raw"/>
    <param name="depth_topic" value="/camera/aligned_depth_to_color/image_raw"/>
    <param name="camera_info_topic" value="/camera/color/camera_info"/>
    <param name="odom_topic" value="/odometry/filtered_map"/>
  </node>
</launch>
