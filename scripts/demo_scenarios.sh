#!/usr/bin/env bash
# Install the Debian packages, build, then run the pipeline step by step on each of the built-in
# paper scenarios (the main job is scripts/demo.sh): simulate the robot and its sensors (with the rendered
# RGB-D camera), fuse IPS + wheels + IMU with the EKF (the paper's method), run RGB-D visual
# odometry with the gyro prior at the camera rate and at the paper computer's 1 Hz (the base
# method), and evaluate everything against ground truth.
# Results go to out/demo/<scenario>/ (datasets, trajectories, eval/ and eval_vo/ reports).
# CAMERA=0 skips the camera and VO (the rendered images take about 1.5 GB and 2 min per scenario;
# the whole demo took 26 min on a 2-core machine, build included).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh --target fusionmap
FM=./build/bin/fusionmap
OUT=out/demo
SEED="${SEED:-1}"
CAMERA="${CAMERA:-1}"
mkdir -p "$OUT"
for s in stationary paper_v015_w039 paper_v015_w078 paper_v030_w039 paper_v030_w078; do
  echo "== $s (seed $SEED)"
  camera=()
  [ "$CAMERA" = 1 ] && [ "$s" != stationary ] && camera=(--camera)
  "$FM" simulate --scenario "$s" --seed "$SEED" --out "$OUT/$s/data" "${camera[@]}"
  "$FM" fuse "$OUT/$s/data" --out "$OUT/$s/fused.tum" --smooth
  extra=--segments
  [ "$s" = stationary ] && extra=--stationary
  "$FM" eval --gt "$OUT/$s/data/groundtruth.txt" --est "$OUT/$s/fused.tum" --est "$OUT/$s/fused.smoothed.tum" \
    --align none $extra --out "$OUT/$s/eval"
  if [ ${#camera[@]} -gt 0 ]; then
    "$FM" vo "$OUT/$s/data" --out "$OUT/$s/vo.tum"
    "$FM" vo "$OUT/$s/data" --out "$OUT/$s/vo_1hz.tum" --max-rate 1
    # VO poses are in its own odom frame: align them (SE(3), as evo -a) before comparing.
    "$FM" eval --gt "$OUT/$s/data/groundtruth.txt" --est "$OUT/$s/vo.tum" --est "$OUT/$s/vo_1hz.tum" \
      --align se3 --out "$OUT/$s/eval_vo"
  fi
done
echo "demo: results in $OUT/<scenario>/eval/ and eval_vo/ (results.json, report.html, plots/)"
