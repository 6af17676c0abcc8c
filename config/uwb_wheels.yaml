# fusionmap fusion configuration for a UWB (or any ranging) system and wheel speeds, without an IMU:
# the libRSF "Indoor UWB" recording (tests/data/labyrinth-uwb, `fusionmap import-rsf`) and robots like
# it. The anchors come per row (ips_ranges.csv's long layout, with each range's variance), the wheel
# speeds from the motor controller (wheel_speeds.csv, with their variances). docs/dataset_format.md
# has the steps from a raw recording; config/paper_robot.yaml explains the keys this file leaves at
# their defaults. Every key is optional; an unknown key is an error.
#
# State, in this order everywhere below:   x y yaw vx vy vyaw ax ay bgz slip
# Sensor `config` masks, robot_localization's order:
#   [x, y, z, roll, pitch, yaw, vx, vy, vz, vroll, vpitch, vyaw, ax, ay, az]

frequency: 10             # Output rate, Hz.
two_d_mode: true
estimate_gyro_bias: false # No gyro: its bias state stays frozen at 0.
estimate_wheel_slip: false  # Without a gyro nothing tells slip from a wheelbase error: frozen at 0.
history_length: 1.0
initialize_from_ips: true # x, y from the first window of ranges (ips.start_window_s).
heading_hypotheses: 4     # Nothing measures the heading: 4 filters 90 degrees apart, the ranges pick one.
initial_state: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]

# Q's diagonal per second. Without a gyro the yaw rate follows the wheels alone, so its process noise
# (the sixth value) must allow the robot's real yaw accelerations: spins in place reach 6.6 rad/s
# within a second. wheels.derive_yaw_rate_noise raises it from the wheels' own data when that needs
# more; `fuse` prints the value used.
process_noise_covariance: [1.0e-5, 1.0e-5, 1.0e-4, 0.5, 1.0e-3, 20.0, 1.0, 1.0, 1.0e-9, 1.0e-6]
initial_estimate_covariance: [1.0, 1.0, 0.5, 0.01, 0.01, 0.01, 0.1, 0.1, 1.0e-5, 1.0e-3]

ips:                      # The ranging system: raw distances to anchors, fused one by one.
  enabled: true
  config: [true, true, false, false, false, false, false, false, false, false, false, false, false, false, false]
  mode: ranges
  range_noise_m: 0.1      # Std of one range when its row has no variance (these rows have 0.01 m^2: 0.1 m).
  delay_from_data: true
  start_window_s: 0.5     # The anchors answer in turn, one range per stamp: the first 0.5 s (widened until it
                          # reaches 3 anchors) are multilaterated together for the start.
  rejection_threshold: 5.0   # Mahalanobis gate, sigmas: wide, the mixture below takes the NLOS tail.
  max_consecutive_rejections: 12
  robust_loss: none       # The mixture models the tail; huber or cauchy are the alternative without it.
  robust_scale: 2.0
  mixture:                # Line-of-sight and non-line-of-sight range errors, fitted online (fusion/range_mixture.hpp).
    enabled: true
    window: 400           # The latest 400 range innovations (about 50 s at 8 Hz) are fitted...
    refit_every: 50       # ...every 50 new ones...
    min_samples: 100      # ...once 100 have left the history (about 13 s); until then the start values hold.
    nlos_mean_m: 0.3      # NLOS start values: mean, std and weight. UWB NLOS ranges read long, never short.
    nlos_std_m: 0.3
    nlos_weight: 0.2
  timeout_s: 1.0

wheels:                   # Wheel speeds from the motor controller, with their variances per row.
  enabled: true
  config: [false, false, false, false, false, false, true, true, false, false, false, true, false, false, false]
  input: speeds           # wheel_speeds.csv: vx = (l + r) / 2 and vyaw = (r - l) / wheelbase_m (calibration.yaml).
  vy_noise_mps: 0.01      # Std of the zero lateral speed, m/s.
  derive_yaw_rate_noise: true  # No gyro: raise Q's yaw-rate value to what the wheels' yaw-rate changes need.
  rejection_threshold: 6.0
  max_consecutive_rejections: 0
  timeout_s: 0.5

imu:
  enabled: false          # This robot has none.

health:                   # As in config/paper_robot.yaml.
  max_yaw_rate_radps: 20.0  # The spins reach 6.6 rad/s.
