# The paper's speed setting v = 0.15 m/s, omega = 0.39 rad/s (Sec. III-B), on a closed
# rounded-rectangle path in the room. Arcs use radius v/omega, so both limits are reached together.
description: "paper speed setting v=0.15 m/s, omega=0.39 rad/s, closed path with four turns"
duration_s: 60
start: [1.5, 1.2, 0.0]   # x_m, y_m, yaw_deg of base_link in map
# The heading at start is unknown to the filter: each seed starts the robot up to 180 degrees off
# the path's heading; after a 1 s rest it turns in place onto it.
start_yaw_spread_deg: 180
limits:
  v_max_mps: 0.15
  omega_max_radps: 0.39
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
