# fusionmap_node with the planar engine: the filter of `fusionmap fuse` (the paper's: gyro bias,
# wheel slip, IPS latency, heading hypotheses) on the paper robot's live topics. Load it with
#   rosparam load config/fusionmap_node_planar.yaml /fusionmap_node
# The node's estimate at each output time is `fusionmap fuse --sorted`'s on the same data,
# published output_lag seconds later (docs/ros_node.md, "The planar engine").
engine: planar                 # planar: this file's keys; absent or robot_localization: robot_localization's keys.
# The YAML `fusionmap fuse --config` reads, and the robot's calibration.yaml (mountings of the
# IPS and the IMU, the beacons): absolute paths, or relative to the node's working directory.
fusion_config: config/paper_robot.yaml
calibration: calibration.yaml
# Topics (relative names resolve in the node's namespace, as roscpp does).
wheels_topic: /odom            # nav_msgs/Odometry (or geometry_msgs/TwistWithCovarianceStamped): the twist in base_link, its covariance as the wheels' noise (0 entries: the fusion config's).
gyro_topic: /camera/gyro/sample    # realsense2_camera without unite_imu_method: sensor_msgs/Imu, gyro only...
accel_topic: /camera/accel/sample  # ...and accelerometer only. Or imu_topic: one sensor_msgs/Imu with both.
ips_topic: /hedge_pos_a        # marvelmind_nav/hedge_pos_a (hedge_pos_ang: with the paired-beacon heading).
ips_address: -1                # Only this mobile beacon's fixes (-1: any).
ips_stamp: receipt             # receipt: a fix is for its receipt less ips.delay_s + ips.host_delay_s (hedge_pos has no latency field);
                               # device: timestamp_ms is the fix's time on this clock (Marvelmind real-time timestamps, clocks synchronised).
output_lag: 0.3                # s a measurement waits for earlier-stamped ones (the IPS's latency and more); at most the fusion config's history_length.
map_frame: map                 # With the IPS: map -> odom from the estimate of every sensor...
odom_frame: odom               # ...and odom -> base_link from the one without the IPS (REP-105).
base_link_frame: base_link
publish_tf: true
publish_map_tf: true           # With publish_tf, map -> odom too; false when fusionmap_mapper_node publishes it (its loop closures correct it).
reset_on_time_jump: true       # The clock going back (a bag played again, a simulation reset) restarts both estimates.
queue_size: 200                # Subscriber queue per topic.
