#!/usr/bin/env bash
# Configures and builds robomill (Release) into build/; the CLI is build/robomill.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
# ccache, where it is installed, makes rebuilds of a fresh clone cheap; CI has none and needs none
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j"$(nproc)" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "built build/robomill (log: build.log)"
