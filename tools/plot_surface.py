#!/usr/bin/python3
"""Plots a surface.csv written by `robomill mill` or `simulate`: the machined boundary of each axial
disc; with a toolpath.csv beside it (a G-code robot case), the programmed tool-centre path and the
nominal outline it cuts (the path offset by the tool radius on both sides, the moves below the top
face), so the machined wall can be read against the program."""
import csv
import os
import sys
from collections import defaultdict

from plot_common import finish, pyplot


def draw_nominal(ax, path):
    """The programmed centre path (dashed) and, for each feed move below the top face, its offsets
    by the tool radius: the outline the program cuts."""
    moves = defaultdict(list)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            moves[(int(row["line"]), int(row["motion"]))].append(
                (float(row["x_m"]) * 1e3, float(row["y_m"]) * 1e3, float(row["z_m"]) * 1e3,
                 float(row["tool_radius_m"]) * 1e3))
    first = True
    for (_, motion), pts in moves.items():
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        ax.plot(xs, ys, ls="--", lw=0.5, color="0.5", label="programmed path" if first else None)
        first = False
        if motion == 0 or len(pts) < 2 or max(p[2] for p in pts) >= 0:
            continue
        r = pts[0][3]
        for side in (1, -1):
            ox, oy = [], []
            for k in range(len(pts)):
                a, b = pts[max(k - 1, 0)], pts[min(k + 1, len(pts) - 1)]
                tx, ty = b[0] - a[0], b[1] - a[1]
                norm = (tx * tx + ty * ty) ** 0.5
                if norm == 0:
                    continue
                ox.append(pts[k][0] - side * r * ty / norm)
                oy.append(pts[k][1] + side * r * tx / norm)
            ax.plot(ox, oy, lw=0.8, color="tab:red", alpha=0.7)
    ax.plot([], [], lw=0.8, color="tab:red", alpha=0.7, label="nominal outline")
    ax.legend(loc="best", fontsize=7)


def main(csv_path, png_path):
    plt = pyplot()
    chains = defaultdict(list)
    with open(csv_path, newline="") as f:
        for row in csv.DictReader(f):
            chains[(int(row["disc"]), int(row["chain"]))].append(
                (float(row["x_m"]) * 1e3, float(row["y_m"]) * 1e3))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    discs = sorted({d for d, _ in chains})
    cmap = plt.get_cmap("viridis", max(1, len(discs)))
    for (disc, _), pts in chains.items():
        pts = pts + pts[:1]
        xs, ys = zip(*pts)
        ax.plot(xs, ys, lw=0.6, color=cmap(discs.index(disc)))
    toolpath = os.path.join(os.path.dirname(os.path.abspath(csv_path)), "toolpath.csv")
    if os.path.exists(toolpath):
        draw_nominal(ax, toolpath)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("machined workpiece boundary, %d disc(s)" % len(discs))
    finish(fig, [ax], png_path, dpi=150)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
