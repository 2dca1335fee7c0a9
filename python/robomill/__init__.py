"""robomill from Python: a model's equations of motion and modes, simulation cases, sweeps,
milling runs and stability lobes.

    import robomill
    m = robomill.load("planar3r_rigid")          # or a model file: robomill.load("arm.toml")
    M = m.mass_matrix([0.1, 0.2, 0.3])
    series, summary = robomill.simulate("cases/paper/tracking_rigid.toml")

See docs/python.md. Mistakes in the input raise ValueError with the CLI's message (FILE:LINE
where there is one); a simulation that stops early raises SimulationError, which holds what it
had computed.
"""
# The helper modules under private names, so that the package's namespace is robomill's own
# (dir(robomill), tab completion in a notebook).
import csv as _csv
import json as _json
import math as _math
import os as _os
import tempfile as _tempfile
import warnings as _warnings

import numpy as _np

from ._robomill import Model, __version__, abi_version, load, shipped_models
from . import _robomill

__all__ = ["Model", "load", "shipped_models", "simulate", "sweep", "mill", "lobes", "stability", "import_urdf", "read_run",
           "SimulationError", "abi_version", "__version__"]


class SimulationError(RuntimeError):
    """A run (or some runs of a sweep) that did not complete. `series` and `summary` (simulate) or
    `table` and `counts` (sweep) hold what was computed."""

    def __init__(self, message, **results):
        super().__init__(message)
        for key, value in results.items():
            setattr(self, key, value)


def _read_csv_columns(path):
    """{column: numpy array} of a CSV file with a header; columns that are not all numbers stay strings."""
    with open(path, newline="") as f:
        rows = list(_csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    columns = {}
    for k, name in enumerate(header):
        cells = [r[k] if k < len(r) else "" for r in body]
        try:
            columns[name] = _np.array([float(c) for c in cells], dtype=float)
        except ValueError:
            columns[name] = _np.array(cells, dtype=str)
    return columns


def read_run(run_dir):
    """(series, summary) of a run directory written by `robomill simulate` or simulate():
    timeseries.csv as {column: numpy array}, summary.json as a dict (with 'surface', the columns
    of surface.csv, when the run cut a surface)."""
    series = _read_csv_columns(_os.path.join(run_dir, "timeseries.csv"))
    with open(_os.path.join(run_dir, "summary.json")) as f:
        summary = _json.load(f)
    surface = _os.path.join(run_dir, "surface.csv")
    if _os.path.exists(surface):
        summary["surface"] = _read_csv_columns(surface)
    return series, summary


def simulate(case, out=None):
    """Runs a case file as `robomill simulate CASE --out OUT` does (same files in OUT; no PNG).

    Returns (series, summary): the time series as {column: numpy array} and summary.json as a
    dict. out=None: the files go to a temporary directory, removed afterwards. A run that stops
    early raises SimulationError (with .series and .summary); Ctrl-C stops the run after its
    current step and raises KeyboardInterrupt."""
    return _run_case(_robomill._simulate, "simulation", case, out)


def _run_case(runner, what, case, out):
    """runner(case, dir) writes a run directory and returns its status; (series, summary) read back."""
    case = _os.fspath(case)
    if out is None:
        with _tempfile.TemporaryDirectory(prefix="robomill-") as tmp:
            return _run_case(runner, what, case, tmp)
    out = _os.fspath(out)
    state = runner(case, out)
    series, summary = read_run(out)
    if state["status"] == "interrupted":
        time = series.get("t_s", series.get("t", []))
        end = summary.get("end_time", time[-1] if len(time) else _math.nan)
        raise KeyboardInterrupt("%s interrupted at t = %g s" % (what, end))
    if state["status"] != "complete":
        raise SimulationError("%s: %s stopped early (%s): %s" % (case, what, state["status"], state["message"]),
                              series=series, summary=summary)
    return series, summary


def mill(case, out=None):
    """Runs a milling case file on its modal tool as `robomill mill CASE --out OUT` does (the same
    files in OUT; no PNG).

    Returns (series, summary): timeseries.csv as {column: numpy array} (t_s, tool_x_m, tool_y_m,
    deflection_x_m, deflection_y_m, Fx_N, Fy_N, Fz_N) and summary.json as a dict (the chatter
    verdict: 'verdict', 'kind', 'metric', 'multiplier', ...; 'surface', the columns of
    surface.csv). out=None: a temporary directory, removed afterwards. A run that stops early
    raises SimulationError (with .series and .summary); Ctrl-C ends the run after its current step
    and raises KeyboardInterrupt."""
    return _run_case(_robomill._mill, "milling run", case, out)


def _axis_text(key, values):
    if isinstance(values, str):
        return "%s=%s" % (key, values)
    values = list(values)
    if not values:
        raise ValueError("sweep: axis '%s' has no values" % key)
    return "%s=%s" % (key, ",".join(repr(float(v)) for v in values))


def sweep(case, vary, out, threads=2, summary_only=False, resume=False, fresh=False, run_timeout=0.0):
    """Runs a case over a grid, as `robomill sweep CASE --vary ... --out OUT` does.

    vary: {key: values} (a list of numbers, or "FIRST:LAST:COUNT[:log]"), or a list of
    "KEY=..." strings as given to --vary. Returns (table, counts): OUT/sweep.csv as
    {column: numpy array} and the counts of runs (runs, complete, failed, interrupted_runs,
    not_run, kept, ran). Runs that did not complete raise SimulationError (with .table and
    .counts). Ctrl-C starts no further run, ends the runs in flight at their current step
    ("interrupted" in sweep.csv, their rows kept), writes sweep.csv and OUT/summary.json and raises
    KeyboardInterrupt; the same call again redoes the interrupted and never-started runs."""
    if isinstance(vary, dict):
        axes = [_axis_text(k, v) for k, v in vary.items()]
    elif isinstance(vary, str):
        axes = [vary]
    else:
        axes = list(vary)
    out = _os.fspath(out)
    counts = _robomill._sweep(_os.fspath(case), axes, out, int(threads), bool(summary_only), bool(resume),
                              bool(fresh), float(run_timeout))
    table = _read_csv_columns(_os.path.join(out, "sweep.csv"))
    if counts.pop("interrupted"):
        raise KeyboardInterrupt("sweep interrupted: %d of %d runs complete, %d interrupted at their current step, "
                                "in %s/sweep.csv; the same call goes on"
                                % (counts["complete"], counts["runs"], counts["interrupted_runs"], out))
    if counts["complete"] < counts["runs"]:
        raise SimulationError("%s: %d of %d runs did not complete (see %s/sweep.csv)"
                              % (case, counts["runs"] - counts["complete"], counts["runs"], out),
                              table=table, counts=counts)
    return table, counts


def lobes(case, speeds_rpm, depth_max, method="sdm"):
    """Stability lobes of a milling case file, as `robomill lobes CASE --method METHOD` computes them.

    speeds_rpm: the spindle speeds (rpm); depth_max: the largest axial depth considered (m);
    method: "sdm" (semi-discretization), "fdm" (full discretization), "zoa" (zero-order) or
    "time-domain". Returns a dict of numpy arrays: spindle_speed_rpm, critical_depth_m (depth_max
    where the cut is stable up to it), bifurcation ("none", "hopf", "flip"); with sdm and fdm also
    depths_m and spectral_radius (speeds x depths); in the time domain metric, multiplier and runs.
    Ctrl-C stops between blocks of speeds and raises KeyboardInterrupt, whose .lobes holds the
    speeds done."""
    speeds = _np.atleast_1d(_np.asarray(speeds_rpm, dtype=float))
    if speeds.ndim != 1:
        raise ValueError("lobes: speeds_rpm must be a list of spindle speeds (rpm)")
    result = _robomill._lobes(_os.fspath(case), speeds.tolist(), float(depth_max), str(method))
    result["bifurcation"] = _np.array(result["bifurcation"], dtype=str)
    for key in ("metric", "multiplier"):
        if key in result:
            result[key] = _np.array(result[key], dtype=float)
    if "runs" in result:
        result["runs"] = _np.array(result["runs"], dtype=int)
    if result.pop("status") == "interrupted":
        error = KeyboardInterrupt("lobes interrupted after %d of %d speeds" % (len(result["spindle_speed_rpm"]), len(speeds)))
        error.lobes = result
        raise error
    return result


def stability(case, speeds_rpm, depth_max, along_path=0, method="sdm", controller="continuous", at_rpm=0.0,
              intervals=40, depth_steps=25, threads=2):
    """Pose-dependent stability lobes of a robot milling case, as `robomill stability` computes them
    (docs/stability.md): the closed loop (robot, motors, PID) linearized at the case's initial pose
    (along_path=0) or at `along_path` set points along its path, and at each pose the critical
    axial depth per spindle speed by semi- ("sdm") or full ("fdm") discretization.

    Returns a dict: spindle_speed_rpm, at_rpm (the one speed of critical_depth_at_rpm_m: the
    case's unless given), dropped_states, and poses, a list with per pose time_s, setpoint_m,
    feed, cutting, phi_start_deg, phi_exit_deg, states, critical_depth_m (per speed; NaN where the
    pose does not cut), bifurcation ("hopf", "flip", "none", "no_cut"), critical_depth_at_rpm_m,
    bifurcation_at_rpm and loop_eigenvalues (the closed loop without cutting, 1/s). The
    computation is not interrupted by Ctrl-C until it ends."""
    speeds = _np.atleast_1d(_np.asarray(speeds_rpm, dtype=float))
    if speeds.ndim != 1:
        raise ValueError("stability: speeds_rpm must be a list of spindle speeds (rpm)")
    result = _robomill._stability(_os.fspath(case), speeds.tolist(), float(depth_max), int(along_path), str(method),
                                  str(controller), float(at_rpm), int(intervals), int(depth_steps), int(threads))
    for pose in result["poses"]:
        pose["bifurcation"] = _np.array(pose["bifurcation"], dtype=str)
    return result


def import_urdf(urdf, tool, out=None, name=None, armature=None):
    """A model file (Eq.-6 transform chains) from a URDF robot, as `robomill import-urdf URDF --tool
    TOOL [--out OUT] [--armature JOINT=VALUE ...]` writes it: the text has been through the
    generator.

    tool: the URDF link whose frame carries the tool point `tcp`; name: the model's name (default
    the URDF robot's); armature: {URDF joint name: rotor inertia reflected to the joint, kg m^2
    (kg for a prismatic joint)}, added to its coordinate's diagonal of M (URDF has no such
    element). Returns a dict: name, toml (the model file's text), coordinates (int, one per moving
    joint), bodies (int, links with mass), warnings (what the URDF holds that the model does not).
    With `out` the file is written there (load it with robomill.load(out))."""
    armature = {str(k): float(v) for k, v in (armature or {}).items()}
    result = _robomill._import_urdf(_os.fspath(urdf), str(tool), "" if name is None else str(name), armature)
    for warning in result["warnings"]:
        _warnings.warn("%s: %s" % (_os.fspath(urdf), warning))
    if out is not None:
        out = _os.fspath(out)
        tmp = out + ".tmp-%d" % _os.getpid()
        with open(tmp, "w") as f:
            f.write(result["toml"])
        _os.replace(tmp, out)
    return result
