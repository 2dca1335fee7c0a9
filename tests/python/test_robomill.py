"""`import robomill`: the Python module against independent references (closed forms, the CLI's own
output, a conservation law). Run by ctest (test `python_module`) with PYTHONPATH=build/python and
ROBOMILL_CLI set; alone: PYTHONPATH=build/python ROBOMILL_CLI=build/robomill /usr/bin/python3 -m pytest tests/python
"""
import json
import math
import os
import re
import subprocess

import numpy as np
import pytest

import robomill

SOURCE = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("ROBOMILL_CLI", os.path.join(SOURCE, "build", "robomill"))


def cli(*args):
    return subprocess.run([CLI, *args], check=True, capture_output=True, text=True).stdout


def write(path, text):
    path.write_text(text)
    return str(path)


# ---------------------------------------------------------------- models

def test_names():
    m = robomill.load("planar3r_rigid")
    assert m.name == "planar3r_rigid"
    assert m.coordinates == ["q0", "q1", "q2"]
    assert len(m.inputs) > 0 and len(m.parameters) > 0 and "tcp" in m.outputs
    assert set(m.parameter_values) == set(m.parameters)
    assert "pendulum" in robomill.shipped_models()


def test_pendulum_closed_form():
    # models/pendulum.toml: m L^2 qdd = -m g L sin(q) + torque; T = m L^2 qd^2 / 2, V = -m g L cos(q)
    m = robomill.load("pendulum")
    m.set_parameters({"L": 0.7, "m": 2.5, "g": 9.5})
    L, mass, g = 0.7, 2.5, 9.5
    for q, qd, tau in [(0.3, 1.2, 0.0), (-2.0, -0.4, 1.5), (3.0, 0.0, -0.7)]:
        M = m.mass_matrix([q])
        assert M.shape == (1, 1)
        assert M[0, 0] == pytest.approx(mass * L * L, rel=1e-14)
        f = m.forces([q], [qd], u=[tau])
        assert f.shape == (1,)
        assert f[0] == pytest.approx(-mass * g * L * math.sin(q) + tau, rel=1e-13, abs=1e-13)
        e = m.energy([q], [qd])
        assert e["kinetic"] == pytest.approx(0.5 * mass * L * L * qd * qd, rel=1e-14, abs=1e-14)
        assert e["potential"] == pytest.approx(-mass * g * L * math.cos(q), rel=1e-13, abs=1e-13)
        assert e["total"] == pytest.approx(e["kinetic"] + e["potential"], rel=1e-15)
    assert m.parameter_values["L"] == 0.7


def test_double_pendulum_mass_matrix_and_tip():
    # models/double_pendulum.toml: textbook closed form with relative angles from the downward vertical
    m = robomill.load("double_pendulum")
    p = m.parameter_values
    L1, L2, m1, m2 = p["L1"], p["L2"], p["m1"], p["m2"]
    q, qd = np.array([0.6, -1.1]), np.array([0.4, 0.9])
    c2 = math.cos(q[1])
    M_ref = np.array([[(m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * c2, m2 * L2**2 + m2 * L1 * L2 * c2],
                      [m2 * L2**2 + m2 * L1 * L2 * c2, m2 * L2**2]])
    np.testing.assert_allclose(m.mass_matrix(q), M_ref, rtol=1e-13, atol=1e-13)
    tip = m.output("tip", q, qd)
    a1, a12 = q[0], q[0] + q[1]
    np.testing.assert_allclose(tip["position"], [L1 * math.sin(a1) + L2 * math.sin(a12),
                                                 -L1 * math.cos(a1) - L2 * math.cos(a12), 0], atol=1e-14)
    R = tip["rotation"]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(R[:2, :2], [[math.cos(a12), -math.sin(a12)], [math.sin(a12), math.cos(a12)]], atol=1e-14)
    J = tip["jacobian"]
    assert J.shape == (6, 2)
    # a second method: central differences of the position
    h = 1e-6
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        fd = (m.output("tip", q + dq, qd)["position"] - m.output("tip", q - dq, qd)["position"]) / (2 * h)
        np.testing.assert_allclose(J[:3, k], fd, atol=1e-8)
    np.testing.assert_allclose(tip["velocity"], J[:3] @ qd, atol=1e-14)
    np.testing.assert_allclose(tip["angular_velocity"], [0, 0, qd.sum()], atol=1e-14)


def test_mass_matrix_and_forces_equal_cli_inspect():
    m = robomill.load("planar3r_rigid")
    q, qd = [0.3, -0.8, 1.1], [0.5, -0.2, 0.7]
    inspect = json.loads(cli("inspect", "planar3r_rigid", "--q", ",".join(map(repr, q)), "--qd", ",".join(map(repr, qd))))
    np.testing.assert_allclose(m.mass_matrix(q), np.array(inspect["mass_matrix"]), rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(m.forces(q, qd), np.array(inspect["forces"]), rtol=1e-15, atol=1e-15)
    e = m.energy(q, qd)
    assert e["kinetic"] == pytest.approx(inspect["kinetic_energy"], rel=1e-15)
    assert e["potential"] == pytest.approx(inspect["potential_energy"], rel=1e-15)
    tcp = m.output("tcp", q, qd)
    for key in ("position", "rotation", "velocity", "angular_velocity", "jacobian"):
        np.testing.assert_allclose(tcp[key], np.array(inspect["outputs"]["tcp"][key]), rtol=1e-15, atol=1e-15)


def test_model_file_compiled_on_first_use_equals_shipped():
    from_file = robomill.load(os.path.join(SOURCE, "models", "double_pendulum.toml"))
    shipped = robomill.load("double_pendulum")
    q, qd = [0.2, 0.5], [1.0, -0.3]
    np.testing.assert_array_equal(from_file.mass_matrix(q), shipped.mass_matrix(q))
    np.testing.assert_array_equal(from_file.forces(q, qd), shipped.forces(q, qd))


def test_bad_input_raises_value_error(tmp_path):
    m = robomill.load("pendulum")
    with pytest.raises(ValueError, match="q has 2 entries; model pendulum has 1"):
        m.mass_matrix([0.1, 0.2])
    with pytest.raises(ValueError, match="u has 0 entries"):
        m.forces([0.1], [0.0], u=[])
    with pytest.raises(ValueError, match=r"qd\[0\] \(theta\) is not a finite number"):
        m.energy([0.1], [math.nan])
    with pytest.raises(ValueError, match="no output 'hand'"):
        m.output("hand", [0.1], [0.0])
    with pytest.raises(ValueError, match="no parameter 'Lx'"):
        m.set_parameters({"L": 3.0, "Lx": 1.0})
    assert m.parameter_values["L"] == 1.0  # nothing changed by the refused call
    with pytest.raises(ValueError, match="not a finite number"):
        m.set_parameters({"L": math.inf})
    with pytest.raises(ValueError, match="unknown model 'no_such_robot'"):
        robomill.load("no_such_robot")
    model_file = write(tmp_path / "broken.toml", 'name = "broken"\n[parameters]\nL = "oops"\n')
    with pytest.raises(ValueError, match=re.escape(model_file) + r":\d+"):
        robomill.load(model_file)
    case = write(tmp_path / "bad.toml", 'model = "pendulum"\nduration = 1.0\noutput_step = -0.01\n')
    with pytest.raises(ValueError, match=re.escape(case) + r":3"):
        robomill.simulate(case)
    with pytest.raises(ValueError):
        robomill.simulate(str(tmp_path / "missing.toml"))


# ---------------------------------------------------------------- URDF

def test_imported_cart_pendulum_has_its_closed_form_dynamics(tmp_path):
    # Reference: the cart-pendulum's closed form (tests/data/urdf/cart_pendulum.urdf: cart 3 kg on
    # a rail along x, pendulum 2 kg with its centre 0.4 m below the pivot, Iyy 0.02 kg m^2, gravity -z):
    # M = [[m1 + m2, -m2 l cos th], [-m2 l cos th, m2 l^2 + Iyy]], f at rest = [0, -m2 g l sin th]
    urdf = os.path.join(SOURCE, "tests", "data", "urdf", "cart_pendulum.urdf")
    r = robomill.import_urdf(urdf, "bob", out=tmp_path / "cart.toml")
    assert r["coordinates"] == 2 and r["bodies"] == 2 and r["name"] == "cart_pendulum"
    assert (tmp_path / "cart.toml").read_text() == r["toml"]
    m = robomill.load(str(tmp_path / "cart.toml"))
    m1, m2, l, Iyy, g = 3.0, 2.0, 0.4, 0.02, 9.81
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(-2, 2, 2)
        c, s = math.cos(q[1]), math.sin(q[1])
        assert m.mass_matrix(q) == pytest.approx(np.array([[m1 + m2, -m2 * l * c], [-m2 * l * c, m2 * l * l + Iyy]]),
                                                 rel=1e-13, abs=1e-13)
        assert m.forces(q, [0.0, 0.0]) == pytest.approx([0.0, -m2 * g * l * s], abs=1e-12)


def test_import_urdf_refuses_what_it_cannot_import(tmp_path):
    urdf = os.path.join(SOURCE, "tests", "data", "urdf", "arm6.urdf")
    with pytest.raises(ValueError, match="the tool link 'spindle' is not a link of the robot"):
        robomill.import_urdf(urdf, "spindle", out=tmp_path / "never.toml")
    assert not (tmp_path / "never.toml").exists()
    text = open(urdf).read().replace('type="continuous"', 'type="floating"  ', 1)
    bad = write(tmp_path / "floating.urdf", text)
    with pytest.raises(ValueError, match=r"floating.urdf:\d+"):
        robomill.import_urdf(bad, "tool0")


# ---------------------------------------------------------------- modes and receptance

def one_element_cantilever(m):
    """The textbook one-element Hermite cantilever (tip deflection and rotation; consistent mass):
    K = EI/L^3 [[12, -6L], [-6L, 4L^2]], M = rho A L/420 [[156, -22L], [-22L, 4L^2]]; bending
    frequencies from det(K - w^2 M) = 0; axial sqrt(3 E / rho) / L and torsion
    sqrt(3 G J / (rho (Iyy + Izz))) / L (one linear element with consistent mass); tip statics
    L^3 / (3 E I) and L / (E A)."""
    p = m.parameter_values
    E, rho, A, I, L = p["E"], p["rho"], p["A"], p["Iyy"], p["L"]
    G = E / (2 * (1 + p["nu"]))
    K = E * I / L**3 * np.array([[12, -6 * L], [-6 * L, 4 * L * L]])
    M = rho * A * L / 420 * np.array([[156, -22 * L], [-22 * L, 4 * L * L]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    bending = np.sqrt(w2) / (2 * math.pi)
    axial = math.sqrt(3 * E / rho) / L / (2 * math.pi)
    torsion = math.sqrt(3 * G * p["J"] / (rho * (p["Iyy"] + p["Izz"]))) / L / (2 * math.pi)
    return bending, axial, torsion, L**3 / (3 * E * I), L / (E * A)


def test_cantilever_modes_equal_the_closed_form():
    m = robomill.load("cantilever_beam")
    bending, axial, torsion, _, _ = one_element_cantilever(m)
    d = m.modes()
    assert d["retained"] == m.coordinates and d["clamped"] == [] and d["warnings"] == []
    f = d["frequencies_hz"]
    # two bending planes (Iyy = Izz) each with the two bending frequencies, torsion between them,
    # axial last
    assert f[0] == pytest.approx(bending[0], rel=1e-12) and f[1] == pytest.approx(bending[0], rel=1e-12)
    assert f[2] == pytest.approx(torsion, rel=1e-12)
    assert f[3] == pytest.approx(bending[1], rel=1e-12) and f[4] == pytest.approx(bending[1], rel=1e-12)
    assert f[5] == pytest.approx(axial, rel=1e-12)
    # mass-normalized shapes: Phi^T M Phi = I with the model's own mass matrix
    Phi, M = d["shapes"], m.mass_matrix(m.initial_q)
    assert np.allclose(Phi.T @ M @ Phi, np.eye(6), atol=1e-10)


def test_cantilever_receptance_equals_statics_and_the_modal_sum():
    m = robomill.load("cantilever_beam")
    _, _, _, bending_flexibility, axial_flexibility = one_element_cantilever(m)
    r = m.frf("tip", [0.0, 700.0, 2000.0])
    H = r["receptance"]
    assert H.shape == (3, 3, 3) and H.dtype == np.complex128 and r["axes"] == "ground"
    # at 0 Hz: the static tip flexibility of an Euler-Bernoulli cantilever (exact for one element)
    assert H[0].real == pytest.approx(np.diag([axial_flexibility, bending_flexibility, bending_flexibility]),
                                      rel=1e-12, abs=1e-24)
    # an undamped system: H(w) = sum_k (J phi_k)(J phi_k)^T / (w_k^2 - w^2), the modes' route
    d = m.modes()
    J = m.output("tip", m.initial_q, np.zeros(6))["jacobian"][:3]
    w = 2 * math.pi * d["frequencies_hz"]
    for i, f in enumerate(r["frequencies_hz"]):
        s = 2 * math.pi * f
        modal = sum(np.outer(J @ phi, J @ phi) / (wk * wk - s * s) for wk, phi in zip(w, d["shapes"].T))
        assert np.allclose(H[i].real, modal, rtol=1e-9, atol=1e-9 * abs(modal).max())
        assert np.all(H[i].imag == 0)


def test_modes_and_frf_equal_the_cli(tmp_path):
    m = robomill.load("planar3r_flexible")
    d = m.modes(clamp=["q0", "q1", "q2"])
    j = json.loads(cli("modes", "planar3r_flexible", "--clamp", "q0,q1,q2"))
    assert d["clamped"] == j["clamped"] == ["q0", "q1", "q2"]
    assert d["frequencies_hz"] == pytest.approx(j["frequencies_hz"], rel=1e-12)
    for k, shape in enumerate(j["mode_shapes"]):
        assert d["retained"] == list(shape)
        assert d["shapes"][:, k] == pytest.approx(list(shape.values()), rel=1e-9, abs=1e-9 * abs(d["shapes"][:, k]).max())
    r = m.frf("tcp", np.linspace(10, 200, 5), clamp=["q0", "q1", "q2"], damping_ratio=0.02, axes="tool")
    cli("frf", "planar3r_flexible", "--frame", "tcp", "--clamp", "q0,q1,q2", "--freq", "10:200:5",
        "--damping-ratio", "0.02", "--axes", "tool", "--out", str(tmp_path))
    rows = np.loadtxt(tmp_path / "frf.csv", delimiter=",", skiprows=1)
    order = [(0, 0), (0, 1), (1, 0), (1, 1), (0, 2), (1, 2), (2, 0), (2, 1), (2, 2)]
    for i in range(5):
        for n, (a, b) in enumerate(order):
            h = r["receptance"][i, a, b]
            scale = abs(r["receptance"][i]).max()
            assert h.real == pytest.approx(rows[i, 1 + 2 * n], abs=1e-9 * scale)
            assert h.imag == pytest.approx(rows[i, 2 + 2 * n], abs=1e-9 * scale)


def test_modes_and_frf_refuse_bad_input():
    m = robomill.load("planar3r_flexible")
    with pytest.raises(ValueError, match="q9x"):
        m.modes(clamp=["q9x"])
    with pytest.raises(ValueError, match="has 2 entries"):
        m.modes(q=[0.0, 0.1])
    with pytest.raises(ValueError, match="no output frame 'nose'"):
        m.frf("nose", [10.0])
    with pytest.raises(ValueError, match="at least 0 Hz"):
        m.frf("tcp", [10.0, -1.0])
    with pytest.raises(ValueError, match="frequencies_hz\\[0\\]"):
        m.frf("tcp", [float("nan")])
    with pytest.raises(ValueError, match="damping_ratio"):
        m.frf("tcp", [10.0], damping_ratio=1.5)
    with pytest.raises(ValueError, match="axes 'world'"):
        m.frf("tcp", [10.0], axes="world")


# ---------------------------------------------------------------- lobes

SLOT = os.path.join(SOURCE, "cases", "benchmark", "sdm_1dof_slot.toml")


def test_zoa_lobe_bottoms_sit_on_the_closed_form_flat_limit():
    # Reference: closed form for one mode in the feed direction in slotting: mean directional
    # factor N Kn / 4 and min Re G = -1 / (4 k zeta (1 + zeta)), so a_lim = 8 k zeta (1 + zeta) / (N Kn)
    # (the case: 922 Hz, zeta 0.011, 0.03993 kg, 2 teeth, Kn 2e8 N/m^2)
    k = 0.03993 * (2 * math.pi * 922) ** 2
    flat = 8 * k * 0.011 * 1.011 / (2 * 2e8)
    r = robomill.lobes(SLOT, np.arange(5000, 25001, 5.0), depth_max=2e-3, method="zoa")
    a = r["critical_depth_m"]
    assert len(a) == 4001 and np.all(r["bifurcation"] == "none")
    bottoms = [a[i] for i in range(1, len(a) - 1) if a[i] <= a[i - 1] and a[i] <= a[i + 1] and a[i] < 2 * flat]
    assert len(bottoms) >= 4
    assert bottoms == pytest.approx([flat] * len(bottoms), rel=2e-3)
    assert a.min() >= flat * (1 - 1e-6)


def test_sdm_lobe_bottom_where_insperger_and_stepan_have_it(tmp_path):
    # Reference: the published SDM lobes of this benchmark (Insperger & Stepan 2004; Ding et al.
    # 2010, Fig. 2): the lowest bottom about 0.322 mm near 10100 rpm, above the ZOA flat limit 0.298 mm
    speeds = np.linspace(9600, 10600, 21)
    r = robomill.lobes(SLOT, speeds, depth_max=1e-3)
    i = int(np.argmin(r["critical_depth_m"]))
    assert abs(r["spindle_speed_rpm"][i] - 10100) <= 0.02 * 10100
    assert r["critical_depth_m"][i] == pytest.approx(0.322e-3, rel=0.03) and r["critical_depth_m"][i] > 0.298e-3
    assert r["bifurcation"][i] == "hopf"
    assert r["spectral_radius"].shape == (21, 101) and r["depths_m"][-1] == pytest.approx(1e-3)
    # the same numbers as the CLI's lobes.csv (10 digits)
    cli("lobes", SLOT, "--speeds", "9600:10600:21", "--depth-max", "1e-3", "--quiet", "--out", str(tmp_path))
    rows = np.genfromtxt(tmp_path / "lobes.csv", delimiter=",", names=True, dtype=None, encoding=None)
    assert r["critical_depth_m"] == pytest.approx(rows["critical_depth_m"], rel=1e-9)
    assert list(r["bifurcation"]) == list(rows["bifurcation"])


def test_lobes_refuse_bad_input():
    with pytest.raises(ValueError, match="method must be time-domain, sdm, fdm or zoa, got 'dde'"):
        robomill.lobes(SLOT, [10000.0], 1e-3, method="dde")
    with pytest.raises(ValueError, match="depth_max must be positive"):
        robomill.lobes(SLOT, [10000.0], -1e-3)
    with pytest.raises(ValueError, match="give at least one spindle speed"):
        robomill.lobes(SLOT, [], 1e-3)
    with pytest.raises(ValueError, match="not in \\(0, 1e6\\]"):
        robomill.lobes(SLOT, [10000.0, float("nan")], 1e-3)
    with pytest.raises(ValueError, match="depth_max must be at most 1 m"):
        robomill.lobes(SLOT, [10000.0], 2.0, method="time-domain")


# ---------------------------------------------------------------- robot stability

def test_robot_stability_of_the_feed_carriage_equals_the_modal_sdm_and_its_mode():
    # References: the same tool mode as a modal SDM problem (cases/benchmark/sdm_1dof_slot.toml:
    # 922 Hz, zeta 0.011, 0.03993 kg, slotting, 2 teeth) through robomill.lobes, against the
    # generated carriage model's closed loop; the loop's eigenvalues are that mode's,
    # -zeta w +- i w sqrt(1 - zeta^2)
    speeds = np.linspace(9600, 10600, 5)
    r = robomill.stability(os.path.join(SOURCE, "cases", "validation", "feed_carriage_slot.toml"), speeds, 1e-3)
    assert len(r["poses"]) == 1 and r["at_rpm"] == 10000.0
    pose = r["poses"][0]
    assert pose["cutting"] and pose["states"] == 2 and pose["phi_exit_deg"] == pytest.approx(180)
    modal = robomill.lobes(SLOT, speeds, depth_max=1e-3)
    assert pose["critical_depth_m"] == pytest.approx(modal["critical_depth_m"], abs=2e-7)
    assert list(pose["bifurcation"]) == list(modal["bifurcation"]) == ["hopf"] * 5
    w, zeta = 2 * math.pi * 922, 0.011
    lam = sorted(pose["loop_eigenvalues"], key=lambda z: z.imag)
    assert lam[1].real == pytest.approx(-zeta * w, rel=1e-9)
    assert lam[1].imag == pytest.approx(w * math.sqrt(1 - zeta * zeta), rel=1e-9)
    assert lam[0] == pytest.approx(lam[1].conjugate(), rel=1e-12)


def test_robot_stability_along_the_path_equals_the_cli(tmp_path):
    case = os.path.join(SOURCE, "cases", "paper", "milling_spring_rigid.toml")
    r = robomill.stability(case, [5000.0, 6000.0, 7000.0], 4e-3, along_path=3)
    cli("stability", case, "--speeds", "5000:7000:3", "--depth-max", "4e-3", "--along-path", "3", "--quiet",
        "--out", str(tmp_path))
    rows = np.genfromtxt(tmp_path / "lobes.csv", delimiter=",", names=True, dtype=None, encoding=None)
    assert len(r["poses"]) == 3 and len(rows) == 9
    for k, pose in enumerate(r["poses"]):
        mine = rows[rows["pose"] == k]
        assert pose["time_s"] == pytest.approx(mine["time_s"][0], rel=1e-9)
        assert pose["critical_depth_m"] == pytest.approx(mine["critical_depth_m"], rel=1e-9)
        assert list(pose["bifurcation"]) == list(mine["bifurcation"])


def test_robot_stability_refuses_bad_input():
    case = os.path.join(SOURCE, "cases", "paper", "milling_spring_rigid.toml")
    with pytest.raises(ValueError, match="method must be sdm or fdm, got 'zoa'"):
        robomill.stability(case, [6000.0], 4e-3, method="zoa")
    with pytest.raises(ValueError, match="depth_max must be a positive depth"):
        robomill.stability(case, [6000.0], 0.0)
    with pytest.raises(ValueError, match="along_path must be between"):
        robomill.stability(case, [6000.0], 4e-3, along_path=-2)
    with pytest.raises(ValueError, match="speeds_rpm: give 1 to 100000"):
        robomill.stability(case, [], 4e-3)
    with pytest.raises(ValueError, match="pd"):
        robomill.stability(case, [6000.0], 4e-3, controller="pd")


# ---------------------------------------------------------------- milling runs

def slot_at_depth(tmp_path, depth):
    text = open(SLOT).read()
    text, n = re.subn(r"(?m)^axial_depth\s*=.*$", "axial_depth = %r" % depth, text)
    assert n == 1
    return write(tmp_path / ("slot_%g.toml" % depth), text)


def test_mill_stable_cut_has_the_mean_slotting_forces_and_chatter_above_the_sdm_limit(tmp_path):
    # References: SDM's critical depth at the case's 10100 rpm (a second method) for the verdicts;
    # Altintas' mean slotting forces for a cut that repeats each tooth period (the regenerative
    # chip is then zero): |Fx| = N a c Kn / 4 and |Fy| = N a c Kt / 4, within 1.5 % (the
    # trochoidal chip of the surface model against c sin(phi))
    limit = robomill.lobes(SLOT, [10100.0], depth_max=1e-3)["critical_depth_m"][0]
    depth = 0.75 * limit
    series, summary = robomill.mill(slot_at_depth(tmp_path, depth))
    assert summary["status"] == "complete" and summary["verdict"] == "stable"
    last = 20 * summary["steps_per_tooth_period"]
    N, c, Kt, Kn = 2, 1e-4, 6e8, 2e8
    assert abs(series["Fx_N"][-last:].mean()) == pytest.approx(N * depth * c * Kn / 4, rel=0.015)
    assert abs(series["Fy_N"][-last:].mean()) == pytest.approx(N * depth * c * Kt / 4, rel=0.015)
    assert len(summary["surface"]["x_m"]) > 0
    out = tmp_path / "deep"
    series, summary = robomill.mill(slot_at_depth(tmp_path, 1.5 * limit), out=out)
    assert summary["verdict"] == "chatter" and summary["kind"] == "hopf"
    # the files robomill mill writes, and the same verdict from the CLI
    assert (out / "timeseries.csv").exists() and (out / "surface.csv").exists()
    assert "verdict: chatter" in cli("mill", slot_at_depth(tmp_path, 1.5 * limit), "--out", str(tmp_path / "cli"))


def test_mill_refuses_bad_input(tmp_path):
    with pytest.raises(ValueError, match=r"slot_-0.001.toml:\d+"):
        robomill.mill(slot_at_depth(tmp_path, -1e-3), out=tmp_path / "never")
    assert not (tmp_path / "never").exists()


# ---------------------------------------------------------------- simulation

def short_case(tmp_path, source, duration):
    text = open(os.path.join(SOURCE, source)).read()
    text, n = re.subn(r"(?m)^duration\s*=.*$", "duration = %r" % duration, text)
    assert n == 1
    return write(tmp_path / os.path.basename(source), text)


def read_summary(path):
    with open(path) as f:
        s = json.load(f)
    s.pop("wall_time_s")
    return s


@pytest.mark.parametrize("source,duration", [("tests/batch/pendulum_sweep.toml", 2.0),
                                             ("cases/paper/milling_rigid.toml", 0.3)])
def test_simulate_equals_cli(tmp_path, source, duration):
    case = short_case(tmp_path, source, duration)
    cli("simulate", case, "--out", str(tmp_path / "cli"), "--quiet")
    series, summary = robomill.simulate(case, out=tmp_path / "py")
    for name in ("timeseries.csv", "surface.csv"):
        a, b = tmp_path / "cli" / name, tmp_path / "py" / name
        assert a.exists() == b.exists()
        if a.exists():
            assert a.read_bytes() == b.read_bytes(), name
    assert read_summary(tmp_path / "cli" / "summary.json") == read_summary(tmp_path / "py" / "summary.json")
    # the returned arrays are the file's columns
    header = (tmp_path / "cli" / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert list(series) == header
    table = np.loadtxt(tmp_path / "cli" / "timeseries.csv", delimiter=",", skiprows=1)
    for k, name in enumerate(header):
        np.testing.assert_array_equal(series[name], table[:, k])
    assert summary["status"] == "complete" and summary["rows"] == len(series["t"])
    assert series["t"][-1] == pytest.approx(duration)
    # without out, nothing is left behind and the result is the same
    again, _ = robomill.simulate(case)
    np.testing.assert_array_equal(again["t"], series["t"])


def test_pendulum_run_keeps_its_energy(tmp_path):
    # conservation law: no torque, no friction; generalized-alpha with rho_inf = 1 (trapezoidal) at 2e-4 s
    case = short_case(tmp_path, "tests/batch/pendulum_sweep.toml", 5.0)
    series, _ = robomill.simulate(case)
    m = robomill.load("pendulum")
    e = [m.energy([q], [qd])["total"] for q, qd in zip(series["theta"], series["theta_dot"])]
    assert series["theta"][0] == 0.5
    assert max(abs(v - e[0]) for v in e) < 1e-6 * abs(e[0])


def test_failed_run_raises_with_what_it_had(tmp_path):
    case = write(tmp_path / "stiff.toml", 'model = "pendulum"\nduration = 1.0\noutput_step = 0.01\n'
                 '[initial]\ntheta = 3.0\ntheta_dot = 40.0\n'
                 '[integrator]\nmethod = "cvode"\nmax_steps = 5\n')
    with pytest.raises(robomill.SimulationError) as info:
        robomill.simulate(case)
    assert info.value.summary["status"] == "incomplete"
    assert len(info.value.series["t"]) >= 1


def test_sweep_runs_keep_their_energy(tmp_path):
    case = short_case(tmp_path, "tests/batch/pendulum_sweep.toml", 1.0)
    table, counts = robomill.sweep(case, {"parameters.L": [0.5, 2.0], "initial.theta": "0.2:0.4:2"},
                                   out=tmp_path / "sweep", threads=2)
    assert counts["runs"] == 4 and counts["complete"] == 4
    assert sorted(zip(table["parameters.L"], table["initial.theta"])) == [(0.5, 0.2), (0.5, 0.4), (2.0, 0.2), (2.0, 0.4)]
    assert list(table["status"]) == ["complete"] * 4
    m = robomill.load("pendulum")
    for r in range(4):
        series, summary = robomill.read_run(str(tmp_path / "sweep" / "runs" / ("%04d" % table["run"][r])))
        m.set_parameters({"L": table["parameters.L"][r]})
        assert series["theta"][0] == table["initial.theta"][r]
        e0 = m.energy([series["theta"][0]], [series["theta_dot"][0]])["total"]
        e1 = m.energy([series["theta"][-1]], [series["theta_dot"][-1]])["total"]
        assert abs(e1 - e0) < 1e-6 * abs(e0)
    with pytest.raises(ValueError, match="no_such_key"):
        robomill.sweep(case, {"parameters.no_such_key": [1, 2]}, out=tmp_path / "bad")


def interrupt_after_start(tmp_path, script, marker):
    """Runs `script` in a fresh interpreter, sends it SIGINT once `marker` exists, returns its stdout."""
    import signal
    import sys
    import time
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=env)
    deadline = time.monotonic() + 60
    while not os.path.exists(marker) and time.monotonic() < deadline and child.poll() is None:
        time.sleep(0.02)
    time.sleep(0.3)
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    assert child.returncode == 0, err
    return out


def test_ctrl_c_stops_a_simulation_and_keeps_its_rows(tmp_path):
    # 2000 s of pendulum at 2e-4 s: about ten seconds of wall time; interrupted once its file exists
    case = short_case(tmp_path, "tests/batch/pendulum_sweep.toml", 2000.0)
    out = tmp_path / "run"
    script = ("import robomill\n"
              "try:\n    robomill.simulate(%r, out=%r)\n    print('not interrupted')\n"
              "except KeyboardInterrupt as e:\n    print('interrupted:', e)\n" % (case, str(out)))
    # the rows stream into timeseries.csv.partial, renamed to timeseries.csv when the run ends
    printed = interrupt_after_start(tmp_path, script, str(out / "timeseries.csv.partial"))
    assert "interrupted: simulation interrupted at t = " in printed
    series, summary = robomill.read_run(str(out))
    assert summary["status"] == "interrupted"
    assert 0 < summary["end_time"] < 2000.0 and len(series["t"]) == summary["rows"]


def test_ctrl_c_stops_a_sweep_which_goes_on_afterwards(tmp_path):
    case = short_case(tmp_path, "tests/batch/pendulum_sweep.toml", 200.0)  # about 1 s per run
    out = tmp_path / "sweep"
    call = "robomill.sweep(%r, {'parameters.L': '0.5:2:8'}, out=%r, threads=2)" % (case, str(out))
    script = ("import robomill\n"
              "try:\n    %s\n    print('not interrupted')\n"
              "except KeyboardInterrupt as e:\n    print('interrupted:', e)\n" % call)
    printed = interrupt_after_start(tmp_path, script, str(out / "runs"))
    assert "interrupted: sweep interrupted" in printed
    done = robomill._read_csv_columns(str(out / "sweep.csv"))
    statuses = list(done["status"])
    assert statuses.count("complete") < 8
    # the runs in flight end as "interrupted" with their rows, the others were never started
    assert statuses.count("interrupted") >= 1
    assert statuses.count("complete") + statuses.count("interrupted") + statuses.count("not run") == 8
    assert '"status": "interrupted"' in open(out / "summary.json").read()
    # the same call again goes on and completes (the stop request does not stick)
    table, counts = eval(call)
    assert counts["complete"] == 8 and counts["kept"] < 8


# ---------------------------------------------------------------- docs/python.md runs

def test_docs_python_md_runs(tmp_path, monkeypatch):
    text = open(os.path.join(SOURCE, "docs", "python.md")).read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 3
    monkeypatch.chdir(SOURCE)
    namespace = {}
    try:
        for block in blocks:
            exec(compile(block, "docs/python.md", "exec"), namespace)
    finally:
        if "work" in namespace:  # the page's scratch directory
            import shutil
            shutil.rmtree(namespace["work"], ignore_errors=True)


# ---------------------------------------------------------------- a notebook user's reading

def test_namespace_holds_robomill_only_and_everything_has_a_docstring():
    # dir(robomill) is robomill's own: no helper modules under their usual names.
    public = [n for n in dir(robomill) if not n.startswith("_")]
    for helper in ("np", "os", "json", "csv", "math", "tempfile", "warnings"):
        assert helper not in public
    assert set(public) == set(robomill.__all__) - {"__version__"}
    # Every function and class, and every method and property of Model, says what it is beyond
    # pybind11's bare signature line.
    def text_of(obj):
        lines = [l for l in (obj.__doc__ or "").splitlines() if l.strip()]
        return [l for l in lines if not re.match(r"^\w+\(.*\)( -> .*)?$", l.strip())]
    for name in robomill.__all__:
        obj = getattr(robomill, name)
        if callable(obj):
            assert text_of(obj), name
    for name, member in vars(robomill.Model).items():
        if name.startswith("_"):
            continue
        assert text_of(member), "Model." + name
    # units and shapes where a user looks first
    assert "-f(q, 0)" in robomill.Model.forces.__doc__
    assert "(n, n)" in robomill.Model.mass_matrix.__doc__ and "N/m" in robomill.Model.tool_stiffness.__doc__


def test_gravity_torques_are_the_gradient_of_the_potential_energy():
    # Reference 1: the pendulum's closed form, m g L sin(q). Reference 2 (any rigid arm): the
    # torques that hold a conservative system still are dV/dq, here by central differences of
    # energy()'s potential (gravity only: planar3r_rigid has no springs).
    p = robomill.load("pendulum")
    mass, g, L = (p.parameter_values[k] for k in ("m", "g", "L"))
    for q in (-2.0, 0.4, 1.3):
        assert p.gravity_torques([q]) == pytest.approx([mass * g * L * math.sin(q)], rel=1e-13)
    arm = robomill.load("planar3r_rigid")
    q = np.array([-0.72, 1.57, -2.42])
    h = 1e-6
    grad = np.zeros(3)
    for i in range(3):
        dq = np.zeros(3)
        dq[i] = h
        grad[i] = (arm.energy(q + dq, np.zeros(3))["potential"] - arm.energy(q - dq, np.zeros(3))["potential"]) / (2 * h)
    assert arm.gravity_torques(q) == pytest.approx(grad, rel=1e-7, abs=1e-7)
    assert arm.gravity_torques(q) == pytest.approx(-arm.forces(q, np.zeros(3)), abs=0)


def test_tool_stiffness_is_the_joint_springs_seen_through_the_jacobian():
    # Reference: (J diag(k)^-1 J^T)^-1 from the EMA joint stiffnesses k_i of models/kr500_joint_compliant.toml
    # and the link-side Jacobian (motor sides clamped); the linearized stiffness adds gravity's
    # share, a few per mille of the springs (tests/runtime/linear/kr500_test.cpp), hence 2 %.
    m = robomill.load(os.path.join(SOURCE, "models", "kr500_joint_compliant.toml"))
    motors = ["th%d" % i for i in range(1, 7)]
    q = m.initial_q
    K_tool = m.tool_stiffness(q, "tcp", clamp=motors)
    assert K_tool.shape == (3, 3)
    k = np.array([m.parameter_values["k%d" % i] for i in range(1, 7)])
    J = m.output("tcp", q, np.zeros(len(q)))["jacobian"][:3, :6]
    expected = np.linalg.inv(J @ np.diag(1 / k) @ J.T)
    assert np.linalg.norm(K_tool - expected) < 0.02 * np.linalg.norm(expected)
    assert np.allclose(K_tool, K_tool.T, rtol=0, atol=1e-6 * np.abs(K_tool).max())
    # A rigid arm has no springs: the joints must be held by something, which it says.
    with pytest.raises(ValueError, match="not positive definite"):
        robomill.load("planar3r_rigid").tool_stiffness([-0.72, 1.57, -2.42], "tcp")


def test_inverse_kinematics_reaches_the_pose_forward_kinematics_gives():
    # Reference: forward kinematics (output()) at a known q; the IK starts elsewhere.
    arm = robomill.load("m20ia_rigid")
    n = len(arm.coordinates)
    q_ref = arm.initial_q + np.linspace(0.1, -0.15, n)
    pose = arm.output("tcp", q_ref, np.zeros(n))
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = pose["rotation"], pose["position"]
    for target in (T, {"position": pose["position"], "rotation": pose["rotation"]}):
        q = arm.inverse_kinematics("tcp", target, q0=arm.initial_q)
        reached = arm.output("tcp", q, np.zeros(n))
        assert reached["position"] == pytest.approx(pose["position"], abs=1e-10)
        assert reached["rotation"] == pytest.approx(pose["rotation"], abs=1e-9)
    # position only: the orientation is free, the position is met
    q = arm.inverse_kinematics("tcp", pose["position"] + np.array([0.01, 0.0, -0.02]))
    assert arm.output("tcp", q, np.zeros(n))["position"] == pytest.approx(pose["position"] + [0.01, 0, -0.02], abs=1e-10)
    with pytest.raises(ValueError, match="cannot reach"):
        arm.inverse_kinematics("tcp", np.array([50.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="not a rotation matrix"):
        arm.inverse_kinematics("tcp", {"position": pose["position"], "rotation": 2 * np.eye(3)})


def test_imported_armature_adds_to_the_mass_matrix_diagonal(tmp_path):
    # Reference: the cart-pendulum's closed form above, with the armature on the pendulum's joint.
    urdf = os.path.join(SOURCE, "tests", "data", "urdf", "cart_pendulum.urdf")
    robomill.import_urdf(urdf, "bob", out=tmp_path / "p.toml")
    plain = robomill.load(str(tmp_path / "p.toml"))
    robomill.import_urdf(urdf, "bob", out=tmp_path / "a.toml", name="cart_pendulum_armature", armature={"swing": 0.05})
    armed = robomill.load(str(tmp_path / "a.toml"))
    q = [0.1, 0.7]
    assert armed.mass_matrix(q) - plain.mass_matrix(q) == pytest.approx(np.diag([0.0, 0.05]), abs=1e-14)
    with pytest.raises(ValueError):
        robomill.import_urdf(urdf, "bob", armature={"no_such_joint": 0.1})
