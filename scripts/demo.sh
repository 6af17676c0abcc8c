#!/usr/bin/env bash
# The main job: install the Debian packages, build, then run the paper's experiments on the
# built-in simulated robot and room (`fusionmap experiment paper`): base (visual odometry at
# 1 Hz) beside proposed (EKF of IPS + wheels + IMU at 10 Hz), over 5 seeds, with the paper's
# figures beside ours. Writes out/paper/report.html, results.json and results.md, and prints the
# table. SEEDS=N changes the seed count; QUICK=1 runs 1 seed with short runs (about 2 minutes; the full run about 11).
# scripts/demo_scenarios.sh runs the pipeline step by step instead (simulate, fuse, vo, eval).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh --target fusionmap
OUT=out/paper
args=(--seeds "${SEEDS:-5}")
[ "${QUICK:-0}" = 1 ] && args+=(--quick)
./build/bin/fusionmap experiment paper "${args[@]}" --out "$OUT"
cat "$OUT/results.md"
echo "demo: the report is $OUT/report.html (results.json has every figure and the command that reproduces it)"
