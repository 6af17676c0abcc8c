#!/usr/bin/env bash
# One command: install the Debian packages, build, then run the main job on the built-in simulated
# room: simulate the paper's scenarios, fuse IPS + wheels + IMU, and evaluate against ground truth.
# Results go to out/demo/ (datasets, fused trajectories, results.json per scenario).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh --target fusionmap
FM=./build/bin/fusionmap
OUT=out/demo
SEED="${SEED:-1}"
mkdir -p "$OUT"
for s in stationary paper_v015_w039 paper_v015_w078 paper_v030_w039 paper_v030_w078; do
  echo "== $s (seed $SEED)"
  "$FM" simulate --scenario "$s" --seed "$SEED" --out "$OUT/$s/data"
  "$FM" fuse "$OUT/$s/data" --out "$OUT/$s/fused.tum" --smooth
  extra=--segments
  [ "$s" = stationary ] && extra=--stationary
  "$FM" eval --gt "$OUT/$s/data/groundtruth.txt" --est "$OUT/$s/fused.tum" --est "$OUT/$s/fused.smoothed.tum" \
    --align none $extra --out "$OUT/$s/eval"
done
echo "demo: results in $OUT/<scenario>/eval/ (results.json, report.html, plots/)"
