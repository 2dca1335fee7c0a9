#!/usr/bin/python3
"""docs/stability.md's table of the paper's spring robot (its lobes against the time domain, at 30
and 120 steps per revolution, and at 4000 rpm with the controller at 90 Hz) from the main job's
comparison.csv files (tools/lobes_vs_time_domain.py).

usage: stability_doc_table.py COMPARISON_DIR [--check DOC.md] [--transposed]
COMPARISON_DIR holds steps_30/, steps_120/ and, when run, steps_30_90hz/, steps_120_90hz/.
Prints the table; with --check, exits 1 (naming the rows) when DOC.md's table differs from it.
--transposed: the README's form, one column per speed (lobe and the two differences)."""
import csv
import os
import sys

HEADER = ("| rpm | lobe (mm) | time domain, 30 steps/rev (mm) | difference | time domain, 120 steps/rev (mm) | "
          "difference |")


def read(path):
    if not os.path.exists(path):
        return {}
    return {float(r["spindle_speed_rpm"]): r for r in csv.DictReader(open(path))}


def mm(v):
    return f"{float(v) * 1e3:.3f}"


def span(r):
    lo, hi = r["stable_m"], r["chatter_m"]
    if lo and hi:
        return f"{mm(lo)}–{mm(hi)}"
    return f"below {mm(hi)}" if hi else f"above {mm(lo)}"


def diff(r):
    """The middle of the time-domain interval against the lobe (from the csv's depths: its
    difference column is rounded to 1e-4, too coarse for the table's tenth of a percent)."""
    if not (r["stable_m"] and r["chatter_m"]):
        return "—"
    d = 0.5 * (float(r["stable_m"]) + float(r["chatter_m"])) / float(r["lobe_m"]) - 1
    return f"{d * 100:+.2f} %".replace("-", "−")


def table(base):
    runs = {n: read(os.path.join(base, f"steps_{n}", "comparison.csv")) for n in ("30", "120")}
    at90 = {n: read(os.path.join(base, f"steps_{n}_90hz", "comparison.csv")) for n in ("30", "120")}
    if not runs["30"] or not runs["120"]:
        sys.exit(f"{base}: no steps_30/comparison.csv or steps_120/comparison.csv")
    lines = [HEADER, "|---|---|---|---|---|---|"]
    for rpm in sorted(runs["30"]):
        cells = []
        for n in ("30", "120"):
            r = runs[n].get(rpm)
            if r is None:
                sys.exit(f"{base}/steps_{n}: no row at {rpm:g} rpm")
            d = diff(r)
            if rpm in at90[n]:
                h = at90[n][rpm]
                d += f" (controller at 90 Hz: {span(h)}, {diff(h)})"
            cells += [span(r), d]
        lines.append(f"| {rpm:g} | {mm(runs['30'][rpm]['lobe_m'])} | " + " | ".join(cells) + " |")
    return lines


def transposed(base):
    runs = {n: read(os.path.join(base, f"steps_{n}", "comparison.csv")) for n in ("30", "120")}
    if not runs["30"] or not runs["120"]:
        sys.exit(f"{base}: no steps_30/comparison.csv or steps_120/comparison.csv")
    speeds = sorted(runs["30"])

    def cell(r):
        return diff(r) if r["stable_m"] and r["chatter_m"] else span(r)
    return ["| rpm | " + " | ".join(f"{v:g}" for v in speeds) + " |", "|---|" + "---|" * len(speeds),
            "| lobe (mm) | " + " | ".join(mm(runs["30"][v]["lobe_m"]) for v in speeds) + " |",
            "| time domain, 30 steps/rev (the chart's) | " + " | ".join(cell(runs["30"][v]) for v in speeds) + " |",
            "| time domain, 120 steps/rev | " + " | ".join(cell(runs["120"][v]) for v in speeds) + " |"]


def main(argv):
    form = table
    if "--transposed" in argv:
        form, argv = transposed, [a for a in argv if a != "--transposed"]
    if len(argv) not in (2, 4) or (len(argv) == 4 and argv[2] != "--check"):
        sys.exit(__doc__)
    want = form(argv[1])
    if len(argv) == 2:
        print("\n".join(want))
        return
    doc = open(argv[3]).read().splitlines()
    if want[0] not in doc:
        sys.exit(f"{argv[3]}: no table headed '{want[0]}'")
    at = doc.index(want[0])
    given = doc[at:at + len(want)]
    bad = [(at + k + 1, g, w) for k, (g, w) in enumerate(zip(given, want)) if g != w]
    if len(given) < len(want) or (at + len(want) < len(doc) and doc[at + len(want)].startswith("|")):
        bad.append((at + len(given) + 1, "(rows)", f"{len(want) - 2} rows"))
    for line, g, w in bad:
        print(f"{argv[3]}:{line}: the table differs from the main job's runs\n  doc:  {g}\n  runs: {w}")
    if bad:
        sys.exit(1)
    print(f"{argv[3]}: the table matches {argv[1]} ({len(want) - 2} rows)")


if __name__ == "__main__":
    main(sys.argv)
