# The paper's map-density test (Sec. III-C): rotate in place at 0.2 rad/s.
description: "rotate in place at 0.2 rad/s, for map density"
duration_s: 30
start: [3.0, 2.5, 0.0]
limits:
  omega_max_radps: 0.2
  alpha_max_radps2: 0.5
path:
  - wait_s: 2.0
  - turn_deg: 3600
