#!/usr/bin/python3
"""Fig. 19's rigid-against-flexible force comparison at several time steps: each CASE run again with
`[milling] steps_per_revolution = N` and a row every step (the force statistics need every sample),
for `--duration` seconds (enough for a stretch of full cut), two runs at a time.

usage: paper_convergence.py ROBOMILL OUT_DIR STEPS CASE...  [--duration S]
STEPS: steps per revolution, comma-separated (each at least 30). Each run goes to
OUT_DIR/<case name>_<N>/ (the case copy it ran beside it, as case.toml); tools/paper_report.py
reads the runs' timeseries.csv. A run that fails stops the script (exit 1)."""
import os
import re
import subprocess
import sys


def case_text(path, steps, duration):
    """The case with the step set by steps_per_revolution, a row every step, and the duration."""
    text = open(path).read()
    rpm = float(re.search(r"^spindle_speed_rpm\s*=\s*([0-9.eE+-]+)", text, re.M).group(1))
    step = 60.0 / rpm / steps
    text, n_out = re.subn(r"^output_step\s*=.*$", f"output_step = {step!r}", text, count=1, flags=re.M)
    text, n_dur = re.subn(r"^duration\s*=.*$", f"duration = {duration!r}", text, count=1, flags=re.M)
    text, n_mill = re.subn(r"^\[milling\]\s*$", f"[milling]\nsteps_per_revolution = {steps}", text, count=1, flags=re.M)
    if (n_out, n_dur, n_mill) != (1, 1, 1):
        sys.exit(f"{path}: needs top-level output_step and duration and a [milling] table")
    return text


def main(argv):
    duration = None
    if "--duration" in argv:
        i = argv.index("--duration")
        duration = float(argv[i + 1])
        argv = argv[:i] + argv[i + 2:]
    if len(argv) < 5 or duration is None or not duration > 0:
        sys.exit(__doc__)
    robomill, out, steps_list, cases = argv[1], argv[2], [int(s) for s in argv[3].split(",")], argv[4:]
    jobs = []
    for case in cases:
        name = os.path.splitext(os.path.basename(case))[0]
        for steps in steps_list:
            run = os.path.join(out, f"{name}_{steps}")
            os.makedirs(run, exist_ok=True)
            copy = os.path.join(run, "case.toml")
            with open(copy, "w") as f:
                f.write(case_text(case, steps, duration))
            jobs.append((copy, run))
    running = []
    for job in jobs + [None, None]:  # two at a time (the machine's cores), then drain
        if job is not None:
            copy, run = job
            running.append((run, subprocess.Popen([robomill, "simulate", copy, "--out", run, "--quiet"])))
        if len(running) == 2 or (job is None and running):
            run_dir, p = running.pop(0)
            if p.wait() != 0:
                sys.exit(f"{run_dir}: robomill simulate failed (exit {p.returncode})")


if __name__ == "__main__":
    main(sys.argv)
