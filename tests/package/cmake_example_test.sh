#!/usr/bin/env bash
# The CMake package as a user gets it: robomill installed with `cmake --install` into a fresh
# prefix, examples/cmake configured against it with find_package(robomill), built and run (the
# example checks M and f against the closed form and the energy of a free fall).
# Then the installed Python package, imported from the prefix alone.
# usage: cmake_example_test.sh BUILD_DIR EXAMPLE_DIR CXX_COMPILER PYTHON
set -euo pipefail
build=$1 example=$2 cxx=$3 python=$4
work=$build/package-test
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work.install.log" 2>&1 || { cat "$work.install.log"; exit 1; }
# nothing of the build or source tree may be needed: no path into either in the installed package
if grep -rl -e "$build" -e "$(cd "$example/../.." && pwd)/runtime" "$work/prefix/lib/cmake"; then
  echo "the installed package names the build or source tree"; exit 1
fi
# the installed CLI runs its own copy of the scripts (PREFIX/share/robomill/tools): a marker put in
# that copy of the replay page's template must come out in the page it writes
source_dir=$(cd "$example/../.." && pwd)
tools="$work/prefix/share/robomill/tools"
[ -f "$tools/plot_run.py" ] && [ -f "$tools/replay/replay.html" ] || { echo "tools not installed in $tools"; exit 1; }
echo "<!-- the installed copy -->" >> "$tools/replay/replay.html"
"$work/prefix/bin/robomill" simulate "$source_dir/tests/replay/milling_flexible_short.toml" --quiet --replay \
  --out "$work/run" > "$work/run.log" 2>&1 || { cat "$work/run.log"; exit 1; }
grep -q "the installed copy" "$work/run/replay.html" || { echo "the installed robomill used another replay template"; exit 1; }
cmake -S "$example" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_CXX_COMPILER="$cxx" \
      -DCMAKE_BUILD_TYPE=Release
cmake --build "$work/build" -j2
"$work/build/arm_example" "$work/run"
test -s "$work/run/timeseries.csv"

# robomill_add_model refuses a model named like a shipped one (its symbols would clash) at configure time
mkdir -p "$work/clash"
cat > "$work/clash/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(clash LANGUAGES C CXX)
find_package(robomill REQUIRED)
add_executable(app "$example/arm_example.cpp")
robomill_add_model(app "$example/../../models/pendulum.toml")
CMAKE
if cmake -S "$work/clash" -B "$work/clash/build" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/clash.log" 2>&1; then
  echo "a model named like a shipped one was accepted"; exit 1
fi
# CMake wraps a message at a width that depends on the path's length: match it with the lines joined
tr -s ' \n' '  ' < "$work/clash.log" | grep -q "'pendulum' is the name of a model shipped" \
  || { cat "$work/clash.log"; exit 1; }

module=$(find "$work/prefix" -name "_robomill*.so" | head -1)
if [ -n "$module" ]; then
  site=$(dirname "$(dirname "$module")")
  (cd "$work" && PYTHONPATH="$site" "$python" -c "
import robomill, numpy
assert robomill.__file__.startswith('$site'), robomill.__file__
m = robomill.load('double_pendulum')
print('installed Python package:', robomill.__file__, m, m.mass_matrix([0.1, 0.2]).tolist())
")
fi
