#!/usr/bin/python3
"""Draws the plots that fit what one `robomill simulate` run holds (called by `robomill plot`):

  timeseries.png     always: coordinates, each output frame's x, y, z, the frames' paths
  tool_point.png     the tool point's x, y, z against time, with its set point when a controller ran
  tracking.png       a controller ran: tool point minus set point (x, y, z) and each joint minus its set point
  tool_error_3d.png  a controller ran in space: |p - p_ref| and the tool's path with the set point's in 3-D
  cutting_force.png  the run milled: force components and |F| (peak per spindle revolution when known)
  surface.png        the run milled and wrote surface.csv: the machined boundary of each disc
  stock_height.png   the run milled the dexel stock and wrote stock_height.csv: its height map

usage: plot_run.py RUN_DIR OUT_DIR   (prints each PNG it wrote)
"""
import os
import sys

import plot_stock_height
import plot_surface
import plot_timeseries
from plot_common import (columns, error_3d_um, finish, force_columns, force_envelope, force_magnitude, has_setpoint,
                         milled, pyplot, spatial, tool_frame, zoom_force)


def tool_point(c, tool, out):
    plt = pyplot()
    t = c["t"]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    for a, axis in zip(ax, "xyz"):
        if tool + "_" + axis in c:
            a.plot(t, [1e3 * v for v in c[f"{tool}_{axis}"]], lw=0.9, label=f"{tool} {axis}")
        if "tcp_ref_" + axis in c:
            a.plot(t, [1e3 * v for v in c["tcp_ref_" + axis]], "k:", lw=0.9, label="set point")
        a.set_xlabel("t (s)")
        a.set_ylabel(f"tool point {axis} (mm)")
    finish(fig, ax, out, dpi=110)


def tracking(c, tool, out):
    plt = pyplot()
    t = c["t"]
    joints = [h[:-4] for h in c if h.endswith("_ref") and h[:-4] in c]
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.2))
    for axis in "xyz":
        if f"{tool}_{axis}" in c and "tcp_ref_" + axis in c:
            ax[0].plot(t, [1e6 * (a - b) for a, b in zip(c[f"{tool}_{axis}"], c["tcp_ref_" + axis])], lw=0.9,
                       label=axis)
    ax[0].set_ylabel("tool point - set point (um)")
    for j in joints:
        ax[1].plot(t, [1e3 * (a - b) for a, b in zip(c[j], c[j + "_ref"])], lw=0.9, label=j)
    ax[1].set_ylabel("joint - its set point (mrad or mm)")
    for a in ax:
        a.set_xlabel("t (s)")
    finish(fig, ax, out, dpi=110)


def tool_error_3d(c, tool, out):
    plt = pyplot()
    t = c["t"]
    fig = plt.figure(figsize=(13, 4.8))
    ax_err = fig.add_subplot(1, 2, 1)
    ax_path = fig.add_subplot(1, 2, 2, projection="3d")
    ax_err.semilogy(t, [max(e, 1e-3) for e in error_3d_um(c, tool)], lw=0.8, label="|p - p_ref|")
    ax_err.set_xlabel("t (s)")
    ax_err.set_ylabel("tool point 3-D error (um, floor 1 nm)")
    # from the set point's start, mm (absolute positions near 1 m hide a 0.1 mm error)
    start = {a: c["tcp_ref_" + a][0] for a in "xyz"}
    path = {n: [[1e3 * (v - start[a]) for v in c[f"{n}_{a}"]] for a in "xyz"] for n in (tool, "tcp_ref")}
    ax_path.plot(*path[tool], lw=0.9, label=tool)
    ax_path.plot(*path["tcp_ref"], "k:", lw=0.9, label="set point")
    ax_path.set_xlabel("x (mm)")
    ax_path.set_ylabel("y (mm)")
    ax_path.set_zlabel("z (mm)")
    ax_path.set_title("tool point and set point from the set point's start")
    finish(fig, [ax_err, ax_path], out, dpi=110)


def cutting_force(c, directory, out):
    plt = pyplot()
    t = c["t"]
    # the components and the envelope over the run; under them the components over 3 tooth passes
    # of a steady stretch, where the pulses the whole-run panels pack into a block show
    fig = plt.figure(figsize=(13, 7.4))
    grid = fig.add_gridspec(2, 2, height_ratios=[1, 0.9])
    ax = [fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])]
    zoom_ax = fig.add_subplot(grid[1, :])
    for n in force_columns(c):
        ax[0].plot(t, c[n], lw=0.6, label=n)
    ax[0].set_ylabel("cutting force on the tool (N)")
    t_f, force, label = force_envelope(c, directory)
    ax[1].plot(t_f, force, lw=0.9)
    ax[1].set_ylabel(label)
    for a in ax:
        a.set_xlabel("t (s)")
    magnitude = force_magnitude(c)
    # the period and window from |F|, drawn in black; the components in the colours of the top panel
    colours = [line.get_color() for line in ax[0].get_lines()]
    runs = [(t, magnitude, "|F|", {"color": "k"})] + [(t, c[n], n, {"color": k}) for n, k in zip(force_columns(c), colours)]
    if zoom_force(zoom_ax, runs, inset=False, what="force", compare=False):
        ax.append(zoom_ax)
    else:  # no tooth passes to count (a slot keeps cutting)
        fig.delaxes(zoom_ax)
    finish(fig, ax, out, dpi=110)


def main(directory, out_dir):
    c = columns(os.path.join(directory, "timeseries.csv"))
    if not c.get("t"):
        print(f"{directory}/timeseries.csv: no rows to plot", file=sys.stderr)
        sys.exit(2)  # bad input, as the CLI's
    os.makedirs(out_dir, exist_ok=True)
    tool = tool_frame(c)
    written = []

    def out(name):
        written.append(os.path.join(out_dir, name))
        return written[-1]

    plot_timeseries.draw(directory, out("timeseries.png"))
    if tool:
        tool_point(c, tool, out("tool_point.png"))
    if tool and has_setpoint(c):
        tracking(c, tool, out("tracking.png"))
        if spatial(c):
            tool_error_3d(c, tool, out("tool_error_3d.png"))
    if milled(c) and force_columns(c):
        cutting_force(c, directory, out("cutting_force.png"))
    surface = os.path.join(directory, "surface.csv")
    if milled(c) and os.path.exists(surface):
        plot_surface.main(surface, out("surface.png"))
    height = os.path.join(directory, "stock_height.csv")
    if os.path.exists(height):
        plot_stock_height.main(height, out("stock_height.png"))
    for path in written:
        print("wrote", path)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
