#!/usr/bin/env bash
# Configures and builds fusionmap (Release) into build/. Used by test.sh and demo.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFUSIONMAP_BUILD_TESTS=ON -DFUSIONMAP_BUILD_BENCH=ON > build.log 2>&1 \
  || { cat build.log; exit 1; }
cmake --build build -j "$JOBS" "$@" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "build: ok (log in build.log)"
