#!/usr/bin/env bash
# A simulated run of the paper robot as its drivers' bag (sensors-to-bag), fused by fuse-bag with
# the paper node's parameters: both REP-105 trajectories written, the map one near the truth, the
# largest odom step printed. Usage: fuse_bag_rep105.sh FUSIONMAP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

"$bin" simulate --scenario paper_v030_w078 --seed 3 --duration 30 --out sim > sim.log 2>&1 || { cat sim.log; fail "simulate"; }
"$bin" sensors-to-bag sim --out sensors.bag > bag.log 2>&1 || { cat bag.log; fail "sensors-to-bag"; }
grep -q "hedge_pos_a messages" bag.log || { cat bag.log; fail "no message counts"; }
"$bin" bag-info sensors.bag > info.log 2>&1 || fail "bag-info"
for t in /odom /imu/data /hedge_pos_a /tf_static; do grep -q "^  $t " info.log || { cat info.log; fail "no $t in the bag"; }; done

"$bin" fuse-bag sensors.bag --node-params "$src/config/fusionmap_node_paper.yaml" --out out/fused.tum > fuse.log 2>&1
rc=$?
[ "$rc" = 0 ] || { cat fuse.log; fail "fuse-bag exited $rc"; }
grep -q "REP-105: odom -> base_link continuous: largest step" fuse.log || { cat fuse.log; fail "no REP-105 line"; }
grep -q "final map -> odom" fuse.log || fail "no map -> odom"
[ -s out/fused.tum ] && [ -s out/fused_odom.tum ] || fail "the two trajectories were not written"
"$bin" eval --gt sim/groundtruth.txt --est out/fused.tum --est out/fused_odom.tum --align none > eval.log 2>&1 ||
  { cat eval.log; fail "eval"; }
# Columns: estimate matched mean rmse median ...; the map estimate's median error, then the odom one's.
map_median=$(awk '$1 == "fused.tum" { sub("m", "", $5); print $5 }' eval.log)
odom_median=$(awk '$1 == "fused_odom.tum" { sub("m", "", $5); print $5 }' eval.log)
[ -n "$map_median" ] && [ -n "$odom_median" ] || { cat eval.log; fail "no ATE rows"; }
awk -v m="$map_median" 'BEGIN { exit !(m < 0.1) }' || { cat eval.log; fail "map -> base_link median error $map_median m"; }
awk -v m="$map_median" -v o="$odom_median" 'BEGIN { exit !(o > 5 * m) }' ||
  { cat eval.log; fail "odom ($odom_median m) is not the unplaced, drifting frame"; }
echo "ok: map -> base_link median error $map_median m, odom -> base_link $odom_median m (not in the map)"
