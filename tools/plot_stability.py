#!/usr/bin/python3
"""Plots what `robomill stability` wrote: the lobes of each pose (critical axial depth against
spindle speed) and, with several poses, the critical depth along the path at one spindle speed.
Where no boundary was found below the search cap (--depth-max) nothing is drawn: the speeds are
shaded and marked "none below D mm" instead of a line at the cap.
Usage: plot_stability.py LOBES_CSV ALONG_PATH_CSV PNG"""
import csv
import math
import sys

from plot_common import finish, lobe_found, pyplot


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def spans_of(speeds, step):
    """Consecutive speeds (sorted, `step` apart) grouped into (first, last) spans."""
    out = []
    for s in speeds:
        if out and s - out[-1][1] <= 1.5 * step:
            out[-1][1] = s
        else:
            out.append([s, s])
    return [tuple(x) for x in out]


def main(lobes_csv, along_csv, png_path):
    plt = pyplot()
    lobes, along = read(lobes_csv), read(along_csv)
    poses = sorted({int(r["pose"]) for r in lobes})
    several = len(poses) > 1
    fig, axes = plt.subplots(2 if several else 1, 1, figsize=(8, 8 if several else 4.5), squeeze=False)
    ax = axes[0][0]
    cmap = plt.get_cmap("viridis")
    caps, nowhere, grid = [], None, []
    for i, k in enumerate(poses):
        rows = [r for r in lobes if int(r["pose"]) == k and r["bifurcation"] != "no_cut"]
        if not rows:
            continue
        found, none = lobe_found(rows)
        colour = cmap(i / max(1, len(poses) - 1)) if several else "tab:blue"
        label = f"t = {float(rows[0]['time_s']):.3g} s" if several and len(poses) <= 8 else None
        for j, run in enumerate(found):
            ax.plot([s for s, _ in run], [1e3 * d for _, d in run], "-", color=colour, lw=1.0,
                    label=label if j == 0 else None)
        flips = [(float(r["spindle_speed_rpm"]), 1e3 * float(r["critical_depth_m"])) for r in rows
                 if r["bifurcation"] == "flip"]
        if flips:
            ax.plot(*zip(*flips), "o", ms=2.5, color="tab:red", label="flip" if i == 0 else None)
        caps += [1e3 * float(r["critical_depth_m"]) for r in rows if r["bifurcation"] == "none"]
        nowhere = set(none) if nowhere is None else nowhere & set(none)
        grid = sorted(float(r["spindle_speed_rpm"]) for r in rows)
    if caps:  # the speeds where no pose has a boundary below the cap, shaded
        cap = max(caps)
        step = min((b - a for a, b in zip(grid, grid[1:]) if b > a), default=0.0)
        for lo, hi in spans_of(sorted(nowhere), step):
            ax.axvspan(lo - 0.5 * step, hi + 0.5 * step, color="0.85", alpha=0.6, lw=0)
            ax.text(0.5 * (lo + hi), 0.5 * cap, f"no boundary\nbelow {cap:.3g} mm\n(the search cap)",
                    ha="center", va="center", fontsize=9, color="0.3")
        ax.set_ylim(top=cap * 1.05)
    ax.set_xlabel("spindle speed (rpm)")
    ax.set_ylabel("critical axial depth (mm)")
    ax.set_title("stability lobes of the linearized robot" + (" along the path" if several else " at its pose"))
    ax.set_ylim(bottom=0)
    used = [ax]
    if several:
        ax2 = axes[1][0]
        t = [float(r["time_s"]) for r in along]
        # a pose without a boundary below the cap is a marker at the cap, not a point of the line
        found = [r["bifurcation"] not in ("none", "no_cut") for r in along]
        d = [float(r["critical_depth_m"]) * 1e3 if ok else math.nan for r, ok in zip(along, found)]
        ax2.plot(t, d, "o-", ms=3, color="tab:blue", label=f"at {float(along[0]['spindle_speed_rpm']):.0f} rpm")
        none = [(x, float(r["critical_depth_m"]) * 1e3) for x, r in zip(t, along) if r["bifurcation"] == "none"]
        if none:
            ax2.plot(*zip(*none), "^", mfc="none", mec="0.4", ms=7,
                     label=f"no boundary below {max(v for _, v in none):.3g} mm (the search cap)")
        ax2.set_xlabel("time along the set point (s)")
        ax2.set_ylabel("critical axial depth (mm)")
        ax2.set_ylim(bottom=0)
        used.append(ax2)
    finish(fig, used, png_path, dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3])
