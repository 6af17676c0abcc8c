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
