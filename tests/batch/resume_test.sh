#!/usr/bin/env bash
# Kill-and-resume: a sweep SIGKILLed at several moments (while it plans, early, midway, near the
# end), then run again into the same --out, gives the sweep.csv of an uninterrupted run (apart
# from wall times), every run once; SIGINT ends the runs in flight as "interrupted" with their
# rows, writes sweep.csv and summary.json and exits 130, and the resume redoes exactly those; a
# different sweep into a used --out is refused (exit 2) and leaves it as it was, and so is the
# same sweep while another process runs it; `robomill simulate` on SIGINT ends as "interrupted".
# usage: resume_test.sh ROBOMILL CASE.toml
set -uo pipefail
cli=$1 case=$2
. "$(dirname "$0")/sweep_common.sh"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
args=(sweep "$case" --vary parameters.L=0.5:2:4 --vary initial.theta=0.2,0.4,0.6 --threads 2 --quiet)
runs=12

start=$(date +%s.%N)
"$cli" "${args[@]}" --out "$dir/ref" >/dev/null || fail "the uninterrupted sweep failed"
total=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
[ "$(grep -c ',complete,' "$dir/ref/sweep.csv")" -eq $runs ] || fail "the reference sweep has not $runs complete runs"

midway=0
for fraction in 0.05 0.3 0.6 0.9; do
  out="$dir/killed_$fraction"
  delay=$(awk -v t="$total" -v f="$fraction" 'BEGIN { print t * f }')
  timeout -s KILL "$delay" "$cli" "${args[@]}" --out "$out" >/dev/null 2>&1
  done_before=$(ls "$out/runs" 2>/dev/null | wc -l)
  echo "killed at ${fraction} of ${total} s: $done_before runs done"
  [ "$done_before" -gt 0 ] && [ "$done_before" -lt $runs ] && midway=1
  # a second kill during the resume, then a resume to the end
  timeout -s KILL "$(awk -v d="$delay" 'BEGIN { print d / 2 }')" "$cli" "${args[@]}" --out "$out" >/dev/null 2>&1
  "$cli" "${args[@]}" --out "$out" >"$dir/log" 2>&1 || { cat "$dir/log"; fail "resume after a kill at ${fraction} of the run failed"; }
  same_sweep "$dir/ref/sweep.csv" "$out/sweep.csv" "killed at $fraction of the sweep's time, resumed"
  [ "$(ls "$out/runs" | wc -l)" -eq $runs ] || fail "killed at $fraction: not $runs run directories"
  [ -z "$(ls -A "$out/runs" | grep partial)" ] || fail "killed at $fraction: a partial run directory is left"
done

[ $midway -eq 1 ] || fail "no kill fell between the first and the last run (a machine far faster than this test expects?)"

# resuming a finished sweep runs nothing
"$cli" "${args[@]}" --out "$dir/ref" --resume >"$dir/log" 2>&1 || fail "--resume of a finished sweep failed"
grep -q "$runs kept from before, 0 run now" "$dir/log" || { cat "$dir/log"; fail "--resume redid runs it had"; }

# a run whose summary is gone, or is of another case, is redone, and only that one
rm "$dir/ref/runs/0004/summary.json"
sed -i 's/"case_hash": "[0-9a-f]*"/"case_hash": "0000"/' "$dir/ref/runs/0007/summary.json"
"$cli" "${args[@]}" --out "$dir/ref" >"$dir/log" 2>&1 || fail "resume after losing two summaries failed"
grep -q "$((runs - 2)) kept from before, 2 run now" "$dir/log" || { cat "$dir/log"; fail "not exactly the two runs redone"; }
cp "$dir/ref/sweep.csv" "$dir/redone.csv"
same_sweep "$dir/killed_0.3/sweep.csv" "$dir/redone.csv" "two runs redone"

# SIGINT: no run starts, the runs in flight end at their current step ("interrupted", their rows
# kept), sweep.csv and summary.json say so, exit 130; the same command keeps every complete run
# byte for byte, redoes exactly the interrupted and never-started runs and ends with the table of
# the uninterrupted sweep.
"$cli" "${args[@]}" --out "$dir/int" >/dev/null 2>"$dir/int.log" &
pid=$!
# the signal once two runs are done (so the sweep is running, its handler installed, and far from
# its end: 2 of 12 runs), polled every 5 ms
for ((i = 0; i < 6000; ++i)); do
  [ "$(ls "$dir/int/runs" 2>/dev/null | grep -vc partial)" -ge 2 ] && break
  sleep 0.005
done
kill -INT $pid
wait $pid
rc=$?
[ $rc -eq 130 ] || { cat "$dir/int.log"; fail "SIGINT: exit code $rc, not 130"; }
csv="$dir/int/sweep.csv"
[ "$(tail -n +2 "$csv" | wc -l)" -eq $runs ] || fail "SIGINT: sweep.csv lacks rows"
status_of() {  # the status column of sweep.csv, one line per run: RUN STATUS
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "status") c = i; next } { print $1, $c }' "$1"
}
n_complete=$(status_of "$csv" | grep -c ' complete$')
n_interrupted=$(status_of "$csv" | grep -c ' interrupted$')
n_not_run=$(status_of "$csv" | grep -c ' not run$')
echo "SIGINT after two runs: $n_complete complete, $n_interrupted interrupted, $n_not_run not run"
[ $((n_complete + n_interrupted + n_not_run)) -eq $runs ] || { cat "$csv"; fail "SIGINT: runs neither complete, interrupted nor not run"; }
[ "$n_interrupted" -ge 1 ] || { cat "$csv"; fail "SIGINT: no run in flight was recorded as interrupted (2 threads run back to back)"; }
grep -q '"status": "interrupted"' "$dir/int/summary.json" || fail "SIGINT: the sweep's summary.json does not say interrupted"
grep -q "\"interrupted\": $n_interrupted," "$dir/int/summary.json" || fail "SIGINT: summary.json's count of interrupted runs"
grep -q "\"complete\": $n_complete," "$dir/int/summary.json" || fail "SIGINT: summary.json's count of complete runs"
grep -q "$n_interrupted runs stopped at their current step" "$dir/int.log" || { cat "$dir/int.log"; fail "SIGINT: no message"; }
[ -z "$(ls -A "$dir/int/runs" | grep partial)" ] || fail "SIGINT: a partial run directory is left"
: > "$dir/kept.md5"
while read -r r status; do
  run=$(printf '%04d' "$r")
  case "$status" in
    complete)  # as the uninterrupted sweep's run, and kept as it is by the resume
      cmp -s "$dir/ref/runs/$run/timeseries.csv" "$dir/int/runs/$run/timeseries.csv" ||
        fail "SIGINT: complete run $run differs from the uninterrupted sweep's"
      md5sum "$dir/int/runs/$run/timeseries.csv" "$dir/int/runs/$run/summary.json" >> "$dir/kept.md5" ;;
    interrupted)  # its rows: the first rows of the uninterrupted run, and its summary counts them
      grep -q '"status": "interrupted"' "$dir/int/runs/$run/summary.json" || fail "SIGINT: run $run's summary.json not interrupted"
      lines=$(wc -l < "$dir/int/runs/$run/timeseries.csv")
      [ "$lines" -ge 2 ] || fail "SIGINT: interrupted run $run kept no row"
      cmp -s <(head -n "$lines" "$dir/ref/runs/$run/timeseries.csv") "$dir/int/runs/$run/timeseries.csv" ||
        fail "SIGINT: interrupted run $run's rows are not those of the uninterrupted run"
      grep -q "\"rows\": $((lines - 1))," "$dir/int/runs/$run/summary.json" || fail "SIGINT: run $run's summary.json miscounts its rows" ;;
    "not run") [ ! -e "$dir/int/runs/$run" ] || fail "SIGINT: run $run, not run, has a directory" ;;
  esac
done < <(status_of "$csv")
"$cli" "${args[@]}" --out "$dir/int" >"$dir/log" 2>&1 || { cat "$dir/log"; fail "resume after SIGINT failed"; }
grep -q "$n_complete kept from before, $((n_interrupted + n_not_run)) run now" "$dir/log" ||
  { cat "$dir/log"; fail "the resume after SIGINT did not redo exactly the interrupted and never-started runs"; }
md5sum --quiet -c "$dir/kept.md5" || fail "the resume after SIGINT changed a complete run"
same_sweep "$dir/ref/sweep.csv" "$dir/int/sweep.csv" "SIGINT, resumed"
grep -q '"status": "complete"' "$dir/int/summary.json" || fail "the resumed sweep's summary.json does not say complete"

# a different sweep into a used --out: refused, OUT untouched
cp "$dir/ref/sweep.csv" "$dir/before.csv"
"$cli" sweep "$case" --vary parameters.L=0.5:2:3 --quiet --out "$dir/ref" >"$dir/log" 2>&1
rc=$?
[ $rc -eq 2 ] || { cat "$dir/log"; fail "another sweep into a used --out: exit code $rc, not 2"; }
grep -q "holds another sweep" "$dir/log" || { cat "$dir/log"; fail "no clear message for another sweep"; }
cmp -s "$dir/before.csv" "$dir/ref/sweep.csv" || fail "the refused sweep changed sweep.csv"
# robomill simulate on SIGINT: it ends after its step, summary.json says "interrupted", exit 130
sed 's/^duration = .*/duration = 2000.0/' "$case" > "$dir/long.toml"   # some seconds of wall time
"$cli" simulate "$dir/long.toml" --quiet --out "$dir/simulate" >/dev/null 2>&1 &
pid=$!
sleep 0.5
kill -INT $pid
wait $pid
rc=$?
[ $rc -eq 130 ] || fail "simulate on SIGINT: exit code $rc, not 130"
grep -q '"status": "interrupted"' "$dir/simulate/summary.json" || fail "simulate on SIGINT: summary.json not interrupted"
rows=$(($(wc -l < "$dir/simulate/timeseries.csv") - 1))
[ $rows -gt 1 ] || fail "simulate on SIGINT: no rows kept"
grep -q "\"rows\": $rows," "$dir/simulate/summary.json" || fail "simulate on SIGINT: summary.json's rows are not the $rows in timeseries.csv"

# the same sweep started twice into one --out: the second is refused while the first runs
"$cli" sweep "$dir/long.toml" --vary parameters.L=1,2 --quiet --out "$dir/twice" >/dev/null 2>&1 &
pid=$!
sleep 0.5
"$cli" sweep "$dir/long.toml" --vary parameters.L=1,2 --quiet --out "$dir/twice" >"$dir/log" 2>&1
rc=$?
kill -INT $pid
wait $pid
[ $rc -eq 2 ] || { cat "$dir/log"; fail "a second sweep into a --out in use: exit code $rc, not 2"; }
grep -q "being written by another robomill sweep" "$dir/log" || { cat "$dir/log"; fail "no clear message for a --out in use"; }

echo "kill-and-resume at 4 moments, SIGINT and a refused --out: as an uninterrupted sweep"
