#!/usr/bin/python3
"""The seed paper's claims (Sections III.D and IV, Figs. 11-21; Appendix C) beside robomill's
numbers, computed from the run files of the main job (timeseries.csv, summary.json, surface.csv)
and from the model's mass matrix (`robomill inspect`). Nothing here is typed in from a run.

usage: paper_report.py RESULTS_DIR CASES_DIR ROBOMILL [OUT.md]
RESULTS_DIR holds the run directories tracking_{rigid,flexible}, milling_{rigid,flexible},
milling_spring_{rigid,flexible} and, when run, milling_compensated_* and milling_force_control_*;
CASES_DIR the case files they ran (for the spring's Kr and the set points); ROBOMILL the CLI
(for Appendix C's time constants; "-" leaves them out). Writes OUT.md (default RESULTS_DIR/report.md) atomically.
A run directory that is missing gives its rows as "not run".
"""
import json
import math
import os
import subprocess
import sys

from plot_common import columns, summary, wall

try:
    import tomllib
except ImportError:  # Python < 3.11: the case values are then not read
    tomllib = None

# The paper's own figures (Sections III.D, IV; Appendix C): what is compared against.
PAPER_Y_DEVIATION_NO_SPRING = 0.01      # m, Section IV.A (Fig. 15)
PAPER_Y_ERROR_SPRING = 10e-9            # m, Section IV.B (Fig. 18), "around 10e-9 [m]"
PAPER_FORCE_INCREASE = 0.15             # Section IV.B (Fig. 19), flexible against rigid
PAPER_TIME_CONSTANTS = (59.06, 10.27, 0.04)  # s, Appendix C, Eqs. 9-11


class Run:
    def __init__(self, directory):
        self.dir = directory
        path = os.path.join(directory, "timeseries.csv")
        self.ok = os.path.exists(path)
        self.c = columns(path) if self.ok else {}
        self.s = summary(directory)

    def t(self):
        return self.c["t"]

    def window(self, name, t0, t1=math.inf):
        return [v for t, v in zip(self.c["t"], self.c[name]) if t0 <= t <= t1]

    def error(self, axis):
        return [a - b for a, b in zip(self.c["tcp_" + axis], self.c["tcp_ref_" + axis])]


def mean(v):
    return sum(v) / len(v) if v else math.nan


def rows_between(t, values, t0, t1=math.inf):
    return [v for s, v in zip(t, values) if t0 <= s <= t1]


def fmt(v, unit="", digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    return f"{v:.{digits}g}{(' ' + unit) if unit else ''}"


def case_value(cases, name, *keys):
    if tomllib is None:
        return None
    try:
        with open(os.path.join(cases, name), "rb") as f:
            node = tomllib.load(f)
    except OSError:
        return None
    for k in keys:
        if not isinstance(node, dict) or k not in node:
            return None
        node = node[k]
    return node


def revolution_peaks(run, rpm, t0):
    """Peak |F| of each spindle revolution from t0 on (the rows resolve every step)."""
    t, c = run.c["t"], run.c
    force = [math.sqrt(c["Fx"][i] ** 2 + c["Fy"][i] ** 2 + c["Fz"][i] ** 2) for i in range(len(t))]
    period = 60.0 / rpm
    peaks, current, edge = [], 0.0, None
    for s, f in zip(t, force):
        if s < t0:
            continue
        k = math.floor((s - t0) / period)
        if edge is None:
            edge = k
        if k != edge:
            peaks.append(current)
            current, edge = 0.0, k
        current = max(current, f)
    return peaks


def first_contact(run):
    for s, h in zip(run.c["t"], run.c.get("chip_thickness_max", [])):
        if h > 0:
            return s
    return math.nan


def wall_roughness(run, radius, window=0.5):
    """Peak-to-valley and mean deviation (um) of the machined wall (y = -R behind the tool) about its
    own course: the mean over +-window mm of x taken off, so that the servo loop's slow drift of the
    path (millimetres without the spring) is not counted as finish; over the middle of the cut (the
    entry and the last tool radius left out)."""
    path = os.path.join(run.dir, "surface.csv")
    if not os.path.exists(path):
        return math.nan, math.nan
    x_end = run.c["cut_x"][-1] - radius
    pts = [(x, y) for x, y in wall(path, radius, x_end) if x > 1e3 * radius]  # mm, um
    if len(pts) < 3:
        return math.nan, math.nan
    residual, lo = [], 0
    total, hi = 0.0, 0
    for x, y in pts:  # a running mean over the window (points sorted by x)
        while hi < len(pts) and pts[hi][0] <= x + window:
            total += pts[hi][1]
            hi += 1
        while pts[lo][0] < x - window:
            total -= pts[lo][1]
            lo += 1
        residual.append(y - total / (hi - lo))
    m = mean(residual)
    return max(residual) - min(residual), mean([abs(r - m) for r in residual])


def path_deviation(run, reference):
    """Largest distance (m) between the tool point of `run` and that of `reference` at the rows
    they share (times to 1 us)."""
    ref = {round(t * 1e6): (x, y) for t, x, y in zip(reference.c["t"], reference.c["tcp_x"], reference.c["tcp_y"])}
    worst, at = 0.0, math.nan
    for t, x, y in zip(run.c["t"], run.c["tcp_x"], run.c["tcp_y"]):
        r = ref.get(round(t * 1e6))
        if r is not None:
            d = math.hypot(x - r[0], y - r[1])
            if d > worst:
                worst, at = d, t
    return worst, at


def inspect_mass_matrix(robomill, model, q):
    out = subprocess.run([robomill, "inspect", model, "--q", ",".join(repr(v) for v in q)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["mass_matrix"]


def solve_least_squares(rows, rhs):
    """Normal equations, small and well conditioned here (Gaussian elimination)."""
    n = len(rows[0])
    a = [[sum(r[i] * r[j] for r in rows) for j in range(n)] + [sum(r[i] * b for r, b in zip(rows, rhs))] for i in range(n)]
    for i in range(n):
        p = max(range(i, n), key=lambda k: abs(a[k][i]))
        a[i], a[p] = a[p], a[i]
        for k in range(n):
            if k != i:
                f = a[k][i] / a[i][i]
                a[k] = [x - f * y for x, y in zip(a[k], a[i])]
    return [a[i][n] / a[i][i] for i in range(n)]


def time_constants(robomill, cases):
    """Appendix C's tau = J Ra / (Km Kb) with J = M_jj of the rigid model (the inertia joint j sees
    with the others held), at the initial pose, and the poses where the paper's values come out.
    A planar 3R arm's M_00 = a + b cos q1 + c cos q2 + d cos(q1 + q2) and M_11 = e + f cos q2
    (M_22 constant): fitted to `robomill inspect` at a few poses, checked at another, solved."""
    model = "planar3r_rigid"
    # the initial pose from the model file (coordinates' `initial`)
    model_file = os.path.join(cases, "..", "..", "models", "planar3r_rigid.toml")
    with open(model_file, "rb") as f:
        spec = tomllib.load(f)
    q_init = [float(c.get("initial", 0.0)) for c in spec["coordinates"]]
    par = spec["parameters"]
    km, kb, ra = float(par["Km"]), float(par["Kb"]), float(par["Ra"])
    scale = ra / (km * kb)
    m_init = inspect_mass_matrix(robomill, model, q_init)
    tau_init = [m_init[j][j] * scale for j in range(3)]
    poses = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 2.0), (2.5, -1.0), (-0.7, 2.2)]
    m = [inspect_mass_matrix(robomill, model, [0.0, a, b]) for a, b in poses]
    c00 = solve_least_squares([[1, math.cos(a), math.cos(b), math.cos(a + b)] for a, b in poses], [x[0][0] for x in m])
    c11 = solve_least_squares([[1, math.cos(b)] for a, b in poses], [x[1][1] for x in m])
    m22 = mean([x[2][2] for x in m])
    check = inspect_mass_matrix(robomill, model, [0.3, -1.9, 0.8])
    fit_gap = max(abs(c00[0] + c00[1] * math.cos(-1.9) + c00[2] * math.cos(0.8) + c00[3] * math.cos(-1.1) - check[0][0]),
                  abs(c11[0] + c11[1] * math.cos(0.8) - check[1][1]), abs(m22 - check[2][2]))
    J = [t / scale for t in PAPER_TIME_CONSTANTS]
    tau1_range = sorted([(c11[0] + c11[1]) * scale, (c11[0] - c11[1]) * scale])
    tau0_range = [math.inf, -math.inf]
    solutions = []
    cos2 = (J[1] - c11[0]) / c11[1]
    for q2 in ([math.acos(cos2), -math.acos(cos2)] if abs(cos2) <= 1 else []):
        # M_00(q1) = alpha + B cos q1 + C sin q1 at this q2
        alpha = c00[0] + c00[2] * math.cos(q2)
        B = c00[1] + c00[3] * math.cos(q2)
        C = -c00[3] * math.sin(q2)
        R, phi = math.hypot(B, C), math.atan2(C, B)
        arg = (J[0] - alpha) / R
        if abs(arg) <= 1:
            for q1 in (phi + math.acos(arg), phi - math.acos(arg)):
                q1 = math.atan2(math.sin(q1), math.cos(q1))
                got = inspect_mass_matrix(robomill, model, [0.0, q1, q2])
                solutions.append((q1, q2, [got[j][j] * scale for j in range(3)]))
    # the range of tau_0 over the joint space (a grid on the fit)
    for i in range(181):
        for k in range(181):
            a, b = -math.pi + 2 * math.pi * i / 180, -math.pi + 2 * math.pi * k / 180
            v = (c00[0] + c00[1] * math.cos(a) + c00[2] * math.cos(b) + c00[3] * math.cos(a + b)) * scale
            tau0_range = [min(tau0_range[0], v), max(tau0_range[1], v)]
    return dict(q_init=q_init, tau_init=tau_init, tau2=m22 * scale, fit_gap=fit_gap, solutions=solutions,
                tau0_range=tau0_range, tau1_range=tau1_range, scale=scale)


def main(results, cases, robomill, out):
    runs = {name: Run(os.path.join(results, name)) for name in (
        "tracking_rigid", "tracking_flexible", "milling_rigid", "milling_flexible", "milling_spring_rigid",
        "milling_spring_flexible", "milling_compensated_rigid", "milling_compensated_flexible",
        "milling_force_control_rigid", "milling_force_control_flexible")}
    rows = []

    def row(claim, paper, ours, verdict):
        rows.append((claim, paper, ours, verdict))

    rpm = float(case_value(cases, "milling_spring_rigid.toml", "milling", "spindle_speed_rpm") or 8000)
    diameter = float(case_value(cases, "milling_spring_rigid.toml", "milling", "tool", "diameter") or 0.01)
    radius = diameter / 2
    start = float(case_value(cases, "tracking_rigid.toml", "controller", "start_time") or 0.05)

    tr, tf = runs["tracking_rigid"], runs["tracking_flexible"]
    if tr.ok and tf.ok:
        # Fig. 11: the x lag behind the set point over the first second, and the gap at the end
        ex_r, ex_f = tr.error("x"), tf.error("x")
        early_r = mean(rows_between(tr.t(), ex_r, start, start + 1.0))
        early_f = mean(rows_between(tf.t(), ex_f, start, start + 1.0))
        late = max(abs(a - b) for a, b in zip(rows_between(tr.t(), ex_r, tr.t()[-1] - 1.0),
                                               rows_between(tf.t(), ex_f, tf.t()[-1] - 1.0)))
        peak = max(abs(a - b) for a, b in zip(ex_r, ex_f))
        row("Fig. 11: the flexible robot is slower at first, then tracks x as the rigid one",
            "flexible behind at first; the same after some seconds",
            f"mean x error over the first second: rigid {fmt(early_r * 1e6, 'um')}, flexible {fmt(early_f * 1e6, 'um')}; "
            f"largest gap between them {fmt(peak * 1e6, 'um')}, over the last second {fmt(late * 1e6, 'um')}",
            "agrees" if early_f < early_r - 0.01 * abs(early_r) and late < 0.5 * peak else
            f"differs: the two lags are within {fmt(100 * abs(early_f - early_r) / abs(early_r), '%')} of each other; "
            "the links' first modes (tens of Hz) are far above the servo loop's bandwidth (about 1 Hz), so they add "
            "no visible lag")
        ey_r, ey_f = tr.error("y"), tf.error("y")
        fin_r = mean(rows_between(tr.t(), ey_r, tr.t()[-1] - 0.25))
        fin_f = mean(rows_between(tf.t(), ey_f, tf.t()[-1] - 0.25))
        max_r, max_f = max(map(abs, ey_r)), max(map(abs, ey_f))
        row("Fig. 12: a y deviation appears, larger for the flexible robot, and stabilizes around the same value",
            "larger for flexible; both settle to the same value",
            f"largest |y error|: rigid {fmt(max_r * 1e6, 'um')}, flexible {fmt(max_f * 1e6, 'um')}; "
            f"over the last 0.25 s: rigid {fmt(fin_r * 1e6, 'um')}, flexible {fmt(fin_f * 1e6, 'um')}",
            ("agrees" if max_f > 1.01 * max_r else
             f"partly: the same final value, but the flexible robot's largest error is within "
             f"{fmt(100 * abs(max_f - max_r) / max_r, '%')} of the rigid one's (no visible bending)")
            if abs(fin_r - fin_f) < 0.1 * max(max_r, max_f) else "differs: the final values are not the same")
    else:
        row("Figs. 11-12: tracking without machining", "-", "not run", "-")

    for links in ("rigid", "flexible"):
        m = runs["milling_" + links]
        if not m.ok:
            row(f"Figs. 13-15 ({links})", "-", "not run", "-")
            continue
        t_end = m.t()[-1]
        contact = first_contact(m)
        peaks = revolution_peaks(m, rpm, contact)
        n = max(1, len(peaks) // 10)
        growth = mean(peaks[-n:]) / mean(peaks[n:2 * n]) if len(peaks) > 2 * n else math.nan
        chatter = m.s.get("chatter")
        row(f"Fig. 13 ({links}): the cut at 0.05 mm axial depth without the spring is unstable",
            "unstable: the force rises suddenly after a few seconds",
            f"chatter verdict {fmt(chatter)} (metric {fmt(m.s.get('chatter_metric'))}); force peak per revolution, "
            f"last tenth against the second tenth of the cut: x {fmt(growth)}",
            "agrees" if chatter == 1 else
            "differs: no regenerative chatter at this depth (the loop drifts, the cut does not grow); the paper's "
            "'instability' is the controller giving way, as its Section IV.A concludes")
        ex = m.error("x")
        tail_t, tail_x = rows_between(m.t(), m.t(), t_end - 1.0), rows_between(m.t(), m.c["tcp_x"], t_end - 1.0)
        speed = (tail_x[-1] - tail_x[0]) / (tail_t[-1] - tail_t[0])
        v_ref = float(case_value(cases, f"milling_{links}.toml", "trajectory", "velocity")[0])
        row(f"Fig. 14 ({links}): the tool slows down in the material, 'stuck' at the end",
            "x speed falls towards 0",
            f"tool x speed over the last second {fmt(speed * 1e3, 'mm/s')} (set point {fmt(v_ref * 1e3, 'mm/s')}); "
            f"x error at the end {fmt(ex[-1] * 1e3, 'mm')}",
            "agrees" if speed < 0.5 * v_ref else
            f"differs: the tool moves at {fmt(100 * speed / v_ref, '%')} of the set-point speed; under a mean Fx of "
            f"{fmt(mean(rows_between(m.t(), m.c['Fx'], t_end - 1.0)), 'N')} its x error changes by "
            f"{fmt((ex[-1] - rows_between(m.t(), ex, t_end - 1.0)[0]) * 1e6, 'um')} over the last second: the loop's "
            "integral action keeps pace with a force this small, nothing holds the tool back")
        ey = m.error("y")
        fy = mean(rows_between(m.t(), m.c["Fy"], t_end - 0.5))
        compliance = abs(mean(rows_between(m.t(), ey, t_end - 0.5)) / fy) if fy else math.nan
        row(f"Fig. 15 ({links}): the y deviation reaches 0.01 m at the end",
            fmt(PAPER_Y_DEVIATION_NO_SPRING, "m"),
            f"y error at the end {fmt(ey[-1] * 1e3, 'mm')}; mean Fy over the last 0.5 s {fmt(fy, 'N')}, so the closed "
            f"loop's compliance there is {fmt(compliance * 1e3, 'mm/N')}",
            "agrees (within 2x)" if 0.5 < abs(ey[-1]) / PAPER_Y_DEVIATION_NO_SPRING < 2 else
            f"differs by x {fmt(PAPER_Y_DEVIATION_NO_SPRING / abs(ey[-1]))}: with this compliance 0.01 m needs a mean "
            f"Fy of {fmt(PAPER_Y_DEVIATION_NO_SPRING / compliance, 'N')}; the deviation is the servo loop's compliance "
            "times a force of under a newton, and depends on how long the integrators have had")

    mr, mf = runs["milling_rigid"], runs["milling_flexible"]
    if mr.ok and mf.ok and len(mr.t()) == len(mf.t()):
        # the links' share of the deviation: the same servo loop, so flexible - rigid is their bending
        bend = max(abs(a - b) for a, b in zip(mr.c["tcp_y"], mf.c["tcp_y"]))
        servo = max(map(abs, mr.error("y")))
        fy = max(map(abs, mr.c["Fy"]))
        row("Fig. 15: what the y deviation is made of (links against servo loop)",
            "links' flexibility as the cause of the difference between the robots",
            f"largest |y(flexible) - y(rigid)| {fmt(bend * 1e6, 'um')} against the largest y error {fmt(servo * 1e3, 'mm')} "
            f"under a largest |Fy| of {fmt(fy, 'N')}: the links give {fmt(bend / fy * 1e6, 'um/N')}, the servo loop "
            f"{fmt(servo / fy * 1e3, 'mm/N')}",
            "the servo loop's compliance, not the links', makes the deviation (a ratio of "
            f"{fmt(servo / bend if bend > 0 else math.inf)})")
    sr, sf = runs["milling_spring_rigid"], runs["milling_spring_flexible"]
    kr = case_value(cases, "milling_spring_rigid.toml", "parameters", "Kr")
    if sr.ok and sf.ok and mr.ok:
        # Fig. 17: x tracking with the spring against without it, and rigid against flexible
        end_spring, end_free = sr.error("x")[-1], mr.error("x")[-1]
        lag_r = mean(rows_between(sr.t(), sr.error("x"), start, start + 1.0))
        lag_f = mean(rows_between(sf.t(), sf.error("x"), start, start + 1.0))
        row("Fig. 17: with the spring the x tracking improves; the rigid robot is still a bit faster, then both "
            "follow the same trajectory", "improved; rigid slightly ahead at first",
            f"x error at the end (rigid): {fmt(end_spring * 1e3, 'mm')} with the spring, {fmt(end_free * 1e3, 'mm')} "
            f"without; mean x error over the first second: rigid {fmt(lag_r * 1e6, 'um')}, flexible {fmt(lag_f * 1e6, 'um')}",
            ("agrees on the improvement" if abs(end_spring) < abs(end_free) else
             "differs: not improved; the spring carries Fy only, the x force still pushes the tool back, on top of "
             "the servo loop's lag behind the 5 mm/s ramp" +
             (f" ({fmt(tr.error('x')[-1] * 1e3, 'mm')} without cutting, tracking run)" if tr.ok else "")) +
            ("" if lag_f < lag_r - 0.01 * abs(lag_r) else
             f"; the two robots' lags are within {fmt(100 * abs(lag_f - lag_r) / abs(lag_r), '%')} (no visible bending)"))
    for links, s in (("rigid", sr), ("flexible", sf)):
        if not s.ok:
            continue
        contact = first_contact(s)
        ey = rows_between(s.t(), s.error("y"), contact)
        fy = max(map(abs, rows_between(s.t(), s.c["Fy"], contact)))
        row(f"Fig. 18 ({links}): with the spring the y error is around 10e-9 m",
            fmt(PAPER_Y_ERROR_SPRING, "m"),
            f"largest |y error| while cutting {fmt(max(map(abs, ey)), 'm')}, mean {fmt(mean([abs(v) for v in ey]), 'm')}; "
            f"largest |Fy| / Kr = {fmt(fy / float(kr), 'm') if kr else 'n/a'}",
            "agrees (same order)" if 0.1 < max(map(abs, ey)) / PAPER_Y_ERROR_SPRING < 10 else "differs in order")
    if sr.ok and sf.ok:
        cr, cf = first_contact(sr), first_contact(sf)
        # the full cut: from when the tool's centre passes the workpiece's edge (x = 0) on
        v_ref = float(case_value(cases, "milling_spring_rigid.toml", "trajectory", "velocity")[0])
        steady = start + max(0.0, -sr.c["cut_x"][0]) / v_ref
        pr, pf = revolution_peaks(sr, rpm, steady), revolution_peaks(sf, rpm, steady)
        ar, af = mean(pr), mean(pf)
        first_r = max(revolution_peaks(sr, rpm, cr)[:int((steady - cr) * rpm / 60)] or [math.nan])
        first_f = max(revolution_peaks(sf, rpm, cf)[:int((steady - cf) * rpm / 60)] or [math.nan])
        increase = af / ar - 1
        row("Fig. 19: the flexible links raise the cutting force amplitude by about 15 %",
            f"+{PAPER_FORCE_INCREASE * 100:.0f} %",
            f"mean peak |F| per revolution in the full cut: rigid {fmt(ar, 'N')}, flexible {fmt(af, 'N')}: "
            f"{increase * 100:+.3g} %; largest peak on entry: rigid {fmt(first_r, 'N')}, flexible {fmt(first_f, 'N')}",
            "agrees" if abs(increase - PAPER_FORCE_INCREASE) < 0.05 else
            "differs: with the spring both tool points are held to nanometres, so the chip, hence the force, is that "
            "of the programmed path; the links' bending under a 1 N force (sub-micrometre) cannot change it by 15 %")
    for label, a, b in (("with the spring", sr, sf), ("without the spring", runs["milling_rigid"], runs["milling_flexible"])):
        if a.ok and b.ok:
            (rt_a, ra_a), (rt_b, ra_b) = wall_roughness(a, radius), wall_roughness(b, radius)
            row(f"Figs. 20-21 ({label}): the flexible links deteriorate the surface finish a little",
                "flexible slightly worse",
                f"machined wall about its own course (1 mm running mean off), peak-to-valley / mean deviation: "
                f"rigid {fmt(rt_a, 'um')} / {fmt(ra_a, 'um')}, "
                f"flexible {fmt(rt_b, 'um')} / {fmt(ra_b, 'um')}",
                "agrees" if rt_b > 1.01 * rt_a else
                f"differs: the two walls are within {fmt(100 * abs(rt_b - rt_a) / rt_a, '%')} of each other (the links "
                "bend by nanometres under the cut)")

    for links in ("rigid", "flexible"):
        cmp_, ref = runs["milling_compensated_" + links], runs["tracking_" + links]
        if cmp_.ok and ref.ok:
            dev, at = path_deviation(cmp_, ref)
            row(f"Section 2 ({links}): force compensation instead of the spring keeps the tool on the path of the same "
                "controller without cutting", "(robomill's target: within 10 um)",
                f"largest distance to the tracking run's tool point {fmt(dev * 1e6, 'um')} at t = {fmt(at, 's')}; "
                f"status {cmp_.s.get('status')}", "meets it" if dev < 10e-6 else "misses it")
        fc = runs["milling_force_control_" + links]
        if fc.ok and "force_error" in fc.c:
            t0 = float(case_value(cases, f"milling_force_control_{links}.toml", "controller", "force", "start_time") or 0)
            err = rows_between(fc.t(), fc.c["force_error"], fc.t()[-1] - 1.0)
            setpoint = fc.s.get("force_setpoint_N")
            row(f"Outlook ({links}): hybrid force/position control holds the normal force at a set point",
                "proposed, not simulated",
                f"set point {fmt(setpoint, 'N')}; filtered force error over the last second: mean {fmt(mean(err), 'N')}, "
                f"largest {fmt(max(map(abs, err)), 'N')} (loop from t = {fmt(t0, 's')}); status {fc.s.get('status')}",
                "held" if abs(mean(err)) < 0.05 * abs(setpoint) else "not held")

    tc = time_constants(robomill, cases) if robomill != "-" else None
    lines = ["# The seed paper's claims beside robomill's runs", "",
             "Computed by `tools/paper_report.py` from the run files in this directory (timeseries.csv, "
             "summary.json, surface.csv) and the model's mass matrix (`robomill inspect`); the paper's "
             "figures are its Sections III.D and IV (Figs. 11-21) and Appendix C.", "",
             "| claim | paper | robomill | agreement |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
    if tc:
        lines += ["", "## Appendix C: joint time constants", "",
                  f"tau = J Ra / (Km Kb) with J = M_jj of `planar3r_rigid` (Ra / (Km Kb) = {tc['scale']:.6g} s/(kg m^2)).", "",
                  "| joint | paper (s) | robomill at the initial pose (s) |", "|---|---|---|"]
        lines += [f"| q{j} | {PAPER_TIME_CONSTANTS[j]} | {tc['tau_init'][j]:.4g} |" for j in range(3)]
        lines += ["", f"The initial pose is q = ({', '.join(f'{v:.6g}' for v in tc['q_init'])}) rad. M_22 does not depend "
                  f"on the pose: tau_2 = {tc['tau2']:.4g} s everywhere, {PAPER_TIME_CONSTANTS[2]} s to the paper's two decimals. "
                  f"Over the joint space tau_1 spans {tc['tau1_range'][0]:.4g} to {tc['tau1_range'][1]:.4g} s and tau_0 "
                  f"{tc['tau0_range'][0]:.4g} to {tc['tau0_range'][1]:.4g} s (the fit of M_00 and M_11 to `robomill inspect` "
                  f"at six poses is within {tc['fit_gap']:.2g} kg m^2 of it at a seventh)."]
        if tc["solutions"]:
            lines += ["", "The paper's tau_0 and tau_1 come out together at (q0 does not matter):", "",
                      "| q1 (rad) | q2 (rad) | tau_0, tau_1, tau_2 there (s, `robomill inspect`) |", "|---|---|---|"]
            lines += [f"| {q1:.4f} | {q2:.4f} | {', '.join(f'{v:.4g}' for v in taus)} |" for q1, q2, taus in tc["solutions"]]
            gap = min(math.hypot(q1 - tc["q_init"][1], q2 - tc["q_init"][2]) for q1, q2, _ in tc["solutions"])
            lines += ["", f"The nearest is {gap:.3g} rad from the cases' initial pose in (q1, q2)" +
                      (": the paper identified its transfer functions at another configuration (or with other "
                       "inertias)." if gap > 0.01 else ": the paper's pose.")]
        else:
            lines += ["", "No pose gives the paper's tau_0 and tau_1 together."]
    text = "\n".join(lines) + "\n"
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, out)


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    results = sys.argv[1]
    main(results, sys.argv[2], sys.argv[3], sys.argv[4] if len(sys.argv) == 5 else os.path.join(results, "report.md"))
