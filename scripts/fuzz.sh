#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) into build-fuzz/ and runs each for SECONDS
# (default 600), one per core at a time, from seed corpora: fuzz/seeds/, bags written by
# fuzz/make_bag_seeds, and files made from config/ and scenarios/. Prints each target's
# executions; exits non-zero on any finding (the reproducer is left in build-fuzz/findings/).
#   ./scripts/fuzz.sh [SECONDS] [TARGET...]     (test.sh runs a smoke run of 10 s; the default is every target)
set -euo pipefail
cd "$(dirname "$0")/.."
EACH="${1:-600}"
JOBS="${JOBS:-$(nproc)}"
TARGETS=(fuzz_marvelmind fuzz_bag fuzz_csv fuzz_yaml fuzz_fuse)
shift || true
if [ $# -gt 0 ]; then TARGETS=("$@"); fi

# FUZZ_BUILD_TYPE: RelWithDebInfo by default; test.sh's smoke run takes Debug, which compiles in
# about half the time (into build-fuzz-Debug, so that each build type keeps its own objects).
TYPE="${FUZZ_BUILD_TYPE:-RelWithDebInfo}"
B=build-fuzz
if [ "$TYPE" != RelWithDebInfo ]; then B="build-fuzz-$TYPE"; fi
gen=()
if [ ! -f "$B/CMakeCache.txt" ] && command -v ninja > /dev/null; then gen=(-G Ninja); fi
# LLVM's linker (the lld package) links each instrumented target in about 2 s where ld takes 10.
ld=()
if command -v ld.lld > /dev/null; then ld=(-DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld); fi
cmake "${gen[@]}" -S . -B "$B" -DCMAKE_BUILD_TYPE="$TYPE" -DCMAKE_CXX_COMPILER=clang++ -DFUSIONMAP_FUZZ=ON \
  -DFUSIONMAP_BUILD_TESTS=OFF -DFUSIONMAP_BUILD_BENCH=OFF "${ld[@]}" > "$B.log" 2>&1 || { cat "$B.log"; exit 1; }
extra=()
for t in "${TARGETS[@]}"; do if [ "$t" = fuzz_bag ]; then extra=(make_bag_seeds); fi; done
cmake --build "$B" -j "$JOBS" --target "${TARGETS[@]}" "${extra[@]}" >> "$B.log" 2>&1 || { tail -50 "$B.log"; exit 1; }

# Seed corpora. The first byte of a seed picks the reader in the csv and yaml targets.
C=$B/corpus
rm -rf "$C"
mkdir -p "$C"/{fuzz_marvelmind,fuzz_bag,fuzz_csv,fuzz_yaml,fuzz_fuse} $B/findings
cp fuzz/seeds/marvelmind/* "$C/fuzz_marvelmind/"
cp fuzz/seeds/csv/* "$C/fuzz_csv/"
cp fuzz/seeds/yaml/* "$C/fuzz_yaml/"
# The real UWB recording, whole and its first 10 s.
cp tests/data/labyrinth-uwb/Indoor_UWB_Input.txt "$C/fuzz_fuse/labyrinth"
awk '$2 < 10' tests/data/labyrinth-uwb/Indoor_UWB_Input.txt > "$C/fuzz_fuse/labyrinth_10s"
# Bags written by the bag writer (every decoded type; none, bz2, lz4; indexed or not), a few KB each.
if [ ${#extra[@]} -gt 0 ]; then ./$B/bin/make_bag_seeds "$C/fuzz_bag" > $B/make_bag_seeds.log 2>&1 \
  || { cat $B/make_bag_seeds.log; exit 1; }; fi
i=0
for f in config/paper_robot.yaml config/robot_localization_test2.yaml config/fusionmap_node_*.yaml scenarios/*.yaml; do
  case "$f" in
    config/paper_robot.yaml) sel='\x00' ;;
    config/robot_localization_test2.yaml) sel='\x01' ;;
    config/fusionmap_node_*.yaml) sel='\x04' ;;
    *) sel='\x03' ;;
  esac
  { printf "$sel"; cat "$f"; } > "$C/fuzz_yaml/seed$i"
  i=$((i + 1))
done
printf '\x02ips:\n  hedge_address: 5\n  p_hedge_in_base: [0, 0, 0.3]\n  beacons:\n    - {address: 1, p_in_map: [0, 0, 2.5]}\nwheels: {radius_m: 0.035, wheelbase_m: 0.23, ticks_per_rev: 2578.33}\n' \
  > "$C/fuzz_yaml/calibration"
# A roslaunch --dump-params file: the node's keys under its full name, nested maps flattened.
{ printf '\x05'; sed -e 's|^\([a-z]\)|/fusionmap_node/\1|' -e 's|^/fusionmap_node/ips0_T_base_sensor:.*|/fusionmap_node/ips0_T_base_sensor/xyz: [-0.05, 0.0, 0.32]|' \
  config/fusionmap_node_paper.yaml; } > "$C/fuzz_yaml/node_dump"

# One target per core at a time (each libFuzzer process is single-threaded).
run_target() {
  local t="$1" log="$B/$1.log"
  if ./$B/bin/"$t" "$C/$t" -max_total_time="$EACH" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
      -print_final_stats=1 -artifact_prefix=$B/findings/"$t"- > "$log" 2>&1; then
    echo ok > "$B/$t.result"
  else
    echo finding > "$B/$t.result"
  fi
}
running=0
for t in "${TARGETS[@]}"; do
  run_target "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then wait -n || true; running=$((running - 1)); fi
done
wait

status=0
for t in "${TARGETS[@]}"; do
  log="$B/$t.log"
  if [ "$(cat "$B/$t.result" 2>/dev/null)" = ok ]; then
    result="no findings"
  else
    result="FINDING (see $log and $B/findings/)"
    status=1
  fi
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  echo "fuzz: $t: $execs executions in ${EACH} s, coverage $cov edges: $result"
done
exit $status
