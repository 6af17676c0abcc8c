#!/usr/bin/env bash
# One command: install the Debian packages, build everything, run every test, then the fuzzers
# for 60 s each (scripts/fuzz.sh; FUZZ_SECONDS=0 skips them).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
(cd build && ctest --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 900)
if [ "${FUZZ_SECONDS:-60}" != 0 ]; then ./scripts/fuzz.sh "${FUZZ_SECONDS:-60}"; fi
