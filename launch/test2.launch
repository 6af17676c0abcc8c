<!-- fusionmap_node on robot_localization's test2.bag (a Clearpath Jackal): the parameters of
     config/fusionmap_node_test2.yaml, in robot_localization's names. With this repository on
     ROS_PACKAGE_PATH and the node built (scripts/build.sh):
       roslaunch launch/test2.launch
       rosbag play tests/data/robot_localization/test2.bag (with the topics option: /imu/data and
       /jackal_velocity_controller/odom only, since the bag's own /tf would mix with the node's)
     It publishes /odometry/filtered and odom -> base_link on /tf. -->
<launch>
  <node pkg="fusionmap" type="fusionmap_node" name="fusionmap_node" output="screen" clear_params="true">
    <rosparam command="load" file="$(dirname)/../config/fusionmap_node_test2.yaml"/>
  </node>
</launch>
