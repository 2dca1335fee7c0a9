#!/usr/bin/env python3
"""Compares an output frame of two robomill runs (e.g. rigid vs flexible links), as the seed's Figs. 11-12.

usage: plot_compare.py FRAME DIR_A LABEL_A DIR_B LABEL_B OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def load(directory, frame):
    with open(f"{directory}/timeseries.csv") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = [[float(x) for x in r] for r in rows[1:]]
    col = {h: i for i, h in enumerate(header)}
    return ([r[col["t"]] for r in data], [r[col[frame + "_x"]] for r in data], [r[col[frame + "_y"]] for r in data])


def main(frame, dir_a, label_a, dir_b, label_b, out):
    ta, xa, ya = load(dir_a, frame)
    tb, xb, yb = load(dir_b, frame)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for ax, (a, b, name) in zip(axes[:2], ((xa, xb, "x"), (ya, yb, "y"))):
        ax.plot(ta, a, label=label_a)
        ax.plot(tb, b, "--", label=label_b)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{frame} {name} [m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    n = min(len(ta), len(tb))
    axes[2].plot(ta[:n], [1e3 * (xb[i] - xa[i]) for i in range(n)], label="x")
    axes[2].plot(ta[:n], [1e3 * (yb[i] - ya[i]) for i in range(n)], label="y")
    axes[2].set_xlabel("t [s]")
    axes[2].set_ylabel(f"{label_b} - {label_a} [mm]")
    axes[2].grid(True, alpha=0.3)
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(*sys.argv[1:7])
