"""Writes a synthesized tool-point FRF (3 x 3 receptance, m/N) from a modal set, with noise.

Usage: synthesize_frf.py CASE.toml OUT.csv [--band A:B:STEP] [--noise FRACTION] [--seed N]

The modal set is the case's [dynamics] modes list (frequency, damping_ratio, stiffness or mass,
direction): H(w) = sum_r d_r d_r^T / (k_r - m_r w^2 + i c_r w). Each entry gets complex Gaussian
noise of standard deviation FRACTION times that entry's peak magnitude over the band (default 0.01,
seed 21), as an impact test's FRF carries. The file says in its header that it is synthesized and
from which case.
"""
import argparse
import tomllib

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("out")
    ap.add_argument("--band", default="5:300:0.25")
    ap.add_argument("--noise", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=21)
    a = ap.parse_args()
    with open(a.case, "rb") as f:
        case = tomllib.load(f)
    lo, hi, step = (float(v) for v in a.band.split(":"))
    f = np.arange(lo, hi + step / 2, step)
    w = 2 * np.pi * f
    H = np.zeros((len(f), 3, 3), complex)
    for m in case["dynamics"]["modes"]:
        wn = 2 * np.pi * m["frequency"]
        k = m["stiffness"] if "stiffness" in m else m["mass"] * wn**2
        mass = k / wn**2
        c = 2 * m["damping_ratio"] * mass * wn
        d = np.array(m["direction"], float)
        d /= np.linalg.norm(d)
        H += np.outer(d, d)[None] / (k - mass * w**2 + 1j * c * w)[:, None, None]
    rng = np.random.default_rng(a.seed)
    peak = np.abs(H).max(axis=0)
    H += a.noise * peak[None] / np.sqrt(2) * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape))
    names = ["frequency_hz"]
    for r in "xyz":
        for c in "xyz":
            names += [f"{r}{c}_re", f"{r}{c}_im"]
    with open(a.out, "w") as out:
        out.write(f"# SYNTHESIZED, not measured: the receptance of the [dynamics] modes of {a.case}\n")
        out.write(f"# with complex Gaussian noise of {a.noise:g} x each entry's peak (seed {a.seed}), m/N\n")
        out.write(",".join(names) + "\n")
        for i in range(len(f)):
            row = [f"{f[i]:.6g}"]
            for r in range(3):
                for c in range(3):
                    row += [f"{H[i, r, c].real:.6e}", f"{H[i, r, c].imag:.6e}"]
            out.write(",".join(row) + "\n")


if __name__ == "__main__":
    main()
