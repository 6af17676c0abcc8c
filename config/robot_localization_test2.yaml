# robot_localization's own integration test on its test2.bag (a Clearpath Jackal, 61 s), as
# tests/data/robot_localization/README.md states it. Used by `fusionmap fuse-bag` and by the
# test tests/fusion/test_rl_bag.cpp. Variable order everywhere (robot_localization's):
#   x y z roll pitch yaw vx vy vz vroll vpitch vyaw ax ay az
two_d_mode: false         # The 3D 15-state filter.
frequency: 50             # Output rate, Hz.
sensor_timeout: 0.1       # s.
history_length: 0.5       # Late-arrival window, s.
max_time_jump: 10.0       # A stamp this far (s) ahead of the filter is refused as corrupt unless 3 in a row confirm it.
gravitational_acceleration: 9.80665
base_link_frame: base_link   # The robot's body frame, as the bag's frame ids and /tf_static name it.
world_frame: odom            # The frame the state is in; range anchors are looked up in /tf_static from it.
# Diagonal of Q, applied as Q * dt.
process_noise_covariance: [0.03, 0.03, 0.4, 0.03, 0.03, 0.06, 0.025, 0.025, 0.05, 0.002, 0.002, 0.004, 0.01, 0.01, 0.01]
initial_estimate_covariance: [1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9]
initial_state: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
odometry:                 # robot_localization: odom0
  - topic: /jackal_velocity_controller/odom
    # Fuse the body-frame twist vx, vy, vz, vyaw.
    config: [false, false, false, false, false, false, true, true, true, false, false, true, false, false, false]
imu:                      # robot_localization: imu0
  - topic: /imu/data
    # Fuse roll, pitch, yaw, their rates and the linear accelerations.
    config: [false, false, false, true, true, true, false, false, false, true, true, true, true, true, true]
    remove_gravitational_acceleration: true
    # Optional for any source: T_base_sensor: {xyz: [x, y, z], rpy: [roll, pitch, yaw]} (m, rad, R = Rz Ry Rx).
    # Without it the messages' frame (the IMU's frame_id, the odometry's child_frame_id) is looked up in the
    # bag's /tf_static (and static /tf), then in `--calibration`'s imu.T_base_imu, else taken as base_link.
    # test2.bag's IMU is in base_link already. fuse-bag prints which source applied.
# Other sources take the same keys (topic, config, rejection_threshold, T_base_sensor), one list per message type:
# pose:     geometry_msgs/PoseWithCovarianceStamped (robot_localization: pose0); config picks x y z roll pitch yaw.
# twist:    geometry_msgs/TwistWithCovarianceStamped (twist0); config picks vx vy vz vroll vpitch vyaw.
# ips:      marvelmind_nav/hedge_pos_a or hedge_pos_ang, the mobile beacon's position (x, y) with its lever arm
#           (T_base_sensor's xyz) and, for hedge_pos_ang, the paired beacons' heading (yaw, minus T_base_sensor's
#           yaw). These messages carry no covariance: noise_m (default 0.02) and heading_noise_rad (0.05) set it.
#           Stamped with the bag's record time (timestamp_ms is the device's clock); flagged-invalid fixes skipped.
# range:    sensor_msgs/Range, a distance from the sensor (T_base_sensor's xyz) to the anchor named by the message's
#           frame_id: from `anchors: [{frame: anchor0, p_in_world: [x, y, z]}, ...]`, else /tf_static from
#           world_frame. noise_m is the distance's std; readings outside [min_range, max_range] are skipped.
