"""The measures tools/paper_report.py states: read off run files (timeseries.csv, summary.json,
surface.csv, lobes.csv, sweep.csv) and the model (`robomill inspect`, `robomill modes`). Every
function returns numbers; the report formats them. Nothing here is a result typed in."""
import csv
import json
import math
import os
import subprocess

from plot_common import columns, summary, wall

try:
    import tomllib
except ImportError:  # Python < 3.11: the case values are then not read
    tomllib = None


class Run:
    def __init__(self, directory):
        self.dir = directory
        path = os.path.join(directory, "timeseries.csv")
        self.ok = os.path.exists(path)
        self.c = columns(path) if self.ok else {}
        self.s = summary(directory)

    def t(self):
        return self.c["t"]

    def error(self, axis):
        return [a - b for a, b in zip(self.c["tcp_" + axis], self.c["tcp_ref_" + axis])]

    def force(self):
        c = self.c
        return [math.sqrt(c["Fx"][i] ** 2 + c["Fy"][i] ** 2 + c["Fz"][i] ** 2) for i in range(len(c["t"]))]


def mean(v):
    return sum(v) / len(v) if v else math.nan


def rows_between(t, values, t0, t1=math.inf):
    return [v for s, v in zip(t, values) if t0 <= s <= t1]


def slope(t, v):
    """Least-squares slope of v against t."""
    if len(t) < 2:
        return math.nan
    mt, mv = mean(t), mean(v)
    den = sum((a - mt) ** 2 for a in t)
    return sum((a - mt) * (b - mv) for a, b in zip(t, v)) / den if den > 0 else math.nan


def load_case(path):
    if tomllib is None:
        return {}
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError:
        return {}


def case_value(cases, name, *keys):
    node = load_case(os.path.join(cases, name))
    for k in keys:
        if not isinstance(node, dict) or k not in node:
            return None
        node = node[k]
    return node


def revolutions(run, rpm, t0, t1=math.inf):
    """Per spindle revolution from t0 (whole revolutions only, the last partial one left out):
    (peak |F|, mean |F|, rows with |F| > 0)."""
    t, force = run.t(), run.force()
    period = 60.0 / rpm
    out, cur, edge = [], [], None
    for s, f in zip(t, force):
        if s < t0 or s > t1:
            continue
        k = math.floor((s - t0) / period + 1e-9)
        if edge is None:
            edge = k
        if k != edge:
            out.append((max(cur), mean(cur), sum(1 for v in cur if v > 0)))
            cur, edge = [], k
        cur.append(f)
    return out


def first_contact(run):
    for s, h in zip(run.t(), run.c.get("chip_thickness_max", [])):
        if h > 0:
            return s
    return math.nan


def full_cut_start(run):
    """The first row at which the tool's centre has passed the workpiece's edge (cut_x >= 0)."""
    for s, x in zip(run.t(), run.c.get("cut_x", [])):
        if x >= 0:
            return s
    return math.nan


def radial_immersion(run, radius, at=-1):
    """Fraction of the diameter in the material at a row: the workpiece's top edge at y = 0 in
    workpiece coordinates (cut_y), the material below it: 0.5 is the paper's half immersion, 1 a slot."""
    y = run.c["cut_y"][at]
    return min(max((radius - y) / (2 * radius), 0.0), 1.0)


def wall_measures(run, radius, window=0.5):
    """The machined wall (y = -R behind the tool, the middle of the cut: entry and the last tool
    radius left out), in um: peak-to-valley about a running mean over +-window mm of x (the
    earlier measure), the same without the points within a window of either end (where the mean
    is one-sided), and about a straight line (detrended); and the mean |deviation| about that line.
    NaNs without a wall there (the tool left y = -R)."""
    path = os.path.join(run.dir, "surface.csv")
    nan = (math.nan,) * 4
    if not os.path.exists(path):
        return nan
    x_end = run.c["cut_x"][-1] - radius
    pts = [(x, y) for x, y in wall(path, radius, x_end) if x > 1e3 * radius]  # mm, um
    if len(pts) < 10:
        return nan
    residual, lo, hi, total = [], 0, 0, 0.0
    for x, y in pts:  # running mean (points sorted by x)
        while hi < len(pts) and pts[hi][0] <= x + window:
            total += pts[hi][1]
            hi += 1
        while pts[lo][0] < x - window:
            total -= pts[lo][1]
            lo += 1
        residual.append(y - total / (hi - lo))
    x0, x1 = pts[0][0] + window, pts[-1][0] - window
    inner = [r for (x, _), r in zip(pts, residual) if x0 <= x <= x1]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    b = slope(xs, ys)
    a = mean(ys) - b * mean(xs)
    line = [y - (a + b * x) for x, y in pts]
    return (max(residual) - min(residual), (max(inner) - min(inner)) if inner else math.nan,
            max(line) - min(line), mean([abs(v) for v in line]))


def path_deviation(run, reference):
    """Largest distance (m) between the tool point of `run` and that of `reference` at the rows
    they share (times to 1 us), and when."""
    ref = {round(t * 1e6): (x, y) for t, x, y in zip(reference.t(), reference.c["tcp_x"], reference.c["tcp_y"])}
    worst, at = 0.0, math.nan
    for t, x, y in zip(run.t(), run.c["tcp_x"], run.c["tcp_y"]):
        r = ref.get(round(t * 1e6))
        if r is not None:
            d = math.hypot(x - r[0], y - r[1])
            if d > worst:
                worst, at = d, t
    return worst, at


# --- the model ------------------------------------------------------------------------------

def inspect(robomill, model, q=None, sets=()):
    cmd = [robomill, "inspect", model]
    if q is not None:
        cmd += ["--q", ",".join(repr(v) for v in q)]
    for s in sets:
        cmd += ["--set", s]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def model_spec(source, name):
    with open(os.path.join(source, "models", name + ".toml"), "rb") as f:
        return tomllib.load(f)


def joint_crossovers(inertia, par, gains):
    """The gain crossover (Hz) of each joint's open loop C(s) G(s): G = U -> q of the DC motor on
    the inertia J the joint sees with the others held (Eq. 8: J s^2 q = Km/Ra (U - Kb s q)), C the
    case's PID with its filtered derivative; |C G| = 1 bracketed on a log grid, then bisected."""
    km, kb, ra = par["Km"], par["Kb"], par["Ra"]
    out = []
    for j, J in enumerate(inertia):
        kp, ki, kd, fc = (gains[k][j] for k in ("kp", "ki", "kd", "derivative_cutoff"))
        tf = 1.0 / (2 * math.pi * fc) if fc > 0 else 0.0

        def mag(w):
            s = 1j * w
            c = kp + ki / s + kd * s / (tf * s + 1)
            g = (km / ra) / (s * (J * s + km * kb / ra))
            return abs(c * g)
        grid = [10 ** (-4 + 0.01 * i) for i in range(801)]  # rad/s, 1e-4 to 1e4
        hit = next((i for i in range(800) if mag(grid[i]) >= 1 > mag(grid[i + 1])), None)
        if hit is None:
            out.append(math.nan)
            continue
        a, b = grid[hit], grid[hit + 1]
        for _ in range(60):
            m = math.sqrt(a * b)
            a, b = (m, b) if mag(m) >= 1 else (a, m)
        out.append(math.sqrt(a * b) / (2 * math.pi))
    return out


def task_stiffness(jacobian, joint_stiffness):
    """The tool point's in-plane stiffness (N/m, the eigenvalues and the y-y value) of joint
    springs k_j seen through the planar Jacobian (rows x, y, rz), its rotation left free: the
    inverse of the x-y block of J K^-1 J^T."""
    rows = [jacobian[0], jacobian[1], jacobian[5]]
    c = [[sum(rows[a][j] * rows[b][j] / joint_stiffness[j] for j in range(3)) for b in range(3)] for a in range(3)]
    det = c[0][0] * c[1][1] - c[0][1] * c[1][0]
    k = [[c[1][1] / det, -c[0][1] / det], [-c[1][0] / det, c[0][0] / det]]
    tr, dk = k[0][0] + k[1][1], k[0][0] * k[1][1] - k[0][1] * k[1][0]
    disc = math.sqrt(max(tr * tr / 4 - dk, 0.0))
    return tr / 2 - disc, tr / 2 + disc, k[1][1]


def modes(robomill, model, clamp=None, frame="tcp"):
    cmd = [robomill, "modes", model, "--frame", frame]
    if clamp:
        cmd += ["--clamp", clamp]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def first_in_plane(m):
    """The lowest mode above 0 Hz whose tool-point motion is in the cutting plane."""
    return min((p["frequency_hz"] for p in m["tool_point_modes"] if p["cutting_plane"] == "in" and p["frequency_hz"] > 0),
               default=math.nan)


def static_compliance(m, axis):
    """The tool point's static compliance (m/N) along an axis (0 x, 1 y) from mass-normalized
    modes: sum of motion^2 / omega^2 (complete over the coordinates not clamped)."""
    return sum(p["motion_m"][axis] ** 2 / (2 * math.pi * p["frequency_hz"]) ** 2
               for p in m["tool_point_modes"] if p["frequency_hz"] > 0)


def section_consistency(par):
    """Appendix A's links as steel square sections: for each, the side from the mass (m / (rho L)
    = a^2) and from the second moment (a^4 / 12 = I), and the mass that I implies."""
    out = []
    rho = par["rho"]
    for i in (1, 2, 3):
        L, m, iyy, izz = par[f"L{i}"], par[f"m{i}"], par[f"Iyy{i}"], par[f"Izz{i}"]
        a_mass = math.sqrt(m / (rho * L))
        a_inertia = (12 * iyy) ** 0.25
        out.append(dict(link=i, L=L, m=m, a_mass=a_mass, a_inertia=a_inertia, m_from_inertia=rho * L * a_inertia ** 2,
                        i_from_mass=a_mass ** 4 / 12, square=iyy == izz, iyy=iyy))
    return out


def lobes(path):
    """robomill stability's lobes.csv, pose 0: [(rpm, depth m, bifurcation)]."""
    if not os.path.exists(path):
        return []
    return [(float(r["spindle_speed_rpm"]), float(r["critical_depth_m"]), r["bifurcation"])
            for r in csv.DictReader(open(path)) if r["pose"] == "0"]


def sweep_rows(path):
    return list(csv.DictReader(open(path))) if os.path.exists(path) else []
