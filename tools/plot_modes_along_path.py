#!/usr/bin/python3
"""Draws the first modes along a robot case's path, as `robomill modes CASE --along-path N` writes
them (modes_along_path.csv): the frequencies with the motor sides clamped (lines) and with the
controller closed (markers) against the distance along the path, and the tool-point static
stiffness along x, y, z (a force along one axis alone, N/um).

usage: plot_modes_along_path.py MODES_ALONG_PATH.csv OUT.png [TITLE]
The PNG is written to a temporary file and renamed, so a reader never sees half a picture.
"""
import csv
import math
import os
import sys


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    csv_path, png_path = argv[1], argv[2]
    title = argv[3] if len(argv) > 3 else os.path.basename(csv_path)

    from plot_common import pyplot

    plt = pyplot()
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"{csv_path}: no data", file=sys.stderr)
        return 1
    p = [(float(r["x_m"]), float(r["y_m"]), float(r["z_m"])) for r in rows]
    s = [0.0]
    for a, b in zip(p, p[1:]):
        s.append(s[-1] + 1e3 * math.dist(a, b))  # mm along the path
    fig, (ax_f, ax_k) = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5))
    k = 1
    while f"clamped_{k}_hz" in rows[0]:
        line = None
        clamped = [float(r[f"clamped_{k}_hz"]) for r in rows]
        if not all(math.isnan(v) for v in clamped):
            (line,) = ax_f.plot(s, clamped, "-", label=f"mode {k}, motors clamped")
        loop = [float(r[f"loop_{k}_hz"]) for r in rows]
        ax_f.plot(s, loop, "o", color=line.get_color() if line else None, mfc="none",
                  label=f"mode {k}, controller closed")
        k += 1
    ax_f.set_ylabel("frequency [Hz]")
    ax_f.set_title(title + ": first modes along the path")
    ax_f.grid(True, alpha=0.3)
    ax_f.legend(fontsize=8, ncol=2)
    for axis, style in (("x", "-"), ("y", "--"), ("z", ":")):
        ax_k.plot(s, [float(r[f"loop_k{axis}_n_per_um"]) for r in rows], style, label=f"force along {axis}")
    ax_k.axhspan(0.5, 1.0, color="0.85", label="robots, published (0.5-1 N/um)")
    ax_k.set_ylabel("tool-point stiffness [N/um]")
    ax_k.set_xlabel("distance along the path [mm]")
    ax_k.grid(True, alpha=0.3)
    ax_k.legend(fontsize=8)
    fig.tight_layout()
    tmp = png_path + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, png_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
