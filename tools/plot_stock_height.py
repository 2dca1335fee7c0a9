#!/usr/bin/python3
"""Plots a stock_height.csv written by a run on the dexel stock (docs/stock.md): the top of the
material over the workpiece's grid, holes through it blank."""
import sys

import numpy as np

from plot_common import finish, pyplot


def main(csv_path, png_path):
    plt = pyplot()
    data = np.genfromtxt(csv_path, delimiter=",", names=True)  # "nan" where nothing is left
    xs, ys = np.unique(data["x_m"]), np.unique(data["y_m"])
    # the file runs x fastest over the whole grid
    height = data["height_m"].reshape(len(ys), len(xs)) * 1e3
    fig, ax = plt.subplots(figsize=(9, 5))
    mesh = ax.pcolormesh(xs * 1e3, ys * 1e3, np.ma.masked_invalid(height), shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="height of the material (mm)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("machined stock: height map, %d x %d lines" % (len(xs), len(ys)))
    finish(fig, [ax], png_path, dpi=150)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
