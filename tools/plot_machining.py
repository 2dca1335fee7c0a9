#!/usr/bin/python3
"""Compares robot machining runs (e.g. rigid and flexible links), as the seed's Figs. 17-21:
tool-point x against its set point, y tracking error, cutting force, and the machined wall.

usage: plot_machining.py OUT.png DIR LABEL [DIR LABEL ...]
Each DIR holds timeseries.csv (and surface.csv when the run milled) from `robomill simulate`.
Without a controller (no tcp_ref_* columns) x and y are drawn from their start instead of
against the set point; without milling only the two tracking panels are drawn.
With two runs each panel's title says how far the second is from the first (flexible - rigid):
that they coincide within the largest difference (one curve hides the other) when it is under 1 %
of the range, else that difference. Under the panels, |F| per row over 3 tooth passes of a steady
stretch (the pulses the whole-run envelope hides).
"""
import os
import sys

from plot_common import (coincidence_note, columns, finish, force_columns, force_envelope, force_magnitude, pyplot,
                         tool_frame, wall, zoom_force)


def main(out, runs, tool_radius=0.005):
    plt = pyplot()
    data = [(columns(os.path.join(d, "timeseries.csv")), d, label) for d, label in runs]
    cut = any("cut_x" in c for c, _, _ in data)
    referenced = all("tcp_ref_x" in c for c, _, _ in data)
    # without milling (set-point tracking, Figs. 11-12) only the tracking panels
    if cut:  # the four panels, and under them the force over a few tooth passes, the width of the figure
        fig = plt.figure(figsize=(13, 11.6))
        grid = fig.add_gridspec(3, 2, height_ratios=[1, 1, 0.75])
        ax = [[fig.add_subplot(grid[i, j]) for j in range(2)] for i in range(2)]
        zoom_ax = fig.add_subplot(grid[2, :])
    else:
        fig, ax = plt.subplots(1, 2, figsize=(13, 4.6), squeeze=False)
        zoom_ax = None
    curves = {k: [] for k in ("x", "y", "force", "wall")}  # per panel, each run's (abscissa, values)
    raw = []  # each run's |F| per row, for the zoom
    for c, directory, label in data:
        t, tool = c["t"], tool_frame(c)
        if tool is None:
            sys.exit(f"{directory}: no tool frame (tcp, or a single output frame) in timeseries.csv")
        x0 = c["tcp_ref_x"][0] if referenced else c[tool + "_x"][0]
        curves["x"].append((t, [1e3 * (v - x0) for v in c[tool + "_x"]]))
        ax[0][0].plot(*curves["x"][-1], label=label)
        y_ref = c["tcp_ref_y"] if referenced else [c[tool + "_y"][0]] * len(t)
        curves["y"].append((t, [1e6 * (a - b) for a, b in zip(c[tool + "_y"], y_ref)]))
        ax[0][1].plot(*curves["y"][-1], label=label)
        if cut and force_columns(c):
            t_f, force, force_label = force_envelope(c, directory)
            curves["force"].append((t_f, force))
            raw.append((t, force_magnitude(c), label))
            ax[1][0].plot(t_f, force, lw=0.8, label=label)
            ax[1][0].set_ylabel("cutting force " + force_label)
            if "force_measured" in c:  # a force loop: the sensed force along its direction
                ax[1][0].plot(t, c["force_measured"], "--", lw=0.8, label=label + ": n.F sensed (force loop)")
        surface = os.path.join(directory, "surface.csv")
        if os.path.exists(surface) and "cut_x" in c:
            pts = wall(surface, tool_radius, c["cut_x"][-1] - tool_radius)
            if pts:
                curves["wall"].append(tuple(zip(*pts)))
                ax[1][1].plot(*curves["wall"][-1], lw=0.8, label=label)
            else:
                ax[1][1].set_title("no wall at y = -R behind the tool (not the paper's cut)", fontsize=9)
    if referenced:
        c = data[0][0]
        ax[0][0].plot(c["t"], [1e3 * (v - c["tcp_ref_x"][0]) for v in c["tcp_ref_x"]], "k:", label="set point")
    ax[0][0].set_ylabel("tool point x from its start (mm)")
    ax[0][1].set_ylabel("tool point y - set point (um)" if referenced else "tool point y from its start (um)")
    for a in (ax[0][0], ax[0][1]):
        a.set_xlabel("t (s)")
    if len(data) == 2:  # flexible against rigid: say where one curve hides the other
        labels = [label for _, _, label in data]
        panels = [(ax[0][0], "x", "mm"), (ax[0][1], "y", "um")]
        if cut:
            panels += [(ax[1][0], "force", "N"), (ax[1][1], "wall", "um")]
        for a, key, unit in panels:
            note = coincidence_note(curves[key], labels, unit) if len(curves[key]) == 2 else None
            if note:
                a.set_title((a.get_title() + "\n" if a.get_title() else "") + note, fontsize=9)
    used = [a for row in ax for a in row]
    if zoom_ax is not None:
        if raw and zoom_force(zoom_ax, raw, inset=False):
            used.append(zoom_ax)
        else:  # no tooth passes to count (a slot keeps cutting): no zoom
            fig.delaxes(zoom_ax)
    if cut:
        ax[1][0].set_xlabel("t (s)")
        ax[1][1].set_xlabel("x, workpiece (mm)")
        ax[1][1].set_ylabel("machined wall y + R (um)")
    finish(fig, used, out, dpi=130)


if __name__ == "__main__":
    if len(sys.argv) < 4 or len(sys.argv) % 2:
        sys.exit(__doc__)
    main(sys.argv[1], list(zip(sys.argv[2::2], sys.argv[3::2])))
