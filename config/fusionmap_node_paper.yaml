# fusionmap_node's parameters for the paper's robot (a differential-drive base, a Marvelmind-style
# IPS with one mobile beacon, and a RealSense D435i), in robot_localization's names. Loaded by
# launch/paper_robot.launch. docs/ros_node.md lists every key. Variable order:
#   x y z roll pitch yaw vx vy vz vroll vpitch vyaw ax ay az
# The IPS is an absolute source, so the node runs two estimates (REP-105): odom -> base_link from
# the wheels and the IMU, continuous, and map -> odom from every source, the IPS included, which
# takes the fixes' corrections (docs/ros_node.md, frames).
frequency: 10              # The paper's fused rate, Hz: the mapper's detection rate follows it.
sensor_timeout: 0.5
two_d_mode: false          # The 3D filter; roll and pitch come from the IMU's orientation.
history_length: 0.5        # s: the IPS's fixes arrive up to ~0.2 s after emission.
gravitational_acceleration: 9.80665
map_frame: map
odom_frame: odom
base_link_frame: base_link
world_frame: odom
publish_tf: true
process_noise_covariance: [0.01, 0.01, 0.01, 0.01, 0.01, 0.06, 0.05, 0.05, 0.01, 0.01, 0.01, 0.04, 0.1, 0.1, 0.1]
initial_estimate_covariance: [1.0, 1.0, 1e-3, 1e-3, 1e-3, 1.0, 0.1, 0.1, 1e-3, 1e-3, 1e-3, 0.1, 0.1, 0.1, 0.1]
# Wheel encoders (the base's diff-drive controller): the body velocities vx, vy (the paper's
# encoder measurements; vy is the non-holonomic zero) and vz (a planar base).
odom0: /odom
odom0_config: [false, false, false, false, false, false, true, true, true, false, false, false, false, false, false]
odom0_queue_size: 50
odom0_twist_rejection_threshold: 5.0
# D435i IMU: realsense2_camera's /camera/imu (unite_imu_method: linear_interpolation) through
# imu_filter_madgwick (use_mag: false), which adds roll, pitch and a gyro-integrated yaw. Its frame,
# camera_imu_optical_frame, is placed by realsense2_camera's /tf_static; imu0_T_base_sensor overrides it.
imu0: /imu/data
imu0_config: [false, false, false, true, true, true, false, false, false, false, false, true, true, true, false]
imu0_remove_gravitational_acceleration: true
imu0_queue_size: 400
# Marvelmind IPS (marvelmind_nav's hedge_pos_a; hedge_pos_ang on robots with paired beacons adds
# the heading): x, y of the mobile beacon, with its lever arm on the robot.
ips0: /hedge_pos_a
ips0_config: [true, true, false, false, false, false, false, false, false, false, false, false, false, false, false]
ips0_noise_m: 0.02
ips0_rejection_threshold: 5.0
ips0_T_base_sensor: {xyz: [-0.05, 0.0, 0.32], rpy: [0, 0, 0]}
ips0_queue_size: 50
