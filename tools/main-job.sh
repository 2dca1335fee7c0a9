#!/usr/bin/env bash
# Sets everything up and runs the main job: installs the Debian packages, builds, and runs the
# seed paper's robot cases with rigid and flexible links -- set-point tracking (Section III.D),
# milling under position control (IV.A) and milling with the y-axis spring (IV.B) -- then draws
# the comparisons into results/paper/; then the 6-axis arm's cases in space into results/robot6/;
# then the KUKA KR500 from published data into results/kr500/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
# The plots run with the Python the build found (the system one, with matplotlib), never the
# first python3 on PATH (a pyenv shim has no matplotlib).
python=$(sed -n 's/^ROBOMILL_PYTHON:FILEPATH=//p' build/CMakeCache.txt 2>/dev/null || true)
[ -x "$python" ] || python=/usr/bin/python3
out=results/paper
mkdir -p "$out"
for case in tracking milling milling_spring; do
  for links in rigid flexible; do
    replay=()  # the flexible robot's cut also as a 3-D replay page (replay.html)
    [ "${case}_${links}" != milling_flexible ] || replay=(--replay)
    build/robomill simulate "cases/paper/${case}_${links}.toml" --out "$out/${case}_${links}" "${replay[@]}"
    build/robomill plot "$out/${case}_${links}"
  done
  "$python" tools/plot_machining.py "$out/${case}.png" "$out/${case}_rigid" rigid "$out/${case}_flexible" flexible
done
# Instead of the spring: force compensation (J^T F of a filtered force sensor) and a force loop on
# the normal force (hybrid force/position control), beside the spring cases.
for case in milling_compensated milling_force_control; do
  for links in rigid flexible; do
    build/robomill simulate "cases/paper/${case}_${links}.toml" --out "$out/${case}_${links}"
    build/robomill plot "$out/${case}_${links}"
  done
done
"$python" tools/plot_machining.py "$out/milling_force.png" "$out/milling_spring_rigid" "spring, rigid" \
  "$out/milling_spring_flexible" "spring, flexible" "$out/milling_compensated_rigid" "compensated, rigid" \
  "$out/milling_compensated_flexible" "compensated, flexible" "$out/milling_force_control_rigid" "force loop, rigid" \
  "$out/milling_force_control_flexible" "force loop, flexible"
# The flexible robot's link modes with its joints held (docs/python.md quotes the lowest four)
build/robomill modes planar3r_flexible --clamp q0,q1,q2 > "$out/modes_links_clamped.json"
# (the paper's claims beside these runs: report.md, in the issue-23 block below)
# The paper's outlook: a stability chart of the robot (rigid links, with the spring), axial depth
# against spindle speed, each run judged by the chatter verdict; 30 steps per revolution at every
# speed.
build/robomill sweep cases/paper/milling_spring_rigid.toml --summary-only --fresh --out "$out/chart" \
  --vary milling.steps_per_revolution=30:30:1 \
  --vary milling.spindle_speed_rpm=4000:16000:13 --vary milling.axial_depth=2e-4:3e-3:15
# The same robot's lobes from its linearized closed loop (docs/stability.md), drawn over the chart.
build/robomill stability cases/paper/milling_spring_rigid.toml --speeds 4000:16000:121 --depth-max 3e-3 \
  --out "$out/stability"
"$python" tools/plot_sweep.py "$out/chart/sweep.csv" "$out/chart.png" milling.spindle_speed_rpm milling.axial_depth \
  --lobes "$out/stability/lobes.csv"
# The lobes against the time domain (README, docs/stability.md): 13 runs from 0.85 to 1.15 x the
# lobe at eight speeds, at the chart's 30 steps per revolution and at 120 (about 25 s of CPU).
build/robomill stability cases/paper/milling_spring_rigid.toml --speeds 4000:7500:8 --depth-max 4e-3 --quiet \
  --out "$out/lobes_vs_time_domain/lobes"
for steps in 30 120; do
  "$python" tools/lobes_vs_time_domain.py build/robomill cases/paper/milling_spring_rigid.toml \
    "$out/lobes_vs_time_domain/lobes/lobes.csv" "$out/lobes_vs_time_domain/steps_$steps" \
    4000,4500,5000,5500,6000,6500,7000,7500 --steps-per-revolution "$steps"
  # 4000 rpm with the controller at 90 Hz, its sample period no longer commensurate with the
  # tooth period (docs/stability.md)
  "$python" tools/lobes_vs_time_domain.py build/robomill cases/paper/milling_spring_rigid.toml \
    "$out/lobes_vs_time_domain/lobes/lobes.csv" "$out/lobes_vs_time_domain/steps_${steps}_90hz" \
    4000 --steps-per-revolution "$steps" --vary controller.sample_rate=90:90:1
done
# the same lobes with the sampled controller model (docs/stability.md: how far the two models differ)
build/robomill stability cases/paper/milling_spring_rigid.toml --speeds 4000:7500:8 --depth-max 4e-3 --quiet \
  --controller sampled --out "$out/lobes_vs_time_domain/lobes_sampled"
# and by FDM, and both at more intervals (docs/stability.md: how far each is from converged)
for m in "fdm 40" "fdm 160" "sdm 320"; do
  set -- $m
  build/robomill stability cases/paper/milling_spring_rigid.toml --speeds 4000:7500:8 --depth-max 4e-3 --quiet \
    --method "$1" --intervals "$2" --out "$out/lobes_vs_time_domain/lobes_$1_$2"
done
# ---- begin: the paper read both ways (issue 23; tools/paper_report.py) ---------------------------
# Appendix C's gains read literally, N m/rad (U = PID Ra / Km), with Appendix D's feed: the same
# six cases in cases/paper/literal/ (about 45 s).
for case in tracking milling milling_spring; do
  for links in rigid flexible; do
    build/robomill simulate "cases/paper/literal/${case}_${links}.toml" --out "$out/literal/${case}_${links}" --quiet
    build/robomill plot "$out/literal/${case}_${links}"
  done
  "$python" tools/plot_machining.py "$out/literal/${case}.png" "$out/literal/${case}_rigid" rigid \
    "$out/literal/${case}_flexible" flexible
done
# Fig. 19 at several steps per revolution, rigid and flexible, to 2.8 s (0.75 s of full cut; about
# 35 s): where the force statistics converge.
"$python" tools/paper_convergence.py build/robomill "$out/fig19_convergence" 30,45,60,90,120,180 \
  cases/paper/milling_spring_rigid.toml cases/paper/milling_spring_flexible.toml --duration 2.8
# the rigid milling cases at the pose where Appendix C's time constants come out (about 10 s)
for case in milling_rigid milling_spring_rigid literal_milling_rigid literal_milling_spring_rigid; do
  build/robomill simulate "cases/paper/pose/${case}.toml" --out "$out/pose/${case}" --quiet
done
# the force loop run until it settles (14 s on a longer workpiece; about 8 s)
build/robomill simulate cases/paper/milling_force_control_long_rigid.toml --out "$out/milling_force_control_long_rigid" --quiet
# the flexible robot's modes with its joints free (the clamped ones are above), and the lobes of
# the robot without the spring (the paper's outlook; the spring case's are in stability/)
build/robomill modes planar3r_flexible > "$out/modes_free.json"
build/robomill stability cases/paper/milling_rigid.toml --speeds 4000:16000:121 --depth-max 3e-3 --quiet \
  --out "$out/stability_no_spring"
# The paper's claims beside these runs' numbers (and Appendix C's time constants from M), then
# the report checked against the run files (exit 1 on any number that differs)
"$python" tools/paper_report.py "$out" cases/paper build/robomill
"$python" tools/paper_report.py "$out" cases/paper build/robomill --check "$out/report.md"
# docs/stability.md's table, and the README's, against the lobes_vs_time_domain runs above (exit 1
# on a row that differs)
"$python" tools/stability_doc_table.py "$out/lobes_vs_time_domain" --check docs/stability.md
"$python" tools/stability_doc_table.py "$out/lobes_vs_time_domain" --check README.md --transposed
# ---- end: the paper read both ways --------------------------------------------------------------
# Any robot, in space: the 6-axis arm (models/m20ia_*.toml) mills the Appendix D line and a G-code
# pocket corner with the tool vertical, numerical inverse kinematics and gravity compensation,
# rigid and with compliant joints.
out6=results/robot6
mkdir -p "$out6"
for case in line contour; do
  for arm in rigid compliant; do
    replay=()  # the arm's pocket corner also as a 3-D replay page (replay.html)
    [ "${case}_${arm}" != contour_rigid ] || replay=(--replay)
    build/robomill simulate "cases/robot6/${case}_${arm}.toml" --out "$out6/${case}_${arm}" "${replay[@]}"
    build/robomill plot "$out6/${case}_${arm}"
  done
  "$python" tools/plot_robot6.py "$out6/${case}.png" "$out6/${case}_rigid" rigid "$out6/${case}_compliant" joint-compliant
done
# A user's whole job: a G-code pocket in Al 7075 with the book's coefficients (edge terms too) and
# the default settings (tests/runtime/machining/pocket_job_test.cpp checks its slot forces).
build/robomill simulate cases/robot6/pocket_al7075.toml --out "$out6/pocket_al7075"
build/robomill plot "$out6/pocket_al7075"
# A heavy milling robot from published data (docs/kr500.md): the KUKA KR500 with its EMA joint
# stiffness, its tool-point modes, stiffness and FRF clamped and with the controller closed, how the
# first modes move along a 0.5 m pass, and Al 7075 cuts, side milling 1 mm deep (stable) and 6 mm
# (chatters) and a slot 3 mm deep (stable), each with its lobes along the path
# (tests/runtime/machining/kr500_cuts_test.cpp checks that the time domain agrees); 24 s of CPU, 73 s
# of wall time on the loaded 2-core machine (docs/kr500.md).
out5=results/kr500
mkdir -p "$out5"
build/robomill modes cases/kr500/side_mill_al7075.toml > "$out5/modes.json"
build/robomill frf cases/kr500/side_mill_al7075.toml --freq 0.5:60:600 --out "$out5/frf_closed_loop"
build/robomill frf kr500_joint_compliant --frame tcp --clamp th1,th2,th3,th4,th5,th6 --freq 0.5:60:600 \
  --out "$out5/frf_clamped" 2> /dev/null  # (its warning: the springs unwound at the model's initial pose)
build/robomill modes cases/kr500/reach_pass_al7075.toml --along-path 11 --out "$out5/reach_pass"
build/robomill stability cases/kr500/reach_pass_al7075.toml --along-path 6 --speeds 6000:8400:5 --depth-max 0.01 \
  --quiet --out "$out5/reach_pass/stability"
for cut in side_mill side_mill_deep slot; do
  build/robomill stability "cases/kr500/${cut}_al7075.toml" --along-path 5 --speeds 6000:8400:5 --depth-max 0.02 \
    --quiet --out "$out5/${cut}/stability"
  build/robomill simulate "cases/kr500/${cut}_al7075.toml" --out "$out5/${cut}"
  build/robomill plot "$out5/${cut}"
done
"$python" tools/plot_robot6.py "$out5/cuts.png" "$out5/side_mill" "ae 5, ap 1 mm (stable)" "$out5/side_mill_deep" \
  "ae 5, ap 6 mm (chatters)" "$out5/slot" "slot, ap 3 mm (stable)"
echo "results in $out6/: line.png and contour.png (3-D tool point error, tip depth, cutting force, machined outline)"
echo "and pocket_al7075/: the G-code pocket in Al 7075 (3 flutes, 1 mm deep, 6000 rpm, 15 mm/s; robomill plot's PNGs)"
echo "results in $out/: tracking.png (Figs. 11-12), milling.png (Figs. 13-15), milling_spring.png (Figs. 17-19);"
echo "each run's timeseries.csv, summary.json and, for the milling runs, surface.csv and surface.png (Figs. 20-21);"
echo "in each run directory, the PNGs of robomill plot (timeseries, tool_point, tracking, cutting_force, ...);"
echo "chart.png and chart/sweep.csv: the rigid robot's chatter map over spindle speed and axial depth,"
echo "with the lobe of its linearized closed loop (stability/lobes.csv, stability/stability.png);"
echo "lobes_vs_time_domain/steps_{30,120}/comparison.md: those lobes against time-domain runs around them"
echo "milling_force.png: the spring cases beside force compensation and the force loop; report.md: the paper's claims"
echo "results in $out5/: the KR500's modes.json (clamped and closed-loop modes, tool-point stiffness), frf_closed_loop/,"
echo "frf_clamped/, reach_pass/modes_along_path.png (the first modes along a 0.5 m pass) and cuts.png with"
echo "side_mill/, side_mill_deep/ and slot/ (Al 7075, ap 1, 6 and 3 mm; their stability/ lobes along the path)"
echo "3-D replays (open in a browser, offline): $out/milling_flexible/replay.html, $out6/contour_rigid/replay.html"
