# A long lawn-mower run over the room for scale tests: four strips, then back along the wall to
# the start, repeated for 12 minutes.
description: "12 min lawn-mower coverage of the room at 0.3 m/s, for scale tests"
duration_s: 720
start: [0.8, 0.8, 0.0]
limits:
  v_max_mps: 0.3
  omega_max_radps: 0.78
  a_max_mps2: 0.4
  alpha_max_radps2: 1.2
path:
  - straight_m: 4.4
  - {arc_deg: 180, radius_m: 0.4}
  - straight_m: 4.4
  - {arc_deg: -180, radius_m: 0.4}
  - straight_m: 4.4
  - {arc_deg: 180, radius_m: 0.4}
  - straight_m: 4.4
  - {arc_deg: 90, radius_m: 0.4}
  - straight_m: 1.6
  - {arc_deg: 90, radius_m: 0.4}
