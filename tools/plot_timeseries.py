#!/usr/bin/env python3
"""Plots a robomill timeseries.csv: coordinates against time, and each output frame's path.

usage: plot_timeseries.py DIR   (reads DIR/timeseries.csv, writes DIR/timeseries.png)
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main(directory):
    with open(f"{directory}/timeseries.csv") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], [[float(x) for x in r] for r in rows[1:]]
    cols = {name: [r[i] for r in data] for i, name in enumerate(header)}
    t = cols["t"]
    frames = sorted({h[:-2] for h in header if h.endswith("_x") and h[:-2] + "_y" in cols})
    coords = [h for h in header[1:] if not h.endswith("_dot") and not any(h.startswith(fr + "_") for fr in frames)]
    coords = [c for c in coords if c + "_dot" in cols]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for c in coords:
        axes[0].plot(t, cols[c], label=c)
    axes[0].set_xlabel("t [s]")
    axes[0].set_ylabel("coordinate [rad or m]")
    axes[0].legend(fontsize=8)
    axes[0].grid(True, alpha=0.3)
    for fr in frames:
        axes[1].plot(cols[fr + "_x"], cols[fr + "_y"], label=fr)
        axes[1].plot(cols[fr + "_x"][0], cols[fr + "_y"][0], "o", color="k")
    axes[1].set_xlabel("x [m]")
    axes[1].set_ylabel("y [m]")
    axes[1].set_aspect("equal", adjustable="datalim")
    axes[1].legend(fontsize=8)
    axes[1].grid(True, alpha=0.3)
    axes[1].set_title("output frame paths (dot: start)")
    fig.tight_layout()
    fig.savefig(f"{directory}/timeseries.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1])
