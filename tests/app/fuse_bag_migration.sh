#!/usr/bin/env bash
# `fusionmap fuse-bag --node-params` with a robot_localization user's file as it is: Clearpath's
# Husky localization.yaml on test2.bag, its wheel topic remapped as rosbag play would; every
# problem of a broken file in one run; node-params on robot_localization's own template.
# Usage: fuse_bag_migration.sh FUSIONMAP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
data=$src/tests/data/robot_localization
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

"$bin" fuse-bag "$data/test2.bag" --node-params "$data/husky_localization.yaml" \
  --remap husky_velocity_controller/odom:=/jackal_velocity_controller/odom --out husky.tum > husky.log 2>&1 ||
  { cat husky.log; fail "the Husky file on test2.bag exited $?"; }
grep -q "warning" husky.log && { cat husky.log; fail "a warning for a key the Husky file sets"; }
grep -q "process_noise_covariance not given: robot_localization's default" husky.log || fail "the default Q is not said"
grep -q "accepted   9180" husky.log || { cat husky.log; fail "the remapped wheel topic was not fused"; }
[ "$(wc -l < husky.tum)" -gt 3000 ] || fail "husky.tum has $(wc -l < husky.tum) rows"
# two_d_mode: z stays 0 in every row (TUM: t x y z qx qy qz qw).
awk '{ if ($4 > 1e-6 || $4 < -1e-6) bad++ } END { exit bad > 0 }' husky.tum || fail "z left the plane"

"$bin" fuse-bag "$data/test2.bag" --node-params "$data/husky_localization.yaml" --remap nothing > remap.log 2>&1 &&
  fail "a malformed --remap was accepted"
grep -q "not of the form FROM:=TO" remap.log || { cat remap.log; fail "no reason for the bad --remap"; }

cat > broken.yaml <<'YAML'
frequency: fast
odom0: /odom
odom0_config: [true]
odom0_queue_size: 0
bogus_key: 1
YAML
"$bin" node-params broken.yaml > broken.log 2>&1 && fail "a broken file was accepted"
for key in frequency odom0_config odom0_queue_size bogus_key; do
  grep -q "'$key'" broken.log || { cat broken.log; fail "problem with $key not reported"; }
done
grep -q "4 problems" broken.log || { cat broken.log; fail "the problems are not counted"; }

"$bin" node-params "$data/ekf_template.yaml" > template.log 2>&1 || { cat template.log; fail "the template exited $?"; }
grep -q "use_control: true: the control input is not used" template.log || fail "no use_control warning"
grep -q "pose gate 5, twist gate 1" template.log || { cat template.log; fail "per-part gates not shown"; }
# The template on test2.bag, its example topics remapped to the Jackal's: it runs, and its tight
# gates (0.8 sigma on the IMU) act. Nothing in it observes z, so z drifts, as robot_localization's.
"$bin" fuse-bag "$data/test2.bag" --node-params "$data/ekf_template.yaml" --remap example/odom:=/jackal_velocity_controller/odom \
  --remap example/imu:=/imu/data --out template.tum > template_run.log 2>&1 || { cat template_run.log; fail "the template on test2.bag exited $?"; }
imu_gated=$(awk '$2 == "/imu/data" && $3 == "accepted" { print $6 }' template_run.log | head -1)
[ -n "$imu_gated" ] && [ "$imu_gated" -gt 0 ] || { cat template_run.log; fail "the template's IMU gates did not act"; }
echo "ok: Husky file fused on test2.bag in the plane, broken file's 4 problems at once, template accepted with warnings and run ($imu_gated IMU measurements gated)"
