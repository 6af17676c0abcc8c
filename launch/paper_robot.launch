<!-- fusionmap_node on the paper's robot: wheel odometry, the D435i IMU (through imu_filter_madgwick)
     and a Marvelmind IPS, fused at 10 Hz into /odometry/filtered and odom -> base_link.
     The topics are arguments; the filter's parameters are in config/fusionmap_node_paper.yaml.
     With this repository on ROS_PACKAGE_PATH (docs/ros_node.md):
       roslaunch launch/paper_robot.launch odom:=/my_base/odom -->
<launch>
  <arg name="odom" default="/odom"/>
  <arg name="imu" default="/imu/data"/>
  <arg name="ips" default="/hedge_pos_a"/>
  <arg name="params" default="$(dirname)/../config/fusionmap_node_paper.yaml"/>
  <node pkg="fusionmap" type="fusionmap_node" name="fusionmap_node" output="screen" clear_params="true">
    <rosparam command="load" file="$(arg params)"/>
    <param name="odom0" value="$(arg odom)"/>
    <param name="imu0" value="$(arg imu)"/>
    <param name="ips0" value="$(arg ips)"/>
  </node>
</launch>
