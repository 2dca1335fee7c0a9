"""The lobes of `robomill stability` against the time-domain verdict of the full nonlinear model.

Usage: lobes_vs_time_domain.py ROBOMILL CASE LOBES_CSV OUT_DIR SPEEDS [--steps-per-revolution N] [--vary KEY=VALUES]...

For each spindle speed in SPEEDS (rpm, comma-separated) it reads the critical depth L of pose 0
from LOBES_CSV (robomill stability's lobes.csv; linear between its speeds), runs `robomill sweep`
of CASE at 13 depths from 0.85 L to 1.15 L (steps of 2.5 %), and takes the time-domain boundary as
the interval between the deepest stable run and the shallowest run from which every deeper one
chatters (--vary: more of robomill sweep's --vary, e.g. controller.sample_rate=90:90:1, the
same in every run). Writes OUT_DIR/comparison.csv and OUT_DIR/comparison.md (the difference: the middle of
that interval against L) and prints the table."""
import csv
import os
import subprocess
import sys

FACTORS = [0.85 + 0.025 * i for i in range(13)]


def lobe_depth(lobes_csv, rpm):
    rows = [r for r in csv.DictReader(open(lobes_csv)) if r["pose"] == "0"]
    pts = sorted((float(r["spindle_speed_rpm"]), float(r["critical_depth_m"]), r["bifurcation"]) for r in rows)
    for (s0, d0, b0), (s1, d1, b1) in zip(pts, pts[1:]):
        if s0 <= rpm <= s1:
            w = 0 if s1 == s0 else (rpm - s0) / (s1 - s0)
            return d0 + w * (d1 - d0), (b0 if w < 0.5 else b1)
    raise SystemExit(f"{lobes_csv}: {rpm} rpm is outside its speeds")


def boundary(depths, chatter):
    """(lo, hi): the deepest stable depth below the shallowest from which every deeper run chatters."""
    order = sorted(range(len(depths)), key=lambda i: depths[i])
    hi = None
    for k in range(len(order) - 1, -1, -1):
        if not chatter[order[k]]:
            break
        hi = k
    if hi is None:
        return depths[order[-1]], None  # stable at every depth
    if hi == 0:
        return None, depths[order[0]]  # chatter at every depth
    return depths[order[hi - 1]], depths[order[hi]]


def main(argv):
    if len(argv) < 6:
        raise SystemExit(__doc__)
    robomill, case, lobes_csv, out, speeds = argv[1:6]
    steps = "30"
    if "--steps-per-revolution" in argv:
        steps = argv[argv.index("--steps-per-revolution") + 1]
    extra = []
    for i, a in enumerate(argv):
        if a == "--vary":
            if i + 1 >= len(argv):
                raise SystemExit("--vary needs KEY=VALUES")
            extra += ["--vary", argv[i + 1]]
    os.makedirs(out, exist_ok=True)
    results = []
    for rpm in [float(s) for s in speeds.split(",")]:
        lobe, kind = lobe_depth(lobes_csv, rpm)
        if kind not in ("flip", "hopf"):  # stable up to the lobes' depth_max, or no cut: nothing to bracket
            raise SystemExit(f"{lobes_csv}: no lobe at {rpm:g} rpm ({kind}); raise the lobes' --depth-max")
        depths = [f * lobe for f in FACTORS]
        run_dir = os.path.join(out, f"{rpm:g}")
        subprocess.run([robomill, "sweep", case, "--summary-only", "--fresh", "--quiet", "--out", run_dir,
                        "--vary", f"milling.steps_per_revolution={steps}:{steps}:1",
                        "--vary", f"milling.spindle_speed_rpm={rpm:.17g}:{rpm:.17g}:1",
                        "--vary", "milling.axial_depth=" + ",".join(f"{d:.17g}" for d in depths)] + extra, check=True)
        runs = list(csv.DictReader(open(os.path.join(run_dir, "sweep.csv"))))
        bad = [r for r in runs if r["status"] != "complete"]
        if bad:
            raise SystemExit(f"{run_dir}: {len(bad)} runs did not complete ({bad[0]['status']}: {bad[0]['message']})")
        lo, hi = boundary([float(r["milling.axial_depth"]) for r in runs], [r["chatter"] == "1" for r in runs])
        if lo is not None and hi is not None:
            diff = 0.5 * (lo + hi) / lobe - 1
        else:
            diff = None
        results.append((rpm, lobe, kind, lo, hi, diff))
    with open(os.path.join(out, "comparison.csv"), "w") as f:
        f.write("spindle_speed_rpm,lobe_m,bifurcation,stable_m,chatter_m,difference\n")
        for rpm, lobe, kind, lo, hi, diff in results:
            f.write(f"{rpm:g},{lobe:.6g},{kind},{'' if lo is None else f'{lo:.6g}'},"
                    f"{'' if hi is None else f'{hi:.6g}'},{'' if diff is None else f'{diff:.4f}'}\n")
    within = sum(1 for r in results if r[5] is not None and abs(r[5]) <= 0.10)
    lines = [f"Lobes of {case} against the time-domain verdict ({steps} steps per revolution), "
             f"13 depths from 0.85 to 1.15 x the lobe: {within} of {len(results)} speeds within 10 %.", "",
             "| rpm | lobe (mm) | type | time domain (mm) | difference |", "|---|---|---|---|---|"]
    for rpm, lobe, kind, lo, hi, diff in results:
        span = (f"{lo * 1e3:.3f}-{hi * 1e3:.3f}" if lo is not None and hi is not None else
                f"below {hi * 1e3:.3f}" if lo is None else f"above {lo * 1e3:.3f}")
        lines.append(f"| {rpm:g} | {lobe * 1e3:.3f} | {kind} | {span} | "
                     f"{'-' if diff is None else f'{diff * 100:+.1f} %'} |")
    text = "\n".join(lines) + "\n"
    open(os.path.join(out, "comparison.md"), "w").write(text)
    print(text, end="")


if __name__ == "__main__":
    main(sys.argv)
