#!/usr/bin/env bash
# Installs the Debian packages robomill needs, if any is missing (Debian 12).
set -euo pipefail
packages=(g++ cmake make pkg-config libginac-dev libcln-dev libeigen3-dev libsundials-dev catch2
          libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libbenchmark-dev liburdfdom-dev python3 python3-matplotlib)
missing=()
# `import robomill` (pybind11) and its tests (pytest)
packages+=(python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest)
# MPI for `mpirun robomill sweep` (the build finds it; without it a sweep stays in one process)
packages+=(openmpi-bin libopenmpi-dev)
# the replay page: three.js inlined into it, and headless Chromium for its test
packages+=(libjs-three chromium)
# MuJoCo 2.2.2, the peer engine of bench/bench_vs_mujoco and tests/mujoco/ (skipped without it)
packages+=(libmujoco-dev)
# Debian's clang (14 on Debian 12) for the sanitizer build and libFuzzer (tools/ci-sanitize.sh)
packages+=(clang)
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "installing: ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
# --no-install-recommends: libsundials-dev would otherwise pull in about a hundred packages (MPI, ...)
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
