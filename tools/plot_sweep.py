#!/usr/bin/python3
"""Draws a chatter map from a `robomill sweep` over two keys: each run a dot, stable or chatter,
coloured by its peak cutting force (a stability chart when the keys are speed and depth).

usage: plot_sweep.py SWEEP.csv OUT.png [X_KEY Y_KEY] [--lobes LOBES.csv]   (default: the first two varied keys)
--lobes overlays the first pose's lobe of `robomill stability` (speed in rpm, depth in m).
"""
import csv
import os
import sys

from plot_common import finish, pyplot

FIXED = {"run", "status", "end_time_s", "wall_time_s", "message"}


def main(path, out, xkey=None, ykey=None, lobes=None):
    plt = pyplot()
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    keys = [k for k in rows[0] if k not in FIXED][:2]
    xkey, ykey = xkey or keys[0], ykey or keys[1]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for verdict, marker, label in (("0", "o", "stable"), ("1", "x", "chatter")):
        sel = [r for r in rows if r.get("chatter") == verdict]
        if sel:
            sc = ax.scatter([float(r[xkey]) for r in sel], [float(r[ykey]) for r in sel], marker=marker,
                            c=[float(r["peak_cutting_force_N"] or 0) for r in sel], cmap="viridis", label=label)
    if "sc" in locals():
        fig.colorbar(sc, ax=ax, label="peak cutting force (N)")
    failed = [r for r in rows if r["status"] != "complete"]
    if failed:
        ax.scatter([float(r[xkey]) for r in failed], [float(r[ykey]) for r in failed], marker="s",
                   facecolors="none", edgecolors="r", label="stopped early")
    if lobes:
        with open(lobes, newline="") as f:
            lobe = [r for r in csv.DictReader(f) if r["pose"] == "0" and r["bifurcation"] != "no_cut"]
        # where it is stable up to the largest depth asked for there is no boundary to draw
        ax.plot([float(r["spindle_speed_rpm"]) for r in lobe],
                [float(r["critical_depth_m"]) if r["bifurcation"] != "none" else float("nan") for r in lobe], "-",
                color="tab:red", lw=1.2, label="lobe of the linearized robot (robomill stability)")
        ax.set_ylim(top=max(float(r[ykey]) for r in rows) * 1.05)
    ax.set_xlabel(xkey)
    ax.set_ylabel(ykey)
    ax.set_title(os.path.basename(os.path.dirname(os.path.abspath(path))))
    finish(fig, [ax], out, dpi=130)


if __name__ == "__main__":
    args = sys.argv[1:]
    lobes = None
    if "--lobes" in args:
        i = args.index("--lobes")
        if i + 1 >= len(args):
            sys.exit(__doc__)
        lobes = args[i + 1]
        del args[i:i + 2]
    if len(args) not in (2, 4):
        sys.exit(__doc__)
    main(*args, lobes=lobes)
