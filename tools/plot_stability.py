#!/usr/bin/python3
"""Plots what `robomill stability` wrote: the lobes of each pose (critical axial depth against
spindle speed) and, with several poses, the critical depth along the path at one spindle speed.
Usage: plot_stability.py LOBES_CSV ALONG_PATH_CSV PNG"""
import csv
import math
import sys

from plot_common import finish, pyplot


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(lobes_csv, along_csv, png_path):
    plt = pyplot()
    lobes, along = read(lobes_csv), read(along_csv)
    poses = sorted({int(r["pose"]) for r in lobes})
    several = len(poses) > 1
    fig, axes = plt.subplots(2 if several else 1, 1, figsize=(8, 8 if several else 4.5), squeeze=False)
    ax = axes[0][0]
    cmap = plt.get_cmap("viridis")
    for i, k in enumerate(poses):
        rows = [r for r in lobes if int(r["pose"]) == k and r["bifurcation"] != "no_cut"]
        if not rows:
            continue
        speeds = [float(r["spindle_speed_rpm"]) for r in rows]
        depths = [float(r["critical_depth_m"]) * 1e3 for r in rows]
        colour = cmap(i / max(1, len(poses) - 1)) if several else "tab:blue"
        label = f"t = {float(rows[0]['time_s']):.3g} s" if several and len(poses) <= 8 else None
        ax.plot(speeds, depths, "-", color=colour, lw=1.0, label=label)
        flips = [(s, d) for s, d, r in zip(speeds, depths, rows) if r["bifurcation"] == "flip"]
        if flips:
            ax.plot(*zip(*flips), "o", ms=2.5, color="tab:red", label="flip" if i == 0 else None)
    ax.set_xlabel("spindle speed (rpm)")
    ax.set_ylabel("critical axial depth (mm)")
    ax.set_title("stability lobes of the linearized robot" + (" along the path" if several else " at its pose"))
    ax.set_ylim(bottom=0)
    used = [ax]
    if several:
        ax2 = axes[1][0]
        t = [float(r["time_s"]) for r in along]
        d = [float(r["critical_depth_m"]) * 1e3 if r["bifurcation"] != "no_cut" else math.nan for r in along]
        ax2.plot(t, d, "o-", ms=3, color="tab:blue", label=f"at {float(along[0]['spindle_speed_rpm']):.0f} rpm")
        ax2.set_xlabel("time along the set point (s)")
        ax2.set_ylabel("critical axial depth (mm)")
        ax2.set_ylim(bottom=0)
        used.append(ax2)
    finish(fig, used, png_path, dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3])
