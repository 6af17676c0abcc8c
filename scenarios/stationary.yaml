# The paper's rest test (Sec. III-A, Fig. 2): 60 s without moving.
description: "60 s at rest, for position error and drift at rest"
duration_s: 60
start: [3.0, 2.5, 30.0]
path:
  - wait_s: 60
