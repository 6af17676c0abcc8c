#!/usr/bin/env bash
# One command: install the Debian packages, build everything, run every test, then the fuzzers
# for 60 s each (scripts/fuzz.sh; FUZZ_SECONDS=0 skips them). The ROS node and its integration
# test are part of it (FUSIONMAP_ROS=OFF leaves them out).
set -euo pipefail
cd "$(dirname "$0")/.."
export FUSIONMAP_ROS="${FUSIONMAP_ROS:-ON}"
./scripts/setup.sh
./scripts/build.sh
(cd build && ctest --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 900)
if [ "${FUZZ_SECONDS:-60}" != 0 ]; then ./scripts/fuzz.sh "${FUZZ_SECONDS:-60}"; fi
