#!/usr/bin/python3
"""The seed paper's claims (Sections III.D and IV, Figs. 11-21; the introduction; Appendices A-D)
beside robomill's runs under both readings of Appendix C's gains: as V/rad (cases/paper) and as
printed, N m/rad (cases/paper/literal: U = PID Ra / Km, Appendix D's feed). Every number is
computed from the run files of the main job (timeseries.csv, summary.json, surface.csv, lobes.csv,
sweep.csv, modes) or from the model (`robomill inspect`, `robomill modes`); the paper's own
figures are quoted from PAPER below.

usage: paper_report.py RESULTS_DIR CASES_DIR ROBOMILL [OUT.md] [--check REPORT.md]
RESULTS_DIR holds the run directories (tracking_*, milling_*, milling_spring_*, and when run
literal/, fig19_convergence/, stability*/, chart/, lobes_vs_time_domain/, modes_*.json); CASES_DIR
the case files they ran (CASES_DIR/literal for the literal reading); ROBOMILL the CLI ("-" leaves
the model's numbers out). Writes OUT.md (default RESULTS_DIR/report.md) atomically. A run that is
missing gives its measures as "not run".
--check REPORT.md: write nothing; compute the report again from the run files and exit 1 if
REPORT.md differs from it (naming the lines), or if a number in its text was not computed
(lint: every number is a computed value, a quote of the paper or a reference such as "Fig. 13").
"""
import math
import os
import re
import sys

import paper_measures as pm
from paper_measures import Run, mean, rows_between

# The paper's own figures: quoted, and compared against (Sections I-IV, Appendices C, D).
PAPER = dict(
    y_deviation_no_spring=0.01,    # m, Section IV.A (Fig. 15)
    y_error_spring=10e-9,          # m, Section IV.B (Fig. 18), "around 10e-9 [m]"
    force_increase=0.15,           # Section IV.B (Fig. 19), flexible against rigid
    time_constants=(59.06, 10.27, 0.04),  # s, Appendix C, Eqs. 9-11
    transfer_gain=1.3,             # Appendix C, Eqs. 9-11
    feed_per_tooth=0.05e-3,        # m, Appendix D
    stiffness_limit=1e6,           # N/m, Section I: "less than 1 N/um"
    steps_per_revolution=30,       # Section II.C and IV: "above 30 steps per spindle revolution"
)
# The paper's figures as the report quotes them (the lint accepts these strings)
QUOTES = ["0.01 m", "10e-9 m", "+15 %", "15 %", "59.06", "10.27", "0.04", "1.3", "1 N/um", "0.05 mm/tooth",
          "30 steps", "0.05 mm", "8000 rpm", "9E8 N/m", "100 Hz"]

COMPUTED = []  # every number the report formats (the lint's list)
RISE = (1.25, 10)  # Fig. 13's 'rising': a revolution's mean |F| over this many times the spring run's; revolutions for its first peaks
LOBE_AGREEMENT = 0.10  # lobe against time domain: the share docs/stability.md calls agreement
SETTLED = 0.05     # the force loop's error, as a share of its set point, that counts as held
WALL_WINDOW = 0.5   # mm: half the running mean's window along the wall (Figs. 20-21)


def fmt(v, unit="", digits=3, sign=False):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    s = f"{v:{'+' if sign else ''}.{digits}g}"
    COMPUTED.append(s.lstrip("+-"))
    return s + (" " + unit if unit else "")


def pct(v, digits=3):
    return fmt(100 * v, "%", digits, sign=True) if v is not None and math.isfinite(v) else "n/a"


def rel(a, b):
    return a / b - 1 if b else math.nan


class Reading:
    """One reading of the gains: its case files and its runs."""

    def __init__(self, label, results, cases):
        self.label, self.cases = label, cases
        self.runs = {name: Run(os.path.join(results, name)) for name in (
            "tracking_rigid", "tracking_flexible", "milling_rigid", "milling_flexible", "milling_spring_rigid",
            "milling_spring_flexible")}

    def case(self, name, *keys):
        return pm.case_value(self.cases, name + ".toml", *keys)

    def v_ref(self, name):
        v = self.case(name, "trajectory", "velocity")
        return float(v[0]) if v else math.nan


# --- the claims: each returns (measures text, reproduced: True / False / None for not run) -----

def fig11(r, ctx):
    tr, tf = r.runs["tracking_rigid"], r.runs["tracking_flexible"]
    if not (tr.ok and tf.ok):
        return "not run", None
    start = ctx["start"]
    ex_r, ex_f = tr.error("x"), tf.error("x")
    early_r = mean(rows_between(tr.t(), ex_r, start, start + 1.0))
    early_f = mean(rows_between(tf.t(), ex_f, start, start + 1.0))
    late = max(abs(a - b) for a, b in zip(rows_between(tr.t(), ex_r, tr.t()[-1] - 1.0),
                                           rows_between(tf.t(), ex_f, tf.t()[-1] - 1.0)))
    peak = max(abs(a - b) for a, b in zip(ex_r, ex_f))
    ok = early_f < early_r - 0.01 * abs(early_r) and late < 0.5 * peak
    return (f"mean x error over the first second: rigid {fmt(early_r * 1e6, 'um')}, flexible {fmt(early_f * 1e6, 'um')} "
            f"({pct(rel(early_f, early_r))}); largest gap between them {fmt(peak * 1e6, 'um')}, over the last second "
            f"{fmt(late * 1e6, 'um')}"), ok


def fig12(r, ctx):
    tr, tf = r.runs["tracking_rigid"], r.runs["tracking_flexible"]
    if not (tr.ok and tf.ok):
        return "not run", None
    ey_r, ey_f = tr.error("y"), tf.error("y")
    t_end = tr.t()[-1]
    fin_r, fin_f = ey_r[-1], ey_f[-1]
    rate_r = pm.slope(rows_between(tr.t(), tr.t(), t_end - 1.0), rows_between(tr.t(), ey_r, t_end - 1.0))
    rate_f = pm.slope(rows_between(tf.t(), tf.t(), t_end - 1.0), rows_between(tf.t(), ey_f, t_end - 1.0))
    max_r, max_f = max(map(abs, ey_r)), max(map(abs, ey_f))
    settled = abs(rate_r) * 1.0 < 0.05 * abs(fin_r) and abs(rate_f) * 1.0 < 0.05 * abs(fin_f)
    ok = max_f > 1.01 * max_r and settled and abs(fin_r - fin_f) < 0.1 * max(max_r, max_f)
    return (f"largest |y error|: rigid {fmt(max_r * 1e6, 'um')}, flexible {fmt(max_f * 1e6, 'um')} "
            f"({pct(rel(max_f, max_r))}); at the end rigid {fmt(fin_r * 1e6, 'um')}, flexible {fmt(fin_f * 1e6, 'um')}, "
            f"{'settled' if settled else 'not settled'}: changing at {fmt(rate_r * 1e6, 'um/s')} and "
            f"{fmt(rate_f * 1e6, 'um/s')} over the last second"), ok


def fig13(r, ctx, links):
    m, s = r.runs["milling_" + links], r.runs["milling_spring_" + links]
    if not (m.ok and s.ok):
        return "not run", None
    t_end = m.t()[-1]
    last = mean(rows_between(m.t(), m.force(), t_end - 1.0))
    held = mean(rows_between(s.t(), s.force(), t_end - 1.0))
    chatter = m.s.get("chatter")
    imm = pm.radial_immersion(m, ctx["radius"])
    ok = last > RISE[0] * held  # the force rises (the paper's 'unstable'), whatever makes it
    return (f"chatter verdict {fmt(chatter)} (metric {fmt(m.s.get('chatter_metric'))}); mean |F| over the last second "
            f"{fmt(last, 'N')}, against {fmt(held, 'N')} with the spring holding the tool at half immersion "
            f"(x {fmt(last / held)}): the tool has sunk to a radial immersion of {fmt(imm)} of the diameter"), ok


def fig13_onset(r, ctx):
    """When the force 'rises': the first revolution whose mean |F| exceeds RISE[0] x that of the same
    revolution with the spring (the tool held at half immersion), and the largest peak |F| over the
    RISE[1] revolutions from there."""
    found = []
    for links in ("rigid", "flexible"):
        m, s = r.runs["milling_" + links], r.runs["milling_spring_" + links]
        if not (m.ok and s.ok):
            return "not run", None
        t0 = pm.first_contact(s)
        a, b = pm.revolutions(m, ctx["rpm"], t0), pm.revolutions(s, ctx["rpm"], t0)
        k = next((k for k, (x, y) in enumerate(zip(a, b)) if x[1] > RISE[0] * y[1]), None)
        found.append((math.nan, math.nan) if k is None else
                     (t0 + k * 60.0 / ctx["rpm"], max(p for p, _, _ in a[k:k + RISE[1]])))
    (t_r, p_r), (t_f, p_f) = found
    text = (f"the mean |F| of a revolution first exceeds {fmt(RISE[0])} x that of the same revolution with the spring at "
            f"{fmt(t_r, 's', 4)} (rigid) and {fmt(t_f, 's', 4)} (flexible); the largest peak |F| over the next "
            f"{fmt(RISE[1])} revolutions {fmt(p_r, 'N', 5)} and {fmt(p_f, 'N', 5)}")
    return text, (math.isfinite(t_f) and t_f > t_r and p_f > 1.01 * p_r)


def fig14(r, ctx, links):
    m, s = r.runs["milling_" + links], r.runs["milling_spring_" + links]
    if not (m.ok and s.ok):
        return "not run", None
    t_end = m.t()[-1]

    def speed(run):
        tt, xx = rows_between(run.t(), run.t(), t_end - 1.0), rows_between(run.t(), run.c["tcp_x"], t_end - 1.0)
        return (xx[-1] - xx[0]) / (tt[-1] - tt[0])
    v_last, v_spring = speed(m), speed(s)
    v_ref = r.v_ref("milling_" + links)
    ok = v_last < v_ref and v_last < v_spring  # falling behind the set point, held back by the material's pull
    return (f"tool x speed over the last second {fmt(v_last * 1e3, 'mm/s')} against the set point's "
            f"{fmt(v_ref * 1e3, 'mm/s')} ({pct(rel(v_last, v_ref))}: the x error {'grows' if v_last < v_ref else 'shrinks'}, "
            f"{fmt(m.error('x')[-1] * 1e3, 'mm')} at the end) and {fmt(v_spring * 1e3, 'mm/s')} with the spring"), ok


def fig15(r, ctx, links):
    m = r.runs["milling_" + links]
    if not m.ok:
        return "not run", None
    ey = m.error("y")
    fy = mean(rows_between(m.t(), m.c["Fy"], m.t()[-1] - 0.5))
    ok = 0.5 < abs(ey[-1]) / PAPER["y_deviation_no_spring"] < 2
    return (f"y error at the end {fmt(ey[-1] * 1e3, 'mm')} (x {fmt(abs(ey[-1]) / PAPER['y_deviation_no_spring'])} the "
            f"paper's); mean Fy over the last {fmt(0.5, 's')} {fmt(fy, 'N')}"), ok


def fig15_parts(r, ctx):
    mr, mf = r.runs["milling_rigid"], r.runs["milling_flexible"]
    if not (mr.ok and mf.ok and len(mr.t()) == len(mf.t())):
        return "not run", None
    bend = max(abs(a - b) for a, b in zip(mr.c["tcp_y"], mf.c["tcp_y"]))
    servo = max(map(abs, mr.error("y")))
    return (f"largest |y(flexible) - y(rigid)| {fmt(bend * 1e6, 'um')} against the largest y error "
            f"{fmt(servo * 1e3, 'mm')}: the servo loop makes {fmt(servo / bend if bend > 0 else math.inf)} x what the "
            "links add"), bend > 0.1 * servo


def fig17(r, ctx):
    sr, sf, mr = r.runs["milling_spring_rigid"], r.runs["milling_spring_flexible"], r.runs["milling_rigid"]
    if not (sr.ok and sf.ok and mr.ok):
        return "not run", None
    start = ctx["start"]
    t_end = sr.t()[-1]
    with_s = mean([abs(v) for v in rows_between(sr.t(), sr.error("x"), t_end - 1.0)])
    without = mean([abs(v) for v in rows_between(mr.t(), mr.error("x"), t_end - 1.0)])
    lag_r = mean(rows_between(sr.t(), sr.error("x"), start, start + 1.0))
    lag_f = mean(rows_between(sf.t(), sf.error("x"), start, start + 1.0))
    ok = with_s < 0.99 * without
    return (f"mean |x error| over the last second (rigid): {fmt(with_s * 1e3, 'mm')} with the spring, "
            f"{fmt(without * 1e3, 'mm')} without ({pct(rel(with_s, without))}); mean x error over the first second: "
            f"rigid {fmt(lag_r * 1e6, 'um')}, flexible {fmt(lag_f * 1e6, 'um')}"), ok


def fig18(r, ctx, links):
    s = r.runs["milling_spring_" + links]
    if not s.ok:
        return "not run", None
    contact = pm.first_contact(s)
    ey = rows_between(s.t(), s.error("y"), contact)
    ok = 0.1 < max(map(abs, ey)) / PAPER["y_error_spring"] < 10
    return (f"largest |y error| while cutting {fmt(max(map(abs, ey)), 'm')}, mean {fmt(mean([abs(v) for v in ey]), 'm')}"), ok


def fig19(r, ctx):
    sr, sf = r.runs["milling_spring_rigid"], r.runs["milling_spring_flexible"]
    if not (sr.ok and sf.ok):
        return "not run", None
    rpm = ctx["rpm"]
    rr, rf = pm.revolutions(sr, rpm, pm.full_cut_start(sr)), pm.revolutions(sf, rpm, pm.full_cut_start(sf))
    pr, pf = mean([p for p, _, _ in rr]), mean([p for p, _, _ in rf])
    mr_, mf_ = mean([m for _, m, _ in rr]), mean([m for _, m, _ in rf])
    inc = rel(pf, pr)
    steps = round(60.0 / rpm / (sr.t()[1] - sr.t()[0]))  # the rows are the steps
    more_r, more_f = mean([c > steps // 4 for _, _, c in rr]), mean([c > steps // 4 for _, _, c in rf])
    return (f"{fmt(steps)} rows per revolution, the whole full cut: mean peak |F| per revolution rigid {fmt(pr, 'N')}, "
            f"flexible {fmt(pf, 'N')} ({pct(inc)}); mean |F| {fmt(mr_, 'N')} and {fmt(mf_, 'N')} ({pct(rel(mf_, mr_))}); "
            f"revolutions with more than N/4 samples cutting: {fmt(100 * more_r, '%')} and {fmt(100 * more_f, '%')}; "
            f"the two tool points at most {fmt(pm.path_deviation(sf, sr)[0] * 1e6, 'um')} apart"), \
        abs(inc - PAPER["force_increase"]) < 0.05


def fig19_entry(r, ctx):
    sr, sf = r.runs["milling_spring_rigid"], r.runs["milling_spring_flexible"]
    if not (sr.ok and sf.ok):
        return "not run", None
    rpm = ctx["rpm"]
    er = max(p for p, _, _ in pm.revolutions(sr, rpm, pm.first_contact(sr), pm.full_cut_start(sr)))
    ef = max(p for p, _, _ in pm.revolutions(sf, rpm, pm.first_contact(sf), pm.full_cut_start(sf)))
    return (f"largest peak |F| from first contact to full cut: rigid {fmt(er, 'N', 5)}, flexible {fmt(ef, 'N', 5)} "
            f"({pct(rel(ef, er), 2)})"), ef > 1.01 * er


def walls(r, ctx, spring):
    a, b = (r.runs[f"milling{'_spring' if spring else ''}_{links}"] for links in ("rigid", "flexible"))
    if not (a.ok and b.ok):
        return "not run", None
    wa, wb = pm.wall_measures(a, ctx["radius"], WALL_WINDOW), pm.wall_measures(b, ctx["radius"], WALL_WINDOW)
    if not (math.isfinite(wa[2]) and math.isfinite(wb[2])):
        return "no wall at y = -R behind the tool (it left the path by more than a radius)", False
    text = "; ".join(f"{label}: peak-to-valley {fmt(w[0], 'um')} about the {fmt(2 * WALL_WINDOW, 'mm')} running mean, {fmt(w[1], 'um')} "
                     f"without its ends, {fmt(w[2], 'um')} detrended (mean deviation {fmt(w[3], 'um')})"
                     for label, w in (("rigid", wa), ("flexible", wb)))
    return text, wb[2] > 1.01 * wa[2]


CLAIMS = [
    ("Fig. 11: the flexible robot is slower at first, then tracks x as the rigid one",
     "flexible behind at first; the same after some seconds", fig11),
    ("Fig. 12: a y deviation appears, larger for the flexible robot, and stabilizes around the same value",
     "larger for flexible; both settle to the same value", fig12),
    ("Fig. 13 (rigid): without the spring the cutting force rises after a few seconds",
     "'unstable': the force rises suddenly", lambda r, c: fig13(r, c, "rigid")),
    ("Fig. 13 (flexible): the same", "'unstable': the force rises suddenly", lambda r, c: fig13(r, c, "flexible")),
    ("Fig. 13: the flexible robot becomes unstable later, with greater first peaks", "later; greater first peaks",
     fig13_onset),
    ("Fig. 14 (rigid): the tool slows down in the material, 'stuck' at the end", "x speed falling",
     lambda r, c: fig14(r, c, "rigid")),
    ("Fig. 14 (flexible): the same", "x speed falling", lambda r, c: fig14(r, c, "flexible")),
    ("Fig. 15 (rigid): the y deviation reaches 0.01 m at the end", "0.01 m", lambda r, c: fig15(r, c, "rigid")),
    ("Fig. 15 (flexible): the same", "0.01 m", lambda r, c: fig15(r, c, "flexible")),
    ("Fig. 15: the links' flexibility makes the difference between the robots' deviation",
     "(implied by the comparison)", fig15_parts),
    ("Fig. 17: with the spring the x tracking improves; the rigid robot still a bit faster at first",
     "improved", fig17),
    ("Fig. 18 (rigid): with the spring the y error is around 10e-9 m", "10e-9 m", lambda r, c: fig18(r, c, "rigid")),
    ("Fig. 18 (flexible): the same", "10e-9 m", lambda r, c: fig18(r, c, "flexible")),
    ("Fig. 19: the flexible links raise the cutting force amplitude by about 15 %", "+15 %", fig19),
    ("Fig. 19: the first-contact peak is higher for the flexible robot", "higher for flexible", fig19_entry),
    ("Figs. 20-21 (without the spring): the flexible links deteriorate the surface finish a little",
     "flexible slightly worse", lambda r, c: walls(r, c, False)),
    ("Figs. 20-21 (with the spring): the flexible links deteriorate the finish", "flexible slightly worse",
     lambda r, c: walls(r, c, True)),
]


def compares(claim):
    """A claim about the difference between the flexible robot and the rigid one."""
    return any(k in claim for k in ("the flexible", "flexibility", "flexible links"))


def which(ok_v, ok_n):
    if ok_v is None or ok_n is None:
        return "not run"
    return {(True, True): "both", (True, False): "V/rad", (False, True): "N m/rad (literal)",
            (False, False): "neither"}[(ok_v, ok_n)]


# --- the sections beside the claims --------------------------------------------------------

def convergence_section(results, ctx):
    """Fig. 19 again at the steps per revolution of fig19_convergence/ (tools/paper_convergence.py)."""
    base = os.path.join(results, "fig19_convergence")
    if not os.path.isdir(base):
        return ["Not run (fig19_convergence/)."], None
    steps = sorted({int(m.group(1)) for d in os.listdir(base) for m in [re.match(r"milling_spring_rigid_(\d+)$", d)] if m})
    rpm, out, table = ctx["rpm"], [], []
    for n in steps:
        rr, rf = Run(os.path.join(base, f"milling_spring_rigid_{n}")), Run(os.path.join(base, f"milling_spring_flexible_{n}"))
        if not (rr.ok and rf.ok):
            continue
        a, b = pm.revolutions(rr, rpm, pm.full_cut_start(rr)), pm.revolutions(rf, rpm, pm.full_cut_start(rf))
        row = dict(n=n, revs=len(a), t0=pm.full_cut_start(rr), t1=rr.t()[-1],
                   mean_r=mean([m for _, m, _ in a]), mean_f=mean([m for _, m, _ in b]),
                   peak_r=mean([p for p, _, _ in a]), peak_f=mean([p for p, _, _ in b]),
                   cut_r=mean([c for _, _, c in a]), cut_f=mean([c for _, _, c in b]),
                   more_r=mean([c > n // 4 for _, _, c in a]), more_f=mean([c > n // 4 for _, _, c in b]))
        table.append(row)
    if not table:
        return ["Not run (fig19_convergence/)."], None
    fine = table[-1]
    out += [f"The spring cases again with `[milling] steps_per_revolution` from {table[0]['n']} to {fine['n']} and a row "
            f"every step, from {fmt(fine['t0'], 's')} (the tool's centre past the edge) to {fmt(fine['t1'], 's')} "
            f"({fine['revs']} revolutions of full cut): per revolution the mean and the peak of |F|, and how many "
            "samples cut (half immersion is a quarter revolution: 'past N/4' counts the revolutions with one more).", "",
            "| steps/rev | mean |F| rigid (N) | flexible (N) | flexible - rigid | peak |F| rigid (N) | flexible (N) | "
            "flexible - rigid | samples cutting, rigid / flexible | past N/4, rigid / flexible |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        out.append(f"| {fmt(r['n'])} | {fmt(r['mean_r'], '', 5)} | {fmt(r['mean_f'], '', 5)} | {pct(rel(r['mean_f'], r['mean_r']), 2)} | "
                   f"{fmt(r['peak_r'], '', 5)} | {fmt(r['peak_f'], '', 5)} | {pct(rel(r['peak_f'], r['peak_r']), 2)} | "
                   f"{fmt(r['cut_r'], '', 4)} / {fmt(r['cut_f'], '', 4)} | {fmt(100 * r['more_r'], '%', 3)} / {fmt(100 * r['more_f'], '%', 3)} |")
    # convergence: each statistic against the finest run
    coarse = table[0]
    worst_diff = max(abs(rel(r["mean_f"], r["mean_r"])) for r in table[-2:])
    prev = table[-2]

    def extrapolated(key):  # mean(N) = m + c / N through the two finest runs
        return (fine["n"] * fine[key] - prev["n"] * prev[key]) / (fine["n"] - prev["n"])
    inf_r, inf_f = extrapolated("mean_r"), extrapolated("mean_f")
    n_p = PAPER["steps_per_revolution"]
    peak_bound = 1 - math.cos(2 * math.pi / n_p)  # the largest sample below the peak at the exit
    mean_bound = 2 * math.pi / n_p               # one sample at the exit's force against the mean F_max / (2 pi)
    out += ["", f"Against the finest run, the {coarse['n']}-step mean |F| is {pct(rel(coarse['mean_r'], fine['mean_r']))} "
            f"(rigid) and its peak {pct(rel(coarse['peak_r'], fine['peak_r']))}: the mean converges slowly, as the "
            "rectangle rule does across the force's jump to zero at the exit (an error in 1/N), the peak fast. From "
            f"{fmt(prev['n'])} to {fmt(fine['n'])} steps the peak changes by {pct(rel(fine['peak_r'], prev['peak_r']), 2)} "
            f"and the mean by {pct(rel(fine['mean_r'], prev['mean_r']), 2)}; extrapolated in 1/N the mean is "
            f"{fmt(inf_r, 'N', 4)} (rigid) and {fmt(inf_f, 'N', 4)} (flexible), {pct(rel(inf_f, inf_r), 2)} apart, and at "
            f"both of the finest runs the two robots are within {fmt(100 * worst_diff, '%', 2)}: the links change the "
            "force by nothing "
            f"the runs resolve. At {fmt(n_p)} steps a sample more or less in a revolution moves the mean by up to "
            f"about 2 pi / N = {fmt(100 * mean_bound, '%')} and the peak by at most 1 - cos(2 pi / N) = "
            f"{fmt(100 * peak_bound, '%', 2)}: the paper's +15 % could be this artefact if it is a mean force, not if it "
            "is the amplitude (the peak) it says it is."]
    return out, dict(table=table, peak_bound=peak_bound, mean_bound=mean_bound)


def controls_section(results, cases, ctx):
    out = []
    for links in ("rigid", "flexible"):
        cmp_, ref = Run(os.path.join(results, "milling_compensated_" + links)), Run(os.path.join(results, "tracking_" + links))
        if cmp_.ok and ref.ok:
            dev, at = pm.path_deviation(cmp_, ref)
            out.append(f"- Force compensation ({links}): the largest distance to the tracking run's tool point is "
                       f"{fmt(dev * 1e6, 'um')} at t = {fmt(at, 's')} (status {cmp_.s.get('status')}).")
    for name in ("milling_force_control_rigid", "milling_force_control_flexible", "milling_force_control_long_rigid"):
        fc = Run(os.path.join(results, name))
        if fc.ok and "force_error" in fc.c:
            t0 = float(pm.case_value(cases, name + ".toml", "controller", "force", "start_time") or 0)
            setpoint = fc.s.get("force_setpoint_N")
            t_end = fc.t()[-1]
            # the mean error over each second from the loop's start (the last, partial one too)
            windows = [(t0 + k, mean(rows_between(fc.t(), fc.c["force_error"], t0 + k, min(t0 + k + 1.0, t_end))))
                       for k in range(math.ceil(t_end - t0))]
            within = [abs(e) < SETTLED * abs(setpoint) for _, e in windows]
            settled = next((a for k, (a, _) in enumerate(windows) if all(within[k:])), None)
            worst = max(windows, key=lambda w: abs(w[1]))
            out.append(f"- Force loop (`{name}`): set point {fmt(setpoint, 'N')}, loop from t = {fmt(t0, 's')} to "
                       f"{fmt(t_end, 's')}; the mean filtered error per second is largest from {fmt(worst[0], 's')} "
                       f"({fmt(worst[1], 'N')}, {pct(worst[1] / abs(setpoint))} of the set point), "
                       + (f"and within {fmt(100 * SETTLED, '%')} of the set point from {fmt(settled, 's')} on"
                          if settled is not None and settled < t_end - 1 else
                          f"not within {fmt(100 * SETTLED, '%')} of the set point for longer than the last second") +
                       "; per second: " + ", ".join(fmt(e, '', 2) for _, e in windows) + " N.")
    return out or ["Not run."]


def model_section(robomill, source, lit_cases, cases, results, ctx):
    spec = pm.model_spec(source, "planar3r_rigid")
    par = {k: float(v) for k, v in spec["parameters"].items()}
    q_init = [float(c.get("initial", 0.0)) for c in spec["coordinates"]]
    ins = pm.inspect(robomill, "planar3r_rigid", q_init)
    inertia = [ins["mass_matrix"][j][j] for j in range(3)]
    jac = ins["outputs"]["tcp"]["jacobian"]
    out = []
    gains = {}
    for label, d in (("V/rad", cases), ("N m/rad (literal)", lit_cases)):
        g = pm.case_value(d, "milling_rigid.toml", "controller")
        gains[label] = {k: [float(v) for v in g[k]] for k in ("kp", "ki", "kd", "derivative_cutoff")}
    factor = [a / b for a, b in zip(gains["N m/rad (literal)"]["kp"], gains["V/rad"]["kp"])]
    out += [f"- **The gains' units.** Appendix C's transfer functions have the gain {PAPER['transfer_gain']}; "
            f"the reciprocal of Kb is {fmt(1 / par['Kb'])} rad/(V s), the gain of U -> q: their input is the voltage, so the "
            f"gains are V/rad (cases/paper/). Read as printed, N m/rad, the command is a torque and U = PID Ra / Km: "
            f"Ra / Km = {fmt(par['Ra'] / par['Km'], '', 4)} V/(N m) (Appendix B), and the literal cases' gains are "
            f"{fmt(min(factor), '', 4)} to {fmt(max(factor), '', 4)} x the V/rad ones (cases/paper/literal/). Their "
            f"set point moves at Appendix D's feed, {fmt(ctx['feed_lit'] * 1e3, 'mm/tooth')} "
            f"({fmt(ctx['v_lit'] * 1e3, 'mm/s')}); the V/rad milling cases' {fmt(ctx['v'] * 1e3, 'mm/s')} is "
            f"{fmt(ctx['feed'] * 1e3, 'mm/tooth')}."]
    cross = {k: pm.joint_crossovers(inertia, par, g) for k, g in gains.items()}
    out += ["- **Servo bandwidth.** Each joint's open loop (its PID on the DC motor and the inertia M_jj it sees at the "
            "initial pose, the others held) crosses 0 dB at " + "; ".join(
                f"{k}: {', '.join(fmt(v, '', 3) for v in c)} Hz (joints 0, 1, 2)" for k, c in cross.items()) +
            ": the tool point's servo bandwidth is that of joints 0 and 1, "
            f"{fmt(min(cross['V/rad'][:2]), 'Hz', 2)} to {fmt(max(cross['V/rad'][:2]), 'Hz', 2)} (V/rad)."]
    clamped, free = pm.modes(robomill, "planar3r_flexible", "q0,q1,q2"), pm.modes(robomill, "planar3r_flexible")
    cy = pm.static_compliance(clamped, 1)
    k_servo = {k: pm.task_stiffness(jac, [g["kp"][j] * par["Km"] / par["Ra"] for j in range(3)]) for k, g in gains.items()}
    out += [f"- **Stiffness and natural frequencies (Section I: less than 1 N/um, low frequencies).** The links' "
            f"first in-plane mode is {fmt(pm.first_in_plane(clamped), 'Hz')} with the joints clamped and "
            f"{fmt(pm.first_in_plane(free), 'Hz')} with them free (`robomill modes`, the tool point's motion in the "
            f"plane); the links alone hold the tool point at {fmt(1 / cy / 1e6, 'N/um', 2)} in y (the clamped "
            f"modes' static compliance). The servo's proportional action (kp Km / Ra per joint through the "
            f"Jacobian, the tool's rotation free) holds it at " + "; ".join(
                f"{k}: {fmt(s[0], 'N/m', 2)} to {fmt(s[1], 'N/m', 2)} ({fmt(s[2], 'N/m', 2)} in y)"
                for k, s in k_servo.items()) +
            ": the paper's robot is far below 1 N/um through its servo loop, not its links, whose stiffness is "
            f"{fmt(1 / cy / PAPER['stiffness_limit'], '', 2)} x that bound."]
    sec = pm.section_consistency(par)
    out += ["- **Appendix A, read as steel square sections** (rho = " + fmt(par["rho"], "kg/m^3", 4) + "): " + "; ".join(
        f"link {s['link']}: the mass gives a side of {fmt(s['a_mass'] * 1e3, 'mm', 4)}, the second moment "
        f"{fmt(s['a_inertia'] * 1e3, 'mm', 4)}, which would weigh {fmt(s['m_from_inertia'], 'kg', 4)} against "
        f"{fmt(s['m'], 'kg', 4)}" for s in sec) + ". " + "; ".join(
        f"link {s['link']} is {'consistent' if abs(s['m_from_inertia'] / s['m'] - 1) < 0.005 else 'not consistent'} "
        f"({pct(s['m_from_inertia'] / s['m'] - 1, 2)})" for s in sec) +
        ". The model takes the masses and second moments as given, independently."]
    g = pm.inspect(robomill, "planar3r_rigid", q_init, [f"g_plane={par['g']!r}"])["forces"]
    k0 = gains["V/rad"]["kp"][0] * par["Km"] / par["Ra"]
    out += [f"- **Gravity normal to the plane.** With gravity in the plane ({fmt(par['g'], 'm/s^2')} along -y) "
            f"joint 0 must hold {fmt(abs(g[0]), 'N m')} at the initial pose (`robomill inspect`); its proportional "
            f"stiffness (V/rad) is {fmt(k0, 'N m/rad')}: the proportional action would supply it at an error of "
            f"{fmt(abs(g[0]) / k0, 'rad')} ({fmt(abs(g[0]) / k0 / (2 * math.pi), 'turns', 2)}), a robot that cannot hold "
            "its pose, while the paper's robots track their set point: its gravity must be along z, normal to the "
            "plane, as the model's is."]
    return out, dict(cross=cross, k_servo=k_servo, links_y=1 / cy, q_init=q_init, par=par)


def steps_rule_section(results, conv, ctx):
    out = []
    if conv:
        t = conv["table"]
        out.append(f"- The convergence above: at {fmt(t[0]['n'])} steps the mean |F| is "
                   f"{pct(rel(t[0]['mean_r'], t[-1]['mean_r']))} from the {fmt(t[-1]['n'])}-step value (rigid), the peak "
                   f"{pct(rel(t[0]['peak_r'], t[-1]['peak_r']))}.")
    for n in ("30", "120"):
        path = os.path.join(results, "lobes_vs_time_domain", f"steps_{n}", "comparison.csv")
        rows = pm.sweep_rows(path)
        if rows:
            diffs = [float(r["difference"]) for r in rows if r.get("difference") not in (None, "")]
            within = sum(1 for d in diffs if abs(d) <= LOBE_AGREEMENT)
            out.append(f"- The lobes against the time domain (docs/stability.md) at {n} steps per revolution: "
                       f"{fmt(within)} of {fmt(len(rows))} speeds within {fmt(100 * LOBE_AGREEMENT, '%')}.")
    if out:
        out.insert(0, f"Section II.C asks for at least {PAPER['steps_per_revolution']} steps per revolution for the "
                      "surface; what it gives here:")
        modes = pm.sweep_rows(os.path.join(results, "stability", "modes.csv"))
        light = min((r for r in modes if float(r["frequency_hz"]) > 0), key=lambda r: float(r["damping_ratio"]), default=None)
        out.append(f"- So {PAPER['steps_per_revolution']} steps resolve the cut's peak, not its mean" +
                   (f" nor the spring case's chatter mode ({fmt(float(light['frequency_hz']), 'Hz')}, damping ratio "
                    f"{fmt(float(light['damping_ratio']), '', 2)} in `stability/modes.csv`: "
                    f"{fmt(60 * float(light['frequency_hz']) / ctx['rpm'], '', 2)} periods per revolution at "
                    f"{fmt(ctx['rpm'], 'rpm', 5)})" if light else "") +
                   ": a rule in steps per revolution is about the cut, a stiff mode needs its own.")
    return out


def lobes_section(results, ctx):
    out = []
    for label, d in (("without the spring", "stability_no_spring"), ("with the spring", "stability")):
        lo = pm.lobes(os.path.join(results, d, "lobes.csv"))
        found = [x for x in lo if x[2] in ("flip", "hopf")]
        if not lo:
            continue
        at = min(lo, key=lambda x: abs(x[0] - ctx["rpm"]))
        lowest = min(found, key=lambda x: x[1]) if found else None
        kinds = sorted({x[2] for x in found})
        out.append(f"- {label.capitalize()} (`{d}/lobes.csv`, {fmt(len(lo))} speeds from {fmt(lo[0][0], 'rpm', 5)} to "
                   f"{fmt(lo[-1][0], 'rpm', 5)}): " + (
                       f"lowest critical depth {fmt(lowest[1] * 1e3, 'mm')} at {fmt(lowest[0], 'rpm', 5)} "
                       f"({', '.join(kinds)}); " if lowest else "no boundary below the search's cap; ") +
                   (f"at {fmt(at[0], 'rpm', 5)} " + (f"{fmt(at[1] * 1e3, 'mm')} ({at[2]})" if at[2] in ("flip", "hopf")
                                                  else "none below the cap") +
                    f", against the paper's 0.05 mm: " + ("stable" if at[2] not in ("flip", "hopf") or at[1] > ctx["depth"]
                                                            else "unstable") + " there."))
    rows = pm.sweep_rows(os.path.join(results, "chart", "sweep.csv"))
    if rows:
        ch = [r for r in rows if r.get("chatter") == "1"]
        out.append(f"- The chart (chart.png, `chart/sweep.csv`: the spring case, {fmt(len(rows))} runs): "
                   f"{fmt(len(ch))} chatter, the shallowest at {fmt(min(float(r['milling.axial_depth']) for r in ch) * 1e3, 'mm')}, "
                   f"against the paper's 0.05 mm."
                   if ch else f"- The chart (chart.png, `chart/sweep.csv`, {fmt(len(rows))} runs): none chatters")
    return out or ["Not run."]


def mass_matrix(robomill, model, q):
    return pm.inspect(robomill, model, q)["mass_matrix"]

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


def time_constants(robomill, source):
    """Appendix C's tau = J Ra / (Km Kb) with J = M_jj of the rigid model (the inertia joint j sees
    with the others held), at the initial pose, and the poses where the paper's values come out.
    A planar 3R arm's M_00 = a + b cos q1 + c cos q2 + d cos(q1 + q2) and M_11 = e + f cos q2
    (M_22 constant): fitted to `robomill inspect` at a few poses, checked at another, solved."""
    model = "planar3r_rigid"
    # the initial pose from the model file (coordinates' `initial`)
    spec = pm.model_spec(source, model)
    q_init = [float(c.get("initial", 0.0)) for c in spec["coordinates"]]
    par = spec["parameters"]
    km, kb, ra = float(par["Km"]), float(par["Kb"]), float(par["Ra"])
    scale = ra / (km * kb)
    m_init = mass_matrix(robomill, model, q_init)
    tau_init = [m_init[j][j] * scale for j in range(3)]
    poses = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 2.0), (2.5, -1.0), (-0.7, 2.2)]
    m = [mass_matrix(robomill, model, [0.0, a, b]) for a, b in poses]
    c00 = solve_least_squares([[1, math.cos(a), math.cos(b), math.cos(a + b)] for a, b in poses], [x[0][0] for x in m])
    c11 = solve_least_squares([[1, math.cos(b)] for a, b in poses], [x[1][1] for x in m])
    m22 = mean([x[2][2] for x in m])
    check = mass_matrix(robomill, model, [0.3, -1.9, 0.8])
    fit_gap = max(abs(c00[0] + c00[1] * math.cos(-1.9) + c00[2] * math.cos(0.8) + c00[3] * math.cos(-1.1) - check[0][0]),
                  abs(c11[0] + c11[1] * math.cos(0.8) - check[1][1]), abs(m22 - check[2][2]))
    J = [t / scale for t in PAPER['time_constants']]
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
                got = mass_matrix(robomill, model, [0.0, q1, q2])
                solutions.append((q1, q2, [got[j][j] * scale for j in range(3)]))
    # the range of tau_0 over the joint space (a grid on the fit)
    for i in range(181):
        for k in range(181):
            a, b = -math.pi + 2 * math.pi * i / 180, -math.pi + 2 * math.pi * k / 180
            v = (c00[0] + c00[1] * math.cos(a) + c00[2] * math.cos(b) + c00[3] * math.cos(a + b)) * scale
            tau0_range = [min(tau0_range[0], v), max(tau0_range[1], v)]
    return dict(q_init=q_init, tau_init=tau_init, tau2=m22 * scale, fit_gap=fit_gap, solutions=solutions,
                tau0_range=tau0_range, tau1_range=tau1_range, scale=scale)




def time_constants_section(robomill, source):
    tc = time_constants(robomill, source)
    pt = PAPER["time_constants"]
    out = [f"tau = J Ra / (Km Kb) with J = M_jj of `planar3r_rigid` (Ra / (Km Kb) = {fmt(tc['scale'], 's/(kg m^2)', 6)}).", "",
           "| joint | paper (s) | robomill at the initial pose (s) |", "|---|---|---|"]
    out += [f"| q{j} | {pt[j]} | {fmt(tc['tau_init'][j], '', 4)} |" for j in range(3)]
    out += ["", f"The initial pose is q = ({', '.join(fmt(v, '', 6) for v in tc['q_init'])}) rad. M_22 does not depend on "
            f"the pose: tau_2 = {fmt(tc['tau2'], 's', 4)} everywhere, {pt[2]} s to the paper's two decimals. Over the joint "
            f"space tau_1 spans {fmt(tc['tau1_range'][0], '', 4)} to {fmt(tc['tau1_range'][1], 's', 4)} and tau_0 "
            f"{fmt(tc['tau0_range'][0], '', 4)} to {fmt(tc['tau0_range'][1], 's', 4)} (M_00 and M_11 fitted to `robomill "
            f"inspect` at six poses, within {fmt(tc['fit_gap'], 'kg m^2', 2)} of it at a seventh)."]
    if not tc["solutions"]:
        return out + ["", "No pose gives the paper's tau_0 and tau_1 together."], tc
    out += ["", "Two time constants, two unknowns (q1, q2; q0 does not enter M): wherever both values lie in those "
            "ranges the equations have solutions, so finding them confirms nothing about the paper's model; it says "
            "only where its inertias would occur. Each, with q0 set so that link 3 points down (q0 + q1 + q2 = -pi / 2, as "
            "in the cases), and the tool point there (`robomill inspect`):", "",
            "| q1 (rad) | q2 (rad) | tau_0, tau_1, tau_2 there (s) | q0 (rad) | tool point (m) | plausible |",
            "|---|---|---|---|---|---|"]
    plausible = []
    for q1, q2, taus in tc["solutions"]:
        q0 = -math.pi / 2 - q1 - q2
        q0 = math.atan2(math.sin(q0), math.cos(q0))
        x, y = pm.inspect(robomill, "planar3r_rigid", [q0, q1, q2])["outputs"]["tcp"]["position"][:2]
        ok = x > 0 and y < 0  # in front of the base and below it, as a workpiece on a table
        if ok:
            plausible.append((q0, q1, q2, x, y, taus))
        out.append(f"| {fmt(q1, '', 5)} | {fmt(q2, '', 5)} | {', '.join(fmt(v, '', 4) for v in taus)} | {fmt(q0, '', 4)} | "
                   f"({fmt(x, '', 3)}, {fmt(y, '', 3)}) | {'yes' if ok else 'no'} |")
    out += ["", "('plausible': the tool in front of the base and below it, link 3 down.)"]
    gap = min(math.hypot(q1 - tc["q_init"][1], q2 - tc["q_init"][2]) for q1, q2, _ in tc["solutions"])
    out += ["", f"The nearest is {fmt(gap, 'rad')} from the cases' initial pose in (q1, q2)."]
    tc["plausible"] = plausible
    return out, tc


def build(results, cases, robomill, source):
    COMPUTED.clear()
    lit_cases = os.path.join(cases, "literal")
    readings = [Reading("V/rad", results, cases), Reading("N m/rad", os.path.join(results, "literal"), lit_cases)]
    v, lit = readings
    rpm = float(v.case("milling_spring_rigid", "milling", "spindle_speed_rpm") or 8000)
    teeth = float(v.case("milling_spring_rigid", "milling", "tool", "teeth") or 1)
    ctx = dict(rpm=rpm, radius=float(v.case("milling_spring_rigid", "milling", "tool", "diameter") or 0.01) / 2,
               start=float(v.case("tracking_rigid", "controller", "start_time") or 0.05),
               depth=float(v.case("milling_spring_rigid", "milling", "axial_depth") or 5e-5),
               v=v.v_ref("milling_rigid"), v_lit=lit.v_ref("milling_rigid"))
    ctx["feed"], ctx["feed_lit"] = ctx["v"] * 60 / (rpm * teeth), ctx["v_lit"] * 60 / (rpm * teeth)
    lines = ["# The seed paper's claims beside robomill's runs, read both ways", "",
             "Computed by `tools/paper_report.py` from the run files in this directory and the models (`robomill "
             "inspect`, `robomill modes`); checked against them by `paper_report.py --check` (the main job runs it). "
             "Each claim under both readings of Appendix C's gains: V/rad (`cases/paper/`, the runs here) and N m/rad "
             "as printed (`cases/paper/literal/`, the runs in `literal/`), and which of them reproduces the paper. "
             "The rigid and flexible curves of each picture coincide where this table says the difference is small: "
             "the pictures mark it (plot_machining.py).", "",
             "| claim | paper | V/rad (cases/paper) | N m/rad (cases/paper/literal) | reproduced by |", "|---|---|---|---|---|"]
    verdicts = []
    for claim, paper, f in CLAIMS:
        (tv, ov), (tn, on) = f(v, ctx), f(lit, ctx)
        verdicts.append(which(ov, on))
        lines.append(f"| {claim} | {paper} | {tv} | {tn} | {which(ov, on)} |")
    lines += ["", f"Of these {fmt(len(CLAIMS))} rows, " + ", ".join(
        f"{fmt(verdicts.count(k))} are reproduced by {k}" if k not in ("neither", "not run") else
        f"{fmt(verdicts.count(k))} by {k}" if k == "neither" else f"{fmt(verdicts.count(k))} are not run"
        for k in ("N m/rad (literal)", "V/rad", "both", "neither", "not run") if verdicts.count(k)) +
        "." + (" Every row reproduced by neither reading is a difference the paper sees between the flexible robot "
               "and the rigid one: here the two coincide (the links' stiffness and first modes, below, are far "
               "from the servo loop's)." if all(compares(c) for (c, _, _), w in zip(CLAIMS, verdicts) if w == "neither")
               else "")]
    if robomill != "-":
        model, facts = model_section(robomill, source, lit_cases, cases, results, ctx)
        lines += ["", "## The model's numbers (Sections I-III, Appendices A-C)", ""] + model
    conv_text, conv = convergence_section(results, ctx)
    lines += ["", "## Fig. 19 at steps per revolution where the force has converged", ""] + conv_text
    steps = steps_rule_section(results, conv, ctx)
    if steps:
        lines += ["", "## Section II.C: at least 30 steps per revolution", ""] + steps
    lines += ["", "## Instead of the spring: force compensation and the force loop (V/rad)", ""] + \
        controls_section(results, cases, ctx)
    lines += ["", "## The outlook: stability lobes (V/rad, rigid links)", ""] + lobes_section(results, ctx)
    if robomill != "-":
        tc_text, _ = time_constants_section(robomill, source)
        lines += ["", "## Appendix C: joint time constants", ""] + tc_text
        lines += ["", "### The cases at the plausible pose", ""] + pose_section(results, cases, robomill, ctx)
    # a magnitude's bars inside a table cell would split the cell: escaped there
    lines = [re.sub(r"\|([^|\s][^|]*?[^|\s]|F)\|(?=[\s,.;:)])", r"\|\1\|", line) if line.startswith("| ") else line
             for line in lines]
    return "\n".join(lines) + "\n"


def pose_section(results, cases, robomill, ctx):
    """The rigid milling cases again at the plausible time-constant pose (cases/paper/pose/)."""
    pose_dir = os.path.join(cases, "pose")
    q = pm.case_value(pose_dir, "milling_rigid.toml", "initial")
    if not q or not os.path.isdir(os.path.join(results, "pose")):
        return ["Not run (pose/)."]
    q = [float(q[f"q{j}"]) for j in range(3)]
    ins = pm.inspect(robomill, "planar3r_rigid", q)
    spec = pm.model_spec(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."), "planar3r_rigid")
    par = {k: float(v) for k, v in spec["parameters"].items()}
    taus = [ins["mass_matrix"][j][j] * par["Ra"] / (par["Km"] * par["Kb"]) for j in range(3)]
    x, y = ins["outputs"]["tcp"]["position"][:2]
    out = [f"`cases/paper/pose/`: the rigid milling cases, without and with the spring, under both readings, at q = "
           f"({', '.join(fmt(v, '', 5) for v in q)}) rad, the tool point at ({fmt(x, '', 4)}, {fmt(y, '', 4)}) m, where "
           f"tau = {', '.join(fmt(v, '', 4) for v in taus)} s; the workpiece and the spring's rest moved with the tool.", "",
           "| reading | pose | y error at the end (mm) | x error at the end (mm) | x speed, last second (mm/s) | "
           "mean |F|, last second, without / with the spring (N) | radial immersion at the end |", "|---|---|---|---|---|---|---|"]
    ratios = []
    for label, here, there in (("V/rad", results, os.path.join(results, "pose")),
                               ("N m/rad", os.path.join(results, "literal"), os.path.join(results, "pose"))):
        prefix = "" if label == "V/rad" else "literal_"
        for pose, m, sp in (("initial", Run(os.path.join(here, "milling_rigid")), Run(os.path.join(here, "milling_spring_rigid"))),
                            ("time constants", Run(os.path.join(there, prefix + "milling_rigid")),
                             Run(os.path.join(there, prefix + "milling_spring_rigid")))):
            if not (m.ok and sp.ok):
                out.append(f"| {label} | {pose} | not run | | | | |")
                continue
            t_end = m.t()[-1]
            tt, xx = rows_between(m.t(), m.t(), t_end - 1.0), rows_between(m.t(), m.c["tcp_x"], t_end - 1.0)
            out.append(f"| {label} | {pose} | {fmt(m.error('y')[-1] * 1e3)} | {fmt(m.error('x')[-1] * 1e3)} | "
                       f"{fmt((xx[-1] - xx[0]) / (tt[-1] - tt[0]) * 1e3)} | "
                       f"{fmt(mean(rows_between(m.t(), m.force(), t_end - 1.0)))} / "
                       f"{fmt(mean(rows_between(sp.t(), sp.force(), t_end - 1.0)))} | {fmt(pm.radial_immersion(m, ctx['radius']))} |")
            ratios.append((m.error("y")[-1], m.error("x")[-1]))
    if len(ratios) == 4:
        out += ["", "At this pose the y error at the end is " + " and ".join(
            f"{fmt(ratios[k + 1][0] / ratios[k][0], '', 2)} x ({name})" for k, name in ((0, "V/rad"), (2, "N m/rad"))) +
            " that at the cases' initial pose, the x error " + " and ".join(
            f"{fmt(ratios[k + 1][1] / ratios[k][1], '', 2)} x" for k in (0, 2)) +
            f"; the literal reading's y deviation is {fmt(abs(ratios[2][0]) * 1e3, 'mm')} at the initial pose and "
            f"{fmt(abs(ratios[3][0]) * 1e3, 'mm')} at this one, against the paper's 0.01 m: the drift of Figs. 14-15 "
            "depends on the pose (the inertias and the Jacobian) as well as on the gains' units."]
    return out


REFERENCE = re.compile(r"(?:Figs?\.|Sections?|Eqs?\.|Appendix|issue)\s*[\dIVX.]+(?:\s*[-–]\s*\d+)?(?:\s*(?:and|,)\s*\d+)*"
                       r"|\b(?:links?|joints?)\s+\d(?:\s*(?:,|and)\s*\d)*|\^\d|\b0 dB|pi / 2|2 pi / N|1 - cos|N/4")
NUMBER = r"(?<![\w.])\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w.])"


def lint(text):
    """The numbers in `text` that are neither computed (COMPUTED) nor the paper's (QUOTES) nor a
    reference ("Fig. 13", "Section II.C", "joints 0, 1", units such as m^2): [(line number, token)]."""
    known = set(COMPUTED)
    quotes = re.compile("|".join(r"(?<![\w.])" + re.escape(q.lstrip("+")) + r"(?![\w.])"
                                 for q in sorted(QUOTES, key=len, reverse=True)))
    bad = []
    for no, line in enumerate(text.splitlines(), 1):
        rest = quotes.sub(" ", REFERENCE.sub(" ", line))
        bad += [(no, tok) for tok in re.findall(NUMBER, rest) if tok not in known]
    return bad


def main(argv):
    check = None
    if "--check" in argv:
        i = argv.index("--check")
        if i + 1 >= len(argv):
            sys.exit(__doc__)
        check, argv = argv[i + 1], argv[:i] + argv[i + 2:]
    if len(argv) not in (4, 5):
        sys.exit(__doc__)
    results, cases, robomill = argv[1:4]
    source = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    out = argv[4] if len(argv) == 5 else os.path.join(results, "report.md")
    text = build(results, cases, robomill, source)
    stray = lint(text)
    if check is None:
        if stray:
            sys.exit("paper_report.py: numbers not computed: " + ", ".join(f"line {n}: {t}" for n, t in stray))
        tmp = out + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, out)
        return
    with open(check) as f:
        given = f.read().splitlines()
    want = text.splitlines()
    diff = [(k + 1, a, b) for k, (a, b) in enumerate(zip(given, want)) if a != b]
    if len(given) != len(want):
        diff.append((min(len(given), len(want)) + 1, f"{len(given)} lines", f"{len(want)} lines"))
    for n, tok in stray:
        print(f"{check}: line {n}: '{tok}' is not a computed number, a quote of the paper or a reference")
    for n, a, b in diff:
        print(f"{check}: line {n} differs from the run files:\n  report: {a[:400]}\n  runs:   {b[:400]}")
    if diff or stray:
        sys.exit(1)
    print(f"{check}: every line matches the run files ({len(want)} lines, {len(set(COMPUTED))} numbers)")


if __name__ == "__main__":
    main(sys.argv)
