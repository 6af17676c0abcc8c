#!/usr/bin/env bash
# `fusionmap calibrate-ips` as a user runs it: a recording with the air 2 deg C warmer than at
# installation (every range 0.34 % long) and a 1 cm beacon survey. The written calibration.yaml
# has the scale and the refined beacons, and fusing with it in ranges mode beats the uncalibrated
# ranges. Bad options are refused by name. Usage: calibrate_ips.sh FUSIONMAP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

"$bin" simulate --scenario paper_v030_w078 --seed 2 --out sim > sim.log 2>&1 || fail "simulate"
sed 's/^  mode: position /  mode: ranges   /' "$src/config/paper_robot.yaml" > ranges.yaml
grep -q '^  mode: ranges' ranges.yaml || fail "could not switch the reference config to ranges mode"
"$bin" calibrate-ips sim --out cal.yaml > cal.log 2>&1 || { cat cal.log; fail "calibrate-ips exited $?"; }
grep -q "round 2, pass 5" cal.log || { cat cal.log; fail "the default is not 2 rounds of 4 + 1 passes"; }
grep -q "beacons refined (round 2)" cal.log || fail "no beacon refinement in round 2"
scale=$(grep -E '^ *range_scale:' cal.yaml | head -1 | awk '{print $2}')
[ -n "$scale" ] || { cat cal.yaml; fail "cal.yaml has no range_scale"; }
awk -v s="$scale" 'BEGIN { exit !(s > 1.0024 && s < 1.0044) }' || fail "range scale $scale is not within 0.001 of 1.0034"

cp -r sim calibrated && cp cal.yaml calibrated/calibration.yaml
ate() { "$bin" eval --gt sim/groundtruth.txt --est "$1" --align none 2>&1 | awk '$1 ~ /\.tum$/ {sub("m", "", $3); print $3}'; }
"$bin" fuse sim --config ranges.yaml --out raw/fused.tum > raw.log 2>&1 || fail "fuse, uncalibrated"
"$bin" fuse calibrated --config ranges.yaml --out cal/fused.tum > fcal.log 2>&1 || fail "fuse, calibrated"
raw=$(ate raw/fused.tum) cal=$(ate cal/fused.tum)
awk -v r="$raw" -v c="$cal" 'BEGIN { exit !(c < 0.8 * r) }' || fail "calibrated ATE $cal m is not below 0.8 x the uncalibrated $raw m"

"$bin" calibrate-ips sim --rounds 0 > bad.log 2>&1 && fail "--rounds 0 was accepted"
grep -q -- "--rounds" bad.log || { cat bad.log; fail "the error does not name --rounds"; }
"$bin" calibrate-ips sim --config "$src/config/paper_robot.yaml" --out pos.yaml > pos.log 2>&1 || fail "a position-mode config is not switched to ranges"
grep -q "fuses the IPS fixes" pos.log || fail "no notice that the config fused the fixes"
echo "ok: scale $scale; ATE $raw m uncalibrated, $cal m calibrated; bad options named"
