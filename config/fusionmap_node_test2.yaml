# fusionmap_node's parameters for robot_localization's test2.bag (a Clearpath Jackal, 61 s), in
# robot_localization's names: the same filter as config/robot_localization_test2.yaml, which
# `fusionmap fuse-bag` reads. Load it into the node's private namespace, as launch/test2.launch
# does:  <rosparam command="load" file="$(find ...)/config/fusionmap_node_test2.yaml"/>
# docs/ros_node.md lists every key. Variable order (robot_localization's):
#   x y z roll pitch yaw vx vy vz vroll vpitch vyaw ax ay az
frequency: 50              # Publishing rate of /odometry/filtered and the TF, Hz.
sensor_timeout: 0.1        # s (read; not used to gate).
two_d_mode: false          # The 3D 15-state filter (true: held in the plane, as robot_localization).
history_length: 0.5        # Late-arrival window, s: later messages roll the filter back and replay.
gravitational_acceleration: 9.80665
map_frame: map
odom_frame: odom           # The published pose's frame (REP-105); world_frame must equal it.
base_link_frame: base_link
world_frame: odom
publish_tf: true           # Broadcast odom -> base_link.
# 15 diagonal values (or the full 15 x 15 matrix, row-major).
process_noise_covariance: [0.03, 0.03, 0.4, 0.03, 0.03, 0.06, 0.025, 0.025, 0.05, 0.002, 0.002, 0.004, 0.01, 0.01, 0.01]
initial_estimate_covariance: [1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9]
odom0: /jackal_velocity_controller/odom
odom0_config: [false, false, false, false, false, false, true, true, true, false, false, true, false, false, false]
odom0_queue_size: 200      # Large: `rosbag play` sends bursts.
imu0: /imu/data
imu0_config: [false, false, false, true, true, true, false, false, false, true, true, true, true, true, true]
imu0_remove_gravitational_acceleration: true
imu0_queue_size: 200
