#!/usr/bin/env bash
# CI: AddressSanitizer + UndefinedBehaviorSanitizer. Builds the CLI, the test binary and the
# fuzz target with Debian's clang into build-sanitize/ (ROBOMILL_SANITIZE=ON; the generated models
# are not instrumented, see CMakeLists.txt) and runs the fast tests under the sanitizers.
#
# Left out (they pass in the normal build, tools/test.sh): tests tagged [.large] (minutes of
# compilation of big generated models), and those whose work is compiling a model with the
# system compiler or running long simulations, which under ASan take minutes without reaching
# new code: [loader] and [compile] (g++ at -O2 on generated code, not instrumented anyway),
# [paper] (the paper's full milling runs), [sweep_scale].
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
build=build-sanitize
mkdir -p "$build"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DROBOMILL_SANITIZE=ON \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ > "$build/ci.log" 2>&1 || { cat "$build/ci.log"; exit 1; }
cmake --build "$build" -j"$(nproc)" --target robomill robomill_tests fuzz_inputs >> "$build/ci.log" 2>&1 ||
  { tail -60 "$build/ci.log"; exit 1; }
excluded="~[.large]~[loader]~[compile]~[paper]~[sweep_scale]"
"$build/robomill_tests" "$excluded" --order lex
# the bad-input suite drives the sanitized CLI
bash tests/bad_input/run_bad_input.sh "$build/robomill" "$build/robomill-gen" "$PWD" tests/bad_input/cases.tsv
echo "sanitizers: clean"
