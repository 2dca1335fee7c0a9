"""What every robomill plot does the same way: matplotlib loaded headless (or a clear message
naming the interpreter), the run's CSV read by column, and the PNG written atomically."""
import csv
import json
import math
import os
import sys


def pyplot():
    """matplotlib.pyplot on the Agg backend; without matplotlib, a message saying which Python
    ran and what to install (the build records the interpreter with matplotlib)."""
    try:
        import matplotlib
    except ImportError:
        sys.exit(f"error: {sys.executable} has no matplotlib: install python3-matplotlib (Debian) or run "
                 "the plot through `robomill plot RUN_DIR`, which uses the Python the build found")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def finish(fig, axes, path, dpi=120):
    """Grid and legend on each axis, tight layout, then the PNG written atomically (a failed run
    of a script never leaves half a picture)."""
    for ax in axes:
        ax.grid(alpha=0.3)
        # a legend the figure placed itself (outside the data, say) is kept
        if ax.get_legend() is None and ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=dpi)
    os.replace(tmp, path)
    import matplotlib.pyplot as plt
    plt.close(fig)


def columns(path):
    """A CSV with a header row as {column name: list of floats} (empty cells as NaN)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(x) if x != "" else math.nan for x in row] for row in reader]
    data = list(zip(*rows)) if rows else [() for _ in header]
    return {h: list(data[i]) for i, h in enumerate(header)}


def frames(c):
    """Output frames in the time series: names with _x and _y columns (and _z), set points excluded."""
    return [h[:-2] for h in c if h.endswith("_x") and h[:-2] + "_y" in c and not h.endswith("_ref_x")
            and h not in ("cut_x",)]


def tool_frame(c):
    """The tool point: the tcp frame when the run has it, else, for a run with a set point or a
    cut, its only output frame; else None (a plain simulation has no tool)."""
    names = frames(c)
    if "tcp" in names:
        return "tcp"
    return names[0] if len(names) == 1 and (has_setpoint(c) or milled(c)) else None


def has_setpoint(c):
    return "tcp_ref_x" in c


def milled(c):
    return "cut_x" in c


def spans(values):
    finite = [v for v in values if math.isfinite(v)]
    return max(finite) - min(finite) if finite else 0.0


def spatial(c):
    """The tool moves out of the x-y plane (or the run cut a box workpiece, cut_z): a 3-D run."""
    if "cut_z" in c:
        return True
    tool = tool_frame(c)
    zs = [c.get(n, []) for n in ((tool + "_z") if tool else "", "tcp_ref_z")]
    return any(spans(z) > 1e-9 for z in zs)


def force_columns(c):
    return [n for n in ("Fx", "Fy", "Fz") if n in c]


def summary(directory):
    path = os.path.join(directory, "summary.json")
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def spindle_speed_rpm(directory):
    """The run's spindle speed from its case file (named in summary.json), or None."""
    case = summary(directory).get("case")
    if not case:
        return None
    # the path is as simulate was given it: relative to where it ran, unknown here
    for path in (case, os.path.join(directory, "..", case), os.path.join(directory, case)):
        try:
            import tomllib
            with open(path, "rb") as f:
                rpm = tomllib.load(f).get("milling", {}).get("spindle_speed_rpm")
            return float(rpm) if rpm else None
        except ImportError:
            return None
        except (OSError, ValueError):
            continue
    return None


def peaks(t, values, window):
    """Largest value of each window of samples (one spindle revolution): the force envelope."""
    out_t, out_v = [], []
    for i in range(0, len(values) - window + 1, window):
        chunk = values[i:i + window]
        k = max(range(window), key=chunk.__getitem__)
        out_t.append(t[i + k])
        out_v.append(chunk[k])
    return out_t, out_v


def revolution_samples(t, rpm):
    """Rows per spindle revolution, or None without a speed, or with fewer than 10 rows in one
    (coarser rows alias the envelope)."""
    if not rpm or len(t) < 2 or not t[-1] > t[0]:
        return None
    n = round(60.0 / rpm / ((t[-1] - t[0]) / (len(t) - 1)))
    return n if n >= 10 else None


def tooth_entries(t, values):
    """The instants a force rises from (nearly) zero: each tooth entering a partial-immersion cut."""
    finite = [abs(v) for v in values if math.isfinite(v)]
    top = max(finite) if finite else 0.0
    if not top > 0:
        return []
    quiet = 1e-3 * top
    return [t[i] for i in range(1, len(values)) if abs(values[i - 1]) <= quiet < abs(values[i])]


def tooth_period(t, values, least=5):
    """The time between tooth passes read off the force itself, from its entries (tooth_entries):
    None with fewer than `least` (a slot keeps cutting, no entries to count)."""
    entries = tooth_entries(t, values)
    if len(entries) < least:
        return None
    gaps = sorted(b - a for a, b in zip(entries, entries[1:]))
    guess = gaps[len(gaps) // 2]
    if not guess > 0:
        return None
    # the entries fall on output rows, so their spacing is off by up to a row (2 % at 13 rows);
    # the spectrum of the whole force near that frequency resolves it to 1 / (the run's length)
    try:
        import numpy as np
    except ImportError:
        return guess
    v = np.nan_to_num(np.asarray(values, dtype=float))
    dt = (t[-1] - t[0]) / (len(t) - 1)
    n = 8 * len(v)  # zero padding: a finer grid of frequencies to pick the peak on
    power = np.abs(np.fft.rfft(v - v.mean(), n))
    freq = np.fft.rfftfreq(n, dt)
    near = (freq > 0.8 / guess) & (freq < 1.25 / guess)
    if not near.any():
        return guess
    return 1.0 / freq[near][np.argmax(power[near])]


def force_envelope(c, directory):
    """(t, |F|, label): the peak of |F| per spindle revolution when the rows resolve one, else per
    tooth pass when the force shows them (the case's speed unknown here), else |F| per row."""
    t, force = c["t"], force_magnitude(c)
    window = revolution_samples(t, spindle_speed_rpm(directory))
    if window:
        return (*peaks(t, force, window), "|F|, peak per spindle revolution (N)")
    period = tooth_period(t, force)
    window = revolution_samples(t, 60.0 / period if period else None)
    if window:
        return (*peaks(t, force, window), "|F|, peak per tooth pass (N)")
    return t, force, "|F| per output row (N)"


def steady_window(t, values, period, count=3, at=0.75):
    """(t0, t1): `count` periods of a steady stretch of the cut, centred `at` of the way from the
    first nonzero value to the end (past the entry transient); None without a period."""
    if not period or len(t) < 2:
        return None
    cutting = [t[i] for i, v in enumerate(values) if math.isfinite(v) and v != 0]
    if not cutting:
        return None
    centre = cutting[0] + at * (t[-1] - cutting[0])
    t0 = max(t[0], min(centre - 0.5 * count * period, t[-1] - count * period))
    return t0, t0 + count * period


min_rows_per_pass = 8


def zoom_force(ax, runs, count=3, inset=True, what="|F|", compare=True):
    """`count` tooth passes of a steady stretch of the cut, per output row, so the single pulses show
    that a whole-run force panel packs into a block: as an inset on the force panel `ax` (under
    its envelope, where the panel is empty), or drawn into `ax` itself. runs: (t, values, label[,
    plot keywords]);
    the period is read off the first run's force; with two runs to `compare` the title says how
    far apart they are (coincidence_note). Returns the axes drawn, or None without a period or
    with fewer than min_rows_per_pass rows per tooth pass."""
    period = next((p for p in (tooth_period(r[0], r[1]) for r in runs) if p), None)
    window = steady_window(runs[0][0], runs[0][1], period, count) if runs else None
    if not window:
        return None
    # rows too sparse to draw a pulse (a few per tooth pass) would show aliasing, not the pulses
    t0 = runs[0][0]
    row_step = (t0[-1] - t0[0]) / max(len(t0) - 1, 1)
    if period < min_rows_per_pass * row_step:
        return None
    # start just before a tooth enters, so the window holds whole pulses
    entry = next((e for e in tooth_entries(runs[0][0], runs[0][1]) if e >= window[0]), None)
    if entry is not None and entry + count * period <= runs[0][0][-1]:
        lead = 0.05 * period
        window = (entry - lead, entry - lead + count * period)
    small = 7 if inset else 9
    zoom = ax.inset_axes([0.36, 0.1, 0.6, 0.5]) if inset else ax
    shown = []
    for t, f, label, *style in runs:
        sel = [(a, b) for a, b in zip(t, f) if window[0] <= a <= window[1]]
        if sel:
            shown.append(([1e3 * (a - window[0]) for a, _ in sel], [b for _, b in sel]))
            zoom.plot(*shown[-1], ".-", ms=2.5, lw=0.9, label=label, **(style[0] if style else {}))
    title = f"zoom: {what} per output row, {count} tooth passes ({1e3 * period:.2f} ms each) from t = {window[0]:.3f} s"
    note = coincidence_note(shown, [r[2] for r in runs], "N") if compare and len(shown) == 2 == len(runs) else None
    zoom.set_title(title + ("; " + note if note else ""), fontsize=small)
    zoom.set_xlabel(f"t - {window[0]:.3f} s (ms)", fontsize=small, labelpad=1)
    if not inset:
        zoom.set_ylabel(f"{what} (N)")
    zoom.tick_params(labelsize=small)
    zoom.grid(alpha=0.3)
    return zoom


def coincidence(runs):
    """max |b - a| of two curves (t, values) over their common span, b interpolated onto a's
    abscissae, and that as a fraction of a's range: (max_difference, fraction), or None when they
    do not overlap."""
    (ta, a), (tb, b) = runs
    pts = sorted((x, y) for x, y in zip(tb, b) if math.isfinite(x) and math.isfinite(y))
    if len(pts) < 2:
        return None
    xs = [x for x, _ in pts]
    import bisect
    worst, span = None, spans(a)
    for x, y in zip(ta, a):
        if not (math.isfinite(x) and math.isfinite(y)) or x < xs[0] or x > xs[-1]:
            continue
        k = min(max(bisect.bisect_left(xs, x), 1), len(xs) - 1)
        (x0, y0), (x1, y1) = pts[k - 1], pts[k]
        yb = y0 if x1 == x0 else y0 + (y1 - y0) * (x - x0) / (x1 - x0)
        d = abs(yb - y)
        worst = d if worst is None else max(worst, d)
    if worst is None:
        return None
    return worst, (worst / span if span > 0 else math.inf)


def coincidence_note(runs, labels, unit, within=0.01):
    """A panel title saying how far the second curve is from the first: that they coincide (one
    hides the other) when it is under `within` of the range, else the largest difference."""
    found = coincidence(runs)
    if found is None:
        return None
    worst, fraction = found
    if fraction < within:
        return f"{labels[0]} lies under {labels[1]}: {labels[1]} - {labels[0]} within ±{worst:.2g} {unit}"
    return f"{labels[1]} - {labels[0]}: largest |difference| {worst:.2g} {unit} ({100 * fraction:.0f} % of the range)"


def lobe_found(rows):
    """The lobe to draw from `robomill stability`'s rows of one pose, sorted by speed: runs of
    consecutive speeds where a boundary was found below the search cap (bifurcation flip or hopf),
    as lists of (rpm, depth m), and the speeds where none was (bifurcation none: stable up to the
    cap, which is no boundary) or the tool does not cut. A run breaks at each speed without one,
    so no line bridges a gap or sits at the cap."""
    runs, none = [], []
    current = []
    for r in sorted(rows, key=lambda r: float(r["spindle_speed_rpm"])):
        rpm = float(r["spindle_speed_rpm"])
        if r["bifurcation"] in ("none", "no_cut") or not math.isfinite(float(r["critical_depth_m"])):
            none.append(rpm)
            if current:
                runs.append(current)
            current = []
        else:
            current.append((rpm, float(r["critical_depth_m"])))
    if current:
        runs.append(current)
    return runs, none


def error_3d_um(c, tool="tcp"):
    """|p - p_ref| of the tool point, um, per row."""
    return [1e6 * math.sqrt(sum((c[f"{tool}_{a}"][i] - c["tcp_ref_" + a][i]) ** 2 for a in "xyz"))
            for i in range(len(c["t"]))]


def force_magnitude(c):
    return [math.sqrt(sum(c[n][i] ** 2 for n in force_columns(c))) for i in range(len(c["t"]))]


def wall(path, radius, x_end):
    """Points of the machined wall left behind the tool (y near -R, 0 < x < the tool's last x),
    as (x mm, y + R um): the paper's planar rectangle cut along its top edge."""
    pts = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            x, y = float(row["x_m"]), float(row["y_m"])
            if row["disc"] == "0" and 0 < x < x_end and abs(y + radius) < radius:
                pts.append((1e3 * x, 1e6 * (y + radius)))
    pts.sort()
    return pts


def outline(path):
    """The chains of the top layer (the highest disc index), closed, as lists of (x mm, y mm)."""
    chains, top = {}, -1
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            disc = int(row["disc"])
            top = max(top, disc)
            chains.setdefault((disc, row["chain"]), []).append((1e3 * float(row["x_m"]), 1e3 * float(row["y_m"])))
    return [pts + pts[:1] for (disc, _), pts in chains.items() if disc == top]
