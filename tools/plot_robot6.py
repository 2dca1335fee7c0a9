#!/usr/bin/python3
"""Compares 6-axis machining runs in space (cases/robot6/): the tool point's 3-D error from its set
point, the tool tip's depth below the top face, the cutting force, and the machined outline.

usage: plot_robot6.py OUT.png DIR LABEL [DIR LABEL ...]
Each DIR holds timeseries.csv and surface.csv from `robomill simulate` of a case with a box
workpiece (columns tcp_*, tcp_ref_*, cut_x, cut_y, cut_z, Fx, Fy, Fz); the force is drawn as its
peak per spindle revolution (or tooth pass), and under the panels |F| per row over 3 tooth passes.
"""
import os
import sys

from plot_common import columns, error_3d_um, finish, force_envelope, force_magnitude, outline, pyplot, zoom_force


def main(out, runs):
    plt = pyplot()
    # the four panels, and under them |F| per row over a few tooth passes, the width of the figure
    fig = plt.figure(figsize=(13, 11.2))
    grid = fig.add_gridspec(3, 2, height_ratios=[1, 1, 0.7])
    ax = [[fig.add_subplot(grid[i, j]) for j in range(2)] for i in range(2)]
    zoom_ax = fig.add_subplot(grid[2, :])
    raw = []
    for directory, label in runs:
        c = columns(os.path.join(directory, "timeseries.csv"))
        t = c["t"]
        line, = ax[0][0].semilogy(t, [max(e, 1e-3) for e in error_3d_um(c)], lw=0.8, label=label)
        colour = line.get_color()  # one colour per run on every panel
        ax[0][1].plot(t, [-1e6 * z for z in c["cut_z"]], lw=0.8, color=colour, label=label)
        t_f, force, force_label = force_envelope(c, directory)
        ax[1][0].plot(t_f, force, lw=0.8, color=colour, label=label)
        raw.append((t, force_magnitude(c), label, {"color": colour}))
        ax[1][0].set_ylabel("cutting force " + force_label)
        surface = os.path.join(directory, "surface.csv")
        if os.path.exists(surface):
            for k, chain in enumerate(outline(surface)):
                ax[1][1].plot(*zip(*chain), lw=0.8, color=colour, label=label if k == 0 else None)
        ax[1][1].plot([1e3 * x for x in c["cut_x"]], [1e3 * y for y in c["cut_y"]], ":", lw=0.8, color=colour,
                      label=label + " tool centre")
    ax[0][0].set_ylabel("tool point 3-D error |p - p_ref| (um)")
    ax[0][1].set_ylabel("tool tip depth below the top face (um)")
    for a in (ax[0][0], ax[0][1], ax[1][0]):
        a.set_xlabel("t (s)")
    ax[1][1].set_xlabel("x, workpiece (mm)")
    ax[1][1].set_ylabel("y, workpiece (mm): top layer after the cut")
    ax[1][1].set_aspect("equal", adjustable="datalim")
    used = [a for row in ax for a in row]
    if zoom_force(zoom_ax, raw, inset=False, compare=False):
        used.append(zoom_ax)
    else:  # no tooth passes to count (a slot keeps cutting), or too few rows per pass to draw one
        fig.delaxes(zoom_ax)
        grid.set_height_ratios([1, 1, 1e-3])
        fig.set_size_inches(13, 8.2)
    finish(fig, used, out, dpi=130)


if __name__ == "__main__":
    if len(sys.argv) < 4 or len(sys.argv) % 2:
        sys.exit(__doc__)
    main(sys.argv[1], list(zip(sys.argv[2::2], sys.argv[3::2])))
