# The mapping lap (mapping.yaml) with the IPS out from 12 s to 57 s: wheels and IMU alone carry
# the fused estimate, whose position std grows until the mapping-time experiment's loss criterion
# (std over 0.10 m) fires and its operator intervenes: the stress run of experiment 4
# (docs/experiments.md).
description: "mapping lap with a 45 s IPS outage (12-57 s)"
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
sensors:
  ips:
    outages: [12.0, 57.0]
