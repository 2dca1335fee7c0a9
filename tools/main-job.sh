#!/usr/bin/env bash
# Sets everything up and runs the main job: installs the Debian packages, builds, simulates the
# main case and draws its plots into results/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
python=python3
[ -x /usr/bin/python3 ] && python=/usr/bin/python3
build/robomill simulate cases/demo/rigid_robot.toml --out results/rigid_robot
build/robomill simulate cases/demo/flexible_robot.toml --out results/flexible_robot
"$python" tools/plot_timeseries.py results/rigid_robot
"$python" tools/plot_timeseries.py results/flexible_robot
"$python" tools/plot_compare.py tcp results/rigid_robot rigid results/flexible_robot flexible results/rigid_vs_flexible.png
echo "results in results/: rigid_robot/ and flexible_robot/ (timeseries.csv, summary.json, timeseries.png), rigid_vs_flexible.png"
