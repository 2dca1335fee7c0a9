#!/usr/bin/python3
"""Draws a chatter map from a `robomill sweep` over two keys: each run a dot, stable or chatter,
coloured by its peak cutting force (a stability chart when the keys are speed and depth).

usage: plot_sweep.py SWEEP.csv OUT.png [X_KEY Y_KEY] [--lobes LOBES.csv]   (default: the first two varied keys)
--lobes overlays the first pose's lobe of `robomill stability` (speed in rpm, depth in m), drawn
only where a boundary was found below its search cap.
The title names the swept case and the keys held at one value (from sweep.json beside SWEEP.csv);
the case's own point (its values of the two keys) is marked, as "the paper's" for a case of cases/paper/.
"""
import csv
import json
import os
import sys

from plot_common import finish, lobe_found, pyplot

FIXED = {"run", "status", "end_time_s", "wall_time_s", "message"}
# keys with a reader's name and the unit they are drawn in: (label, factor from SI)
AXES = {"milling.spindle_speed_rpm": ("spindle speed (rpm)", 1.0), "milling.axial_depth": ("axial depth (mm)", 1e3),
        "milling.feed_per_tooth": ("feed per tooth (mm)", 1e3), "milling.radial_depth": ("radial depth (mm)", 1e3)}


def axis(key):
    return AXES.get(key, (key, 1.0))


def sweep_case(path):
    """(case path as the sweep was given it, {key: value} of the axes with one value) from sweep.json."""
    try:
        with open(os.path.join(os.path.dirname(os.path.abspath(path)), "sweep.json")) as f:
            meta = json.load(f)
    except (OSError, ValueError):
        return None, {}
    held = {a["key"]: a["values"][0] for a in meta.get("axes", []) if len(a.get("values", [])) == 1}
    return meta.get("case"), held


def case_title(case):
    """The case as a reader finds it in the project (from its cases/ folder on), and the first
    clause of its opening comment (what the case is: up to the first '(' or '.')."""
    if not case:
        return None, None
    parts = os.path.normpath(case).split(os.sep)
    shown = os.path.join(*parts[parts.index("cases"):]) if "cases" in parts else os.path.basename(case)
    about = None
    try:
        lines = []
        with open(case) as f:
            for line in f:
                if not line.startswith("#"):
                    break
                lines.append(line.lstrip("# ").strip())
        text = " ".join(lines)
        cut = min((i for i in (text.find("("), text.find(". ")) if i >= 0), default=len(text))
        about = text[:cut].strip().rstrip(".,;:") or None
    except OSError:
        pass
    return shown, about


def case_point(case, xkey, ykey):
    """The case's own values of the two keys (dotted TOML keys), or None."""
    try:
        import tomllib
        with open(case, "rb") as f:
            doc = tomllib.load(f)
    except (ImportError, OSError, ValueError, TypeError):
        return None

    def get(key):
        node = doc
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                return None
            node = node[part]
        return float(node) if isinstance(node, (int, float)) else None
    x, y = get(xkey), get(ykey)
    return (x, y) if x is not None and y is not None else None


def main(path, out, xkey=None, ykey=None, lobes=None):
    plt = pyplot()
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    case, held = sweep_case(path)
    # the keys come first in the CSV, up to the first result column (status); one value is held
    inputs = list(rows[0])[1:list(rows[0]).index("status")] if "status" in rows[0] else []
    held.update({k: float(rows[0][k]) for k in inputs if len({r[k] for r in rows}) == 1 and k not in held})
    varied = [k for k in inputs if k not in held]
    keys = (varied if len(varied) >= 2 else [k for k in rows[0] if k not in FIXED])[:2]
    xkey, ykey = xkey or keys[0], ykey or keys[1]
    (xlabel, fx), (ylabel, fy) = axis(xkey), axis(ykey)
    fig, ax = plt.subplots(figsize=(9, 6.5))
    for verdict, marker, label in (("0", "o", "stable"), ("1", "x", "chatter")):
        sel = [r for r in rows if r.get("chatter") == verdict]
        if sel:
            sc = ax.scatter([fx * float(r[xkey]) for r in sel], [fy * float(r[ykey]) for r in sel], marker=marker,
                            c=[float(r["peak_cutting_force_N"] or 0) for r in sel], cmap="viridis", label=label)
    if "sc" in locals():
        fig.colorbar(sc, ax=ax, label="peak cutting force (N)")
    failed = [r for r in rows if r["status"] != "complete"]
    if failed:
        ax.scatter([fx * float(r[xkey]) for r in failed], [fy * float(r[ykey]) for r in failed], marker="s",
                   facecolors="none", edgecolors="r", label="stopped early")
    if lobes:
        with open(lobes, newline="") as f:
            pose = [r for r in csv.DictReader(f) if r["pose"] == "0"]
        found, _ = lobe_found(pose)
        # where it is stable up to the largest depth asked for there is no boundary to draw
        caps = [float(r["critical_depth_m"]) for r in pose if r["bifurcation"] == "none"]
        label = "lobe of the linearized robot (robomill stability)"
        if caps:
            label += f";\nno boundary below {1e3 * max(caps):.3g} mm at {len(caps)} of its {len(pose)} speeds"
        for j, run in enumerate(found):
            ax.plot([s for s, _ in run], [fy * d for _, d in run], "-", color="tab:red", lw=1.2,
                    label=label if j == 0 else None)
    point = case_point(case, xkey, ykey) if case else None
    shown, about = case_title(case)
    if point:
        paper = shown and shown.split(os.sep)[:2] == ["cases", "paper"]
        px, py = fx * point[0], fy * point[1]
        ax.plot([px], [py], "*", ms=14, color="tab:red", mec="k", zorder=5,
                label="the paper's operating point" if paper else "the case's own point")
        ax.annotate(f"{'the paper' if paper else 'the case'}: {px:.4g} rpm, {py:.3g} mm" if xkey in AXES and ykey in AXES
                    else f"{px:.4g}, {py:.3g}", (px, py), xytext=(12, 0), textcoords="offset points", fontsize=9, va="center",
                    bbox=dict(boxstyle="round", fc="white", alpha=0.85))
    ax.set_ylim(bottom=0, top=max(fy * float(r[ykey]) for r in rows) * 1.05)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    title = "chatter map" + (f" of {shown}" if shown else f" ({os.path.basename(os.path.dirname(os.path.abspath(path)))})")
    held_text = [f"{v:g} steps per revolution" if k.endswith("steps_per_revolution")
                 else f"{k.split('.')[-1].replace('_', ' ')} = {v:g}" for k, v in held.items()]
    import textwrap
    lines = [", ".join([title] + held_text)] + (textwrap.wrap(about, 110) if about else [])
    ax.set_title("\n".join(lines), fontsize=10)
    ax.grid(alpha=0.3)
    # the legend under the axes, off the cells
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=8, frameon=False)
    finish(fig, [ax], out, dpi=130)


if __name__ == "__main__":
    args = sys.argv[1:]
    lobes = None
    if "--lobes" in args:
        i = args.index("--lobes")
        if i + 1 >= len(args):
            sys.exit(__doc__)
        lobes = args[i + 1]
        del args[i:i + 2]
    if len(args) not in (2, 4):
        sys.exit(__doc__)
    main(*args, lobes=lobes)
