# The paper's mapping-time test (Sec. III-C, Fig. 5): one lap of the room close to its walls at
# the fast setting, so that the forward camera faces each wall in turn and sweeps the corners on
# the arcs. The straights are split in 1.5 m moves: every segment is a rest-to-rest move, and the
# mapping-time experiment's operator stops the robot at the end of the move in which odometry
# was lost (docs/experiments.md).
description: "mapping lap of the room near its walls at v=0.3 m/s, omega=0.78 rad/s (48 s)"
duration_s: 50
start: [1.0, 1.0, 0.0]
start_yaw_spread_deg: 180
limits:
  v_max_mps: 0.30
  omega_max_radps: 0.78
  a_max_mps2: 0.4
  alpha_max_radps2: 1.2
path:
  - straight_m: 1.5
  - straight_m: 1.5
  - arc_deg: 90
  - straight_m: 1.3
  - arc_deg: 90
  - straight_m: 1.5
  - straight_m: 1.5
  - arc_deg: 90
  - straight_m: 1.3
  - arc_deg: 90
