#!/usr/bin/env bash
# CI: AddressSanitizer + UndefinedBehaviorSanitizer. Builds the CLI, the test binary and the
# fuzz target with Debian's clang into build-sanitize/ (ROBOMILL_SANITIZE=ON; the generated models
# are not instrumented, see CMakeLists.txt) and runs the fast tests under the sanitizers.
#
# Left out (they pass in the normal build, tools/test.sh), because under the sanitizers they
# would take minutes without reaching code of robomill's own that the others do not:
#   [.large]       minutes of compiling very large generated models;
#   [plot]         matplotlib subprocesses drawing PNGs (Python, not instrumented);
#   "cantilever: the first bending frequency ..." and "planar3r_flexible: clamped natural
#                  frequencies ..."  generate and compile 1 to 8-element beam models with the
#                  system compiler (minutes; the generated code is not instrumented anyway).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
# intercept_tls_get_addr=0: clang 14's sanitizer runtime (fixed in LLVM 17) takes a dynamic TLS
# block (a dlopen'ed model's thread_local workspace) for a glibc-2.19 one when its address modulo
# 4096 happens to equal that header's size, reads two words before it as a range, and the leak
# checker's tracer dies at exit ("Tracer caught signal 11") after every test has passed.
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0:intercept_tls_get_addr=0"
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:intercept_tls_get_addr=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
build=build-sanitize
mkdir -p "$build"
launcher=()  # ccache where installed (as tools/build.sh)
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DROBOMILL_SANITIZE=ON "${launcher[@]}" \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ > "$build/ci.log" 2>&1 || { cat "$build/ci.log"; exit 1; }
cmake --build "$build" -j"$(nproc)" --target robomill robomill_tests fuzz_inputs >> "$build/ci.log" 2>&1 ||
  { tail -60 "$build/ci.log"; exit 1; }
# the chatter chart's 275 robot runs (two sweeps) exercise the code of the smaller verdict test at
# ten times the sanitizers' cost: minutes of both cores
excluded='~[.large] ~[plot] ~"cantilever: the first bending frequency*" ~"planar3r_flexible: clamped natural frequencies*" ~"the main job'"'"'s chatter chart*"' 
"$build/robomill_tests" "$excluded" --order lex
# the bad-input suite drives the sanitized CLI
bash tests/bad_input/run_bad_input.sh "$build/robomill" "$build/robomill-gen" "$PWD" tests/bad_input/cases.tsv
echo "sanitizers: clean"
