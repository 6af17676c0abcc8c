#!/usr/bin/env bash
# Configures and builds fusionmap (Release) into build/. Used by test.sh and demo.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
# The ROS node: FUSIONMAP_ROS=ON builds it (and fails without Debian's roscpp), OFF does not,
# and unset builds it when roscpp is installed (scripts/setup.sh installs it).
ros="${FUSIONMAP_ROS:-AUTO}"
if [ "$ros" = AUTO ]; then
  ros=OFF
  if dpkg-query -W -f='${Status}' libroscpp-dev 2> /dev/null | grep -q "install ok installed"; then ros=ON; fi
fi
# The benchmarks: FUSIONMAP_BENCH=OFF leaves them out (test.sh does: no test needs them).
bench="${FUSIONMAP_BENCH:-ON}"
# Ninja when installed (scripts/setup.sh installs it): it starts a target's files as soon as their
# headers exist, where make waits for every library the target links. A build/ that make
# configured stays with make (CMake cannot switch a build folder's generator).
gen=()
if [ ! -f build/CMakeCache.txt ] && command -v ninja > /dev/null; then gen=(-G Ninja); fi
cmake "${gen[@]}" -S . -B build -DCMAKE_BUILD_TYPE=Release -DFUSIONMAP_BUILD_TESTS=ON -DFUSIONMAP_BUILD_BENCH="$bench" \
  -DFUSIONMAP_ROS="$ros" > build.log 2>&1 \
  || { cat build.log; exit 1; }
cmake --build build -j "$JOBS" "$@" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "build: ok (log in build.log)"
