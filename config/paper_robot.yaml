# fusionmap reference fusion configuration: the paper's robot (IPS + wheel encoders + D435i IMU).
# `fusionmap fuse DATASET` uses this file when no --config is given. Every key is optional; an
# unknown key is an error. Names follow robot_localization where the meaning is the same.
#
# State (two_d_mode: true), in this order everywhere below:
#   x y yaw vx vy vyaw ax ay bgz slip
# x, y, yaw: base_link in world_frame (m, rad); vx, vy, vyaw: base_link velocity in base_link
# (m/s, rad/s); ax, ay: base_link acceleration in base_link (m/s^2); bgz: gyro z bias (rad/s);
# slip: wheel slip per rad/s of yaw rate (s/rad): in a turn the encoders read (1 + slip |vyaw|)
# times the true vx and vyaw.
#
# Sensor `config` masks list 15 booleans in robot_localization's order:
#   [x, y, z, roll, pitch, yaw, vx, vy, vz, vroll, vpitch, vyaw, ax, ay, az]

frequency: 10             # Output rate, Hz: the paper's IPS-synchronised 10 Hz. 0 = one output per measurement.
sensor_timeout: 0.5       # With no measurement at all for this long (s), outputs are flagged predict-only.
two_d_mode: true          # Planar state (the paper's). The 3D 15-state filter runs on ROS bag input.
estimate_gyro_bias: true  # Estimate the gyro z bias: the D435i has no magnetometer, so yaw drifts otherwise.
estimate_wheel_slip: true # Estimate slip: wheels slipping in turns make the encoders over-read.
history_length: 1.0       # Late measurements up to this old (s) roll the filter back and are replayed.
max_time_jump: 10.0       # A stamp more than this (s) ahead of the filter is taken as corrupt and refused, unless
                          # 3 in a row confirm the jump (a real gap in the data). .inf disables the check.
initialize_from_ips: true # Take the initial x, y from the first valid IPS fix (lever arm removed).
heading_hypotheses: 4     # The start heading is unknown (no magnetometer): start 4 filters 90 degrees apart
                          # from initial_state's yaw and keep the one the IPS fixes agree with; 1 = off.
initial_state: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]   # State order above; x, y replaced when initialize_from_ips.

# Diagonal of the process noise Q, applied as Q * dt (robot_localization's convention), state order.
process_noise_covariance: [1.0e-5, 1.0e-5, 1.0e-7, 0.05, 1.0e-4, 0.5, 1.0, 1.0, 1.0e-9, 1.0e-6]
# Diagonal of the initial covariance P0, state order.
initial_estimate_covariance: [1.0, 1.0, 0.5, 0.01, 0.01, 0.01, 0.1, 0.1, 1.0e-5, 1.0e-3]

map_frame: map
odom_frame: odom
base_link_frame: base_link
world_frame: map          # The IPS is an absolute source, so the filter runs in map.

ips:                      # Ultrasonic IPS (robot_localization: pose0).
  enabled: true
  config: [true, true, false, false, false, false, false, false, false, false, false, false, false, false, false]
  mode: position          # position: fuse the (x, y) fix; ranges: fuse raw beacon distances (tight coupling).
  noise_m: 0.02           # Std of each fix coordinate, m.
  range_noise_m: 0.015    # Std of each raw distance, m (mode: ranges).
  delay_from_data: true   # Latency from the fix's time-since-emission field.
  delay_s: 0.0            # Fixed latency (s) when delay_from_data is false.
  host_delay_s: 0.0       # Added to either: the host-side delay the device cannot report (s); see docs/fusion.md.
  start_window_s: 0.5     # Mode ranges with no 3 ranges at one stamp (anchors ranged in turn): the ranges of this
                          # long a window (s, widened until they reach 3 anchors) are multilaterated for the start.
  rejection_threshold: 4.0   # Mahalanobis gate, sigmas (.inf = off).
  robust_loss: none       # Error model inside the gate: none (Gaussian), huber or cauchy. Any sensor entry takes
  robust_scale: 2.0       # it: beyond robust_scale sigmas a measurement counts for less (its R is inflated by
                          # the M-estimator's 1/weight). For ranges with a non-line-of-sight tail; docs/fusion.md.
  mixture:                # mode ranges: LOS/NLOS range error mixture fitted online by EM; each range is
    enabled: false        # corrected with the component that explains it best (docs/fusion.md).
    window: 400           # Innovations in the fit (the latest).
    refit_every: 50       # Refit after this many new ones...
    min_samples: 100      # ...once this many have left the history; until the first fit, all are LOS.
    nlos_mean_m: 0.3      # The NLOS component's start mean, std and weight (the LOS one starts at
    nlos_std_m: 0.3       # mean 0, std range_noise_m).
    nlos_weight: 0.2
  online_scale:           # mode ranges: the range scale (the speed of sound's error, 0.17 %/deg C) estimated
    enabled: false        # online on top of calibration.yaml's ips.range_scale, so that it follows the air
                          # through a day; each range is divided by it (fusion/range_scale.hpp, docs/fusion.md).
    window: 2000          # Ranges in the fit, the latest (about 40 s of 4 beacons at 12 Hz).
    refit_every: 100      # Refit after this many new ones...
    min_samples: 400      # ...once this many have left the history; until then the scale is 1.
    prior_std: 0.01       # Std of the prior about 1 (relative to ips.range_scale).
    cut_sigmas: 5.0       # Ranges further off than this many sigmas (multipath) stay out of the fit.
  max_consecutive_rejections: 12  # After 12 gated fixes in a row (about 1 s), apply the next without the gate,
                                  # so a filter that drifted away cannot lock out the IPS for good (0 = never).
  timeout_s: 0.5          # No fix for this long (s) flags the IPS as timed out.
  # T_base_sensor: {xyz: [x, y, z], rpy: [roll, pitch, yaw]}   # Optional, m and rad, R = Rz Ry Rx (URDF's
  #                         convention). Any sensor entry takes it and it overrides calibration.yaml: here its
  #                         xyz is the mobile beacon's lever arm (p_hedge_in_base). `fuse` prints which applied.

ips_heading:              # Paired mobile beacons' heading (ips_heading.csv), fused as yaw. Used only when the
                          # dataset has the file (the paper's robot has one hedgehog, so it has none).
  enabled: true
  config: [false, false, false, false, false, true, false, false, false, false, false, false, false, false, false]
  noise_rad: 0.05         # Std of one heading, rad: about sqrt(2) x each hedgehog's own error / baseline.
  rejection_threshold: 4.0   # Mahalanobis gate, sigmas: a hedgehog with multipath swings the heading.
  max_consecutive_rejections: 12  # As for the IPS: a filter whose yaw drifted away is re-acquired.
  timeout_s: 0.5          # Once headings have arrived, none for this long flags them as timed out.
  # T_base_sensor: {...}  # Optional: its yaw is the pair's axis in base_link (paired_axis_yaw_in_base_rad).
                          # Latency: the fixes' settings above (delay_from_data, delay_s, host_delay_s).

wheels:                   # Wheel encoders, ticks converted to body twist (robot_localization: twist0).
  enabled: true
  config: [false, false, false, false, false, false, true, true, false, false, false, false, false, false, false]
  input: ticks            # ticks: wheels.csv with the noise values below; speeds: wheel_speeds.csv (left and
                          # right speeds, their variances per row); twist: body_twist.csv (vx vy vyaw with
                          # variances per row). docs/dataset_format.md has the layouts.
  vx_noise_mps: 0.01      # Std of the forward speed, m/s (ticks).
  vy_noise_mps: 0.005     # Std of the non-holonomic zero lateral speed, m/s (ticks and speeds).
  vyaw_noise_radps: 0.05  # Std of the encoder yaw rate, rad/s (ticks; fused only when vyaw is set in config).
  dejitter_stamps: true   # Recover the encoders' sampling instants from the host's arrival stamps before
                          # differencing ticks (arrival jitter of a few ms is 10 % speed noise at 50 Hz).
  speeds_stamp: instant   # input speeds: instant = a row's speeds at its stamp; end_of_interval = their mean
                          # over the interval since the previous row (fused at its midpoint).
  derive_yaw_rate_noise: true  # With vyaw fused and no gyro: raise process_noise_covariance's vyaw value to what
                          # the wheels' own yaw-rate changes need (docs/fusion.md). No effect with a gyro.
  rejection_threshold: 6.0
  max_consecutive_rejections: 0
  timeout_s: 0.2

imu:                      # D435i IMU, rotated from its optical frame into base_link (robot_localization: imu0).
  enabled: true
  config: [false, false, false, false, false, false, false, false, false, false, false, true, true, true, false]
  gyro_noise_radps: 0.01  # Std of one gyro sample, rad/s.
  accel_noise_mps2: 0.1   # Std of one accelerometer sample, m/s^2 (also covers what the model leaves out).
  remove_gravitational_acceleration: true
  calibrate_at_rest_s: 1.0   # Remove gyro/accel biases averaged over this first rest period (s); 0 = off.
  angular_acceleration_window_s: 0.0  # The accelerometer at lever arm r also reads alpha x r, which the
                          # model does not predict. > 0: alpha (yaw acceleration) is the slope of the
                          # gyro's yaw rates over this last window (s), and alpha x r is taken off
                          # (0.05 measured); 0 = off, the default (docs/fusion.md says why).
  rejection_threshold: 8.0
  max_consecutive_rejections: 0
  timeout_s: 0.1
  # T_base_sensor: {...}  # Optional: the IMU's optical frame in base_link (T_base_imu); for the D435i's axes
  #                         (x right, y down, z forward) the rotation is rpy [-1.5708, 0, -1.5708].

health:                   # Checked after every measurement, so that the filter never fails silently (docs/fusion.md).
  enabled: true
  window: 40              # Absolute measurements (IPS fixes or ranges) in the window of the two checks below.
  max_gated_fraction: 0.5 # Lost: more than this share of the window gated (even with accepted ones between).
  max_mean_nis: 10.0      # Inconsistent: the accepted ones' mean NIS per degree of freedom above this (1 = R fits).
  max_position_std_m: 3.0 # Position std above this, m (checked only when an absolute sensor is fused).
  max_speed_mps: 5.0      # Planar speed above this, m/s: a divergence, not a robot.
  max_yaw_rate_radps: 20.0  # Yaw rate above this, rad/s.
  reset: true             # On a failure, re-localise from the next absolute measurements (a counted reset).
  max_resets: 10          # At most this many resets in a run. `fuse` exits 3 when any output was unhealthy
                          # (--keep-going: 0); the diagnostics CSV's `healthy` column marks the rows.

visual_odometry:          # Optional relative pose source, e.g. `fusionmap vo` output (robot_localization: odom1).
  enabled: false          # `fusionmap fuse --vo FILE` enables it; or put vo.tum in the dataset.
  file: vo.tum            # base_link poses (TUM) in the VO's own frame, inside the dataset directory.
  differential: true      # Fuse consecutive poses as the body twist between them (robot_localization's `differential`).
  config: [false, false, false, false, false, false, true, true, false, false, false, true, false, false, false]
  position_noise_m: 0.02  # Std of x, y when differential is false, m.
  yaw_noise_rad: 0.02     # Std of yaw when differential is false, rad.
  linear_noise_mps: 0.02  # Std of the differential vx, vy, m/s.
  angular_noise_radps: 0.02  # Std of the differential vyaw, rad/s.
  rejection_threshold: 6.0
  max_consecutive_rejections: 0
  timeout_s: 2.0
