#!/usr/bin/env bash
# The wall time of `robomill simulate` against its simulation's (README, Performance), with the
# plot drawn before returning (--plots wait, as before issue 24) and in the background (the
# default at a terminal): a short case (the paper's rigid milling run) and a long one (the G-code
# pocket, the user's whole job, at 80 steps per revolution as issue 24 timed it: 12 s simulated). Each line: the command's wall time, the simulation's (as the
# command prints it), their ratio and difference. Not a test: run it on a Release build.
# usage: tools/bench_wall_time.sh [ROBOMILL]
set -euo pipefail
cd "$(dirname "$0")/.."
cli=${1:-build/robomill}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-22s %-10s %8s %8s %6s %8s\n' case plots wall_s sim_s ratio extra_s
cp cases/robot6/pocket_al7075.nc "$dir/"
sed 's/^steps_per_revolution = 40 /steps_per_revolution = 80 /' cases/robot6/pocket_al7075.toml > "$dir/pocket_80.toml"
grep -q '^steps_per_revolution = 80 ' "$dir/pocket_80.toml"
for case in cases/paper/milling_rigid.toml "$dir/pocket_80.toml"; do
  "$cli" simulate "$case" --quiet --plots none --out "$dir/warm" >/dev/null  # the model's first load, the file cache
  for plots in wait background wait background; do
    start=$(date +%s.%N)
    line=$("$cli" simulate "$case" --quiet --plots $plots --out "$dir/$plots" | head -1)
    end=$(date +%s.%N)
    sim=$(sed -E 's/.* in ([0-9.]+) s;.*/\1/' <<<"$line")
    awk -v c="$(basename "$case")" -v p=$plots -v s="$start" -v e="$end" -v t="$sim" \
      'BEGIN { w = e - s; printf "%-22s %-10s %8.3f %8.3f %6.2f %8.3f\n", c, p, w, t, w / t, w - t }'
    [ $plots = background ] && sleep 3  # the plotter's turn, before the next timed run
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
