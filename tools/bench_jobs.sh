#!/usr/bin/env bash
# Real-time factors of the robot jobs issue 24 times (README, Performance): the 6-axis G-code
# pocket (cases/robot6/pocket_al7075.toml at 80 steps per revolution: rigid arm, 1 kHz PID, edge
# forces) and the paper's flexible milling case (cases/paper/milling_flexible.toml). Each case runs
# five times (no plots); a line gives the simulated time, the best and median simulation wall time
# the command prints, the process's best CPU time (both threads: the integrator and the row
# writer) and the real-time factors simulated / wall and simulated / CPU. Not a test: run it on a
# Release build; with other work on the machine, the CPU-time factor is the steadier one.
# usage: tools/bench_jobs.sh [ROBOMILL]
set -euo pipefail
cd "$(dirname "$0")/.."
cli=${1:-build/robomill}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
cp cases/robot6/pocket_al7075.nc "$dir/"
sed 's/^steps_per_revolution = 40 /steps_per_revolution = 80 /' cases/robot6/pocket_al7075.toml > "$dir/pocket_80.toml"
grep -q '^steps_per_revolution = 80 ' "$dir/pocket_80.toml"
printf '%-24s %7s %8s %8s %8s %9s %9s\n' case sim_s best_s median_s cpu_s x_wall x_cpu
for case in "$dir/pocket_80.toml" cases/paper/milling_flexible.toml; do
  "$cli" simulate "$case" --quiet --plots none --out "$dir/warm" >/dev/null  # the model's first load, the file cache
  walls=() cpus=() simulated=0
  for run in 1 2 3 4 5; do
    # bash's own timer: user and system CPU of the command to the millisecond (/usr/bin/time
    # gives hundredths, 5 % of the flexible case)
    { TIMEFORMAT='%3U %3S'; time "$cli" simulate "$case" --quiet --plots none --out "$dir/run" >"$dir/line"; } 2>"$dir/time"
    # "<model>: complete, N steps to t = T s in W s; ..."
    simulated=$(sed -nE '1s/.* to t = ([0-9.e+-]+) s in .*/\1/p' "$dir/line")
    walls+=("$(sed -nE '1s/.* in ([0-9.]+) s;.*/\1/p' "$dir/line")")
    cpus+=("$(awk '{ print $1 + $2 }' "$dir/time")")
  done
  printf '%s\n' "${walls[@]}" | sort -g > "$dir/walls"
  printf '%s\n' "${cpus[@]}" | sort -g > "$dir/cpus"
  awk -v c="$(basename "$case")" -v t="$simulated" -v best="$(head -1 "$dir/walls")" -v med="$(sed -n 3p "$dir/walls")" \
    -v cpu="$(head -1 "$dir/cpus")" \
    'BEGIN { printf "%-24s %7.3f %8.3f %8.3f %8.3f %8.1fx %8.1fx\n", c, t, best, med, cpu, t / best, t / cpu }'
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
