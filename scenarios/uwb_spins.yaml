# A small robot like the one of the libRSF "Indoor UWB" recording (tests/data/labyrinth-uwb):
# 4 anchors at the corners of a 2.4 m arena, ranged round-robin (one range per emission, about
# 8 Hz), ranges biased by +0.12 m with a non-line-of-sight tail, fast spins in place, no IMU in
# the fusion config that goes with it (config/uwb_wheels.yaml). For the robust range model.
description: "UWB round-robin ranges with NLOS tail and bias, fast spins, small arena"
duration_s: 60
start: [0.6, 0.6, 0.0]
limits:
  v_max_mps: 0.4
  omega_max_radps: 6.6
  a_max_mps2: 1.0
  alpha_max_radps2: 20.0
path:                     # A 1.2 m square, with a spin of 1 to 1.25 turns at each corner.
  - wait_s: 1.5
  - straight_m: 1.2
  - turn_deg: 450
  - straight_m: 1.2
  - turn_deg: -270
  - straight_m: 1.2
  - turn_deg: 450
  - straight_m: 1.2
  - turn_deg: -270
world:
  room_size_m: [2.4, 2.4, 2.5]
  furniture: []           # An open arena.
  beacons:
    - {address: 105, p_in_map: [-0.02, -0.01, 0.2]}
    - {address: 107, p_in_map: [-0.02, 2.365, 0.2]}
    - {address: 108, p_in_map: [2.385, 2.36, 0.2]}
    - {address: 109, p_in_map: [2.385, -0.005, 0.2]}
robot: {p_hedge_in_base: [0, 0, 0.2], wheelbase_m: 0.16}
sensors:
  ips:
    rate_hz: 7.8
    round_robin: true
    range_noise_m: 0.04
    range_bias_m: 0.12
    nlos_prob: 0.15
    nlos_excess_mean_m: 0.2
    temperature_offset_c: 0.0
    outlier_prob: 0.0
    beacon_miss_prob: 0.02
  wheels:                 # A calibrated small robot: in the real recording the wheels alone dead-reckon
    wheelbase_scale: 1.01 # its 30 s to 0.165 m mean error, so neither the wheelbase nor the slip in the
    slip_per_radps: 0.003 # spins can be off by the paper robot's 3 % and 2 %/(rad/s).
