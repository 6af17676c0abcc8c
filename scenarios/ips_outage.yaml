# The fast paper setting with a scripted 10 s IPS outage (20-30 s): the filter must carry on with
# wheels and IMU and re-converge when the IPS returns.
description: "v=0.3 m/s, omega=0.78 rad/s with a 10 s IPS outage from 20 s to 30 s"
duration_s: 60
start: [1.5, 1.2, 0.0]
limits:
  v_max_mps: 0.3
  omega_max_radps: 0.78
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
    outages: [20.0, 30.0]
