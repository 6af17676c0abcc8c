#!/usr/bin/env bash
# `fusionmap fuse` on a run the health checks fail: exit 3, the outputs written with healthy = 0
# on the rows concerned; --keep-going exits 0. A healthy run (the real UWB recording, imported)
# exits 0. Usage: fuse_health.sh FUSIONMAP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

"$bin" simulate --scenario paper_v030_w078 --seed 2 --duration 20 --out sim > sim.log 2>&1 || fail "simulate"
# Started 0.5 m off with a confident prior and no forced re-acceptance: the IPS is locked out.
cat > locked.yaml <<'YAML'
initialize_from_ips: false
heading_hypotheses: 1
initial_state: [2.0, 0.9, 0, 0, 0, 0, 0, 0, 0, 0]
initial_estimate_covariance: [1.0e-4, 1.0e-4, 1.0e-3, 0.01, 0.01, 0.01, 0.1, 0.1, 1.0e-5, 1.0e-3]
ips: {max_consecutive_rejections: 0}
health: {reset: false}
YAML
"$bin" fuse sim --config locked.yaml --out out/fused.tum > fuse.log 2>&1
rc=$?
[ "$rc" = 3 ] || { cat fuse.log; fail "an unhealthy run exited $rc, not 3"; }
grep -q "health: lost" fuse.log || { cat fuse.log; fail "no 'health: lost' line"; }
[ -s out/fused.tum ] || fail "the trajectory was not written"
head -2 out/fused.csv | tail -1 > /dev/null
col=$(head -2 out/fused.csv | tail -1 | tr ',' '\n' | grep -n '^healthy$' | cut -d: -f1)
[ -n "$col" ] || fail "the diagnostics CSV has no healthy column"
zeros=$(tail -n +3 out/fused.csv | cut -d, -f"$col" | grep -c '^0$')
[ "$zeros" -gt 0 ] || fail "no row marked unhealthy"
"$bin" fuse sim --config locked.yaml --out out2/fused.tum --keep-going > keep.log 2>&1 || fail "--keep-going exited $?"
cmp -s out/fused.tum out2/fused.tum || fail "--keep-going changed the trajectory"

"$bin" import-rsf "$src/tests/data/labyrinth-uwb/Indoor_UWB_Input.txt" --truth "$src/tests/data/labyrinth-uwb/Indoor_UWB_GT.txt" \
  --out lab > import.log 2>&1 || { cat import.log; fail "import-rsf"; }
"$bin" fuse lab --config "$src/config/uwb_wheels.yaml" --out lab_out/fused.tum > uwb.log 2>&1 || { cat uwb.log; fail "the UWB recording exited $?"; }
grep -q "health: every check passed" uwb.log || fail "no health line for the UWB recording"
grep -q "ranges to 4 anchors" uwb.log || fail "the start is not reported"
echo "ok: unhealthy exits 3 ($zeros rows marked), --keep-going 0, the UWB recording 0"
