# paper_v030_w078 on an uncalibrated IPS installation: each wall beacon's distances carry their own
# systematic error of 1-3 % (the vendor's figure for absolute accuracy), on top of the default
# imperfections (2 deg C temperature offset, 1 cm beacon survey error, host delays).
description: "paper_v030_w078 with an uncalibrated IPS: 1-3 % systematic range error per beacon"
duration_s: 60
start: [1.5, 1.2, 0.0]   # x_m, y_m, yaw_deg of base_link in map
start_yaw_spread_deg: 180
limits:
  v_max_mps: 0.30
  omega_max_radps: 0.78
  a_max_mps2: 0.4
  alpha_max_radps2: 1.2
path:
  - wait_s: 1.0
  - straight_m: 2.5
  - arc_deg: 90
  - straight_m: 1.5
  - arc_deg: 90
  - straight_m: 2.5
  - arc_deg: 90
  - straight_m: 1.5
  - arc_deg: 90
sensors:
  ips:
    beacon_scale_error_min: 0.01
    beacon_scale_error_max: 0.03
