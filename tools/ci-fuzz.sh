#!/usr/bin/env bash
# CI: libFuzzer over the model-file and case-file readers (tests/fuzz/fuzz_inputs.cpp) for about a
# minute, seeded with the shipped models/ and cases/ (the first byte of each seed picks the reader:
# 0 model file, 1 simulation / robot-machining case, 2 milling case). Needs build-sanitize/ from
# tools/ci-sanitize.sh (clang, ASan + UBSan). A crash, a leak or a hang (10 s) fails the job and
# leaves the input in build-sanitize/fuzz-findings/: turn it into a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-sanitize
seconds=${ROBOMILL_FUZZ_SECONDS:-60}
# intercept_tls_get_addr=0: clang 14's sanitizer runtime (fixed in LLVM 17) takes a dynamic TLS
# block (a dlopen'ed model's thread_local workspace) for a glibc-2.19 one when its address modulo
# 4096 happens to equal that header's size, reads two words before it as a range, and the leak
# checker's tracer dies at exit ("Tracer caught signal 11") after every test has passed.
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0:intercept_tls_get_addr=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
[ -x "$build/fuzz_inputs" ] || cmake --build "$build" -j"$(nproc)" --target fuzz_inputs
seeds="$build/fuzz-seeds"
corpus="$build/fuzz-corpus"
findings="$build/fuzz-findings"
rm -rf "$seeds"
mkdir -p "$seeds" "$corpus" "$findings"
prefix() {  # prefix BYTE FILE: the seed for the reader BYTE
  { printf "\\x$(printf %02x "$1")"; cat "$2"; } > "$seeds/$1-$(echo "$2" | tr / _)"
}
for f in models/*.toml tests/models/*.toml; do prefix 0 "$f"; done
for f in cases/*/*.toml tests/batch/*.toml; do
  if grep -q '^model *=' "$f"; then prefix 1 "$f"; else prefix 2 "$f"; fi
done
"$build/fuzz_inputs" "$corpus" "$seeds" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=16384 -artifact_prefix="$findings/" -print_final_stats=1 2>&1 | tail -25
echo "fuzzing: no finding in ${seconds} s"
