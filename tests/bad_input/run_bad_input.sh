#!/usr/bin/env bash
# The bad-input suite: every row of TABLE is a misuse of robomill (a bad value, a bad command line,
# a signal) with the exit code and the message fragment it must give, and what it may leave behind.
# usage: run_bad_input.sh ROBOMILL ROBOMILL_GEN SOURCE_DIR TABLE
#
# TABLE: tab-separated  CLASS  EXIT  LEFT  FRAGMENT  COMMAND  ('#' lines are comments), where
#   LEFT is  none         $OUT does not exist afterwards (nothing written),
#            interrupted  $OUT/summary.json says "interrupted" and no temporary file is left,
#            incomplete   $OUT/summary.json says "incomplete", $OUT/timeseries.csv has rows,
#            any          not checked;
#   COMMAND is run by bash in a scratch directory with $R (robomill), $GEN (robomill-gen), $S (the
#   source tree), $OUT (a fresh output path that does not exist yet) and the helpers below.
set -u
R=$(realpath "$1") GEN=$(realpath "$2") S=$(realpath "$3") TABLE=$(realpath "$4")
scratch=$(mktemp -d "${TMPDIR:-/tmp}/robomill-bad-input.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
cd "$scratch"

# mut BASE SED: a copy of BASE (a file of the source tree) edited by the sed script SED, in the
# scratch directory; prints its path. A model file named relative to BASE is not followed.
n_mut=0
mut() {
  n_mut=$((n_mut + 1))
  local f="$scratch/in/$n_mut-$(basename "$1")"
  mkdir -p "$scratch/in"
  sed -e "$2" "$S/$1" > "$f"
  echo "$f"
}
# interrupt SECONDS SIGNAL COMMAND...: runs COMMAND, sends it SIGNAL after SECONDS, returns its exit code.
interrupt() {
  local seconds=$1 signal=$2
  shift 2
  "$@" &
  local pid=$!
  sleep "$seconds"
  kill -s "$signal" "$pid" 2>/dev/null
  wait "$pid"
}
export -f mut interrupt
export R GEN S scratch

rows=0 failed=0
while IFS=$'\t' read -r class code left fragment command; do
  [[ -z "$class" || "$class" == \#* ]] && continue
  rows=$((rows + 1))
  export OUT="$scratch/out$rows"
  output=$(bash -c "$command" 2>&1)
  got=$?
  problem=""
  [[ "$got" == "$code" ]] || problem="exit $got, expected $code"
  [[ "$output" == *"$fragment"* ]] || problem="${problem:+$problem; }no '$fragment' in the output"
  case "$left" in
    none) [[ ! -e "$OUT" ]] || problem="${problem:+$problem; }left $OUT behind: $(ls -A "$OUT" | tr '\n' ' ')" ;;
    interrupted|incomplete)
      grep -q "\"status\": \"$left\"" "$OUT/summary.json" 2>/dev/null ||
        problem="${problem:+$problem; }$OUT/summary.json does not say \"$left\""
      if ls -A "$OUT" 2>/dev/null | grep -qE '\.tmp|\.partial'; then
        problem="${problem:+$problem; }a temporary file is left: $(ls -A "$OUT" | tr '\n' ' ')"
      fi
      if [[ "$left" == incomplete && $(wc -l < "$OUT/timeseries.csv" 2>/dev/null || echo 0) -lt 2 ]]; then
        problem="${problem:+$problem; }no rows kept in $OUT/timeseries.csv"
      fi ;;
    any) ;;
    *) problem="unknown LEFT '$left'" ;;
  esac
  if [[ -n "$problem" ]]; then
    failed=$((failed + 1))
    printf 'FAIL %d [%s] %s\n  %s\n  output: %s\n' "$rows" "$class" "$command" "$problem" "$(head -c 600 <<< "$output")"
  fi
  rm -rf "$OUT"
done < "$TABLE"
echo "bad-input suite: $rows cases, $failed failed"
[[ $failed -eq 0 && $rows -gt 0 ]]
