"""Networks as data: inline [model] tables, gear ratios, a road load, the truck driveline.

Oracles: the built-in DMF+TMD (whose matrices tests/test_model.py checks against Eqs. 31-33
by hand), matrices of the truck driveline written out by hand here, numpy's eigenvalues.
"""

from __future__ import annotations

import copy
import pickle
import textwrap

import numpy as np
import pytest

import tvaopt
from helpers import COMPILED_KERNELS, TABLE3_BOUNDS, random_designs
from tvaopt.cli import main as cli
from tvaopt.errors import InputError
from tvaopt.model import from_dict, to_dict
from tvaopt.problems import list_problems

TIGHT = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}

DMF_TMD_INLINE = textwrap.dedent("""
    version = 1
    name = "dmf_tmd_inline"
    kind = "prescribed"
    objectives = ["std_Tg", "std_Tf"]
    [parameters]
    kv = 100000.0
    cv = 0.1
    [model]
    name = "my_dmf_tmd"
    engine = "p"
    [[model.inertias]]
    name = "p"
    J = "Jp"
    [[model.inertias]]
    name = "s"
    J = "Js"
    [[model.inertias]]
    name = "t"
    J = "J0"
    [[model.couplings]]
    name = "Tf"
    between = ["p", "s"]
    k = "k1"
    c = "c1"
    [[model.couplings]]
    name = "Tg"
    between = ["s", "drive"]
    k = "kv"
    c = "cv"
    [[model.couplings]]
    name = "Tf0"
    between = ["t", "s"]
    k = "k0"
    c = "c0"
    [model.aliases]
    twist = "twist_Tf"
    """) + "".join(f"""
    [[variables]]
    name = "{n}"
    unit = "-"
    lower = {lo}
    upper = {hi}
    """ for n, (lo, hi) in TABLE3_BOUNDS.items())


def _write(tmp_path, text: str, name: str = "p.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize("solver", ["exact", "ivp"])
def test_inline_dmf_tmd_equals_builtin(tmp_path, solver):
    path = _write(tmp_path, DMF_TMD_INLINE)
    ms = ["std_Tg", "std_Tf", "std_Tf0", "ptp_Tg"] if solver == "exact" else ["std_Tg", "std_Tf"]
    X = np.column_stack(list(random_designs(TABLE3_BOUNDS, 20, seed=9).values()))
    speeds = [700.0, 1000.0, 1300.0, 1650.0, 1950.0]
    n_designs = 20 if solver == "exact" else 4  # ivp: 4 x 5 runs keep the fast suite fast
    for speed in speeds:
        mine = tvaopt.load_problem(path, speed=speed, solver=solver)
        ref = tvaopt.load_problem("dmf_tmd", speed=speed, solver=solver)
        assert mine.var_names == ref.var_names
        np.testing.assert_allclose(mine.measure(X[:n_designs], ms), ref.measure(X[:n_designs], ms),
                                   rtol=1e-12)


def test_schema_round_trip_of_every_builtin():
    for name in tvaopt.MODELS:
        m = tvaopt.get_model(name)
        again = from_dict(to_dict(m))
        assert to_dict(again) == to_dict(m)
        assert again.signal_names == m.signal_names
        assert again.parameter_names == m.parameter_names


def test_to_dict_writes_kinds_as_the_library_does():
    """One element kind is written as a name, several as a list (as in ``model/library.py``
    and the problem files)."""
    from tvaopt.model.library import DMF_ARC_SPRING, DMF_TWO_STAGE
    for name, table in (("dmf_two_stage", DMF_TWO_STAGE), ("dmf_arc_spring", DMF_ARC_SPRING)):
        want = table["couplings"][0]["kind"]
        assert to_dict(tvaopt.get_model(name))["couplings"][0]["kind"] == want
    assert DMF_TWO_STAGE["couplings"][0]["kind"] == "two_stage"


# ---- the truck driveline ------------------------------------------------------------------
NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}


def _truck_matrices():
    """M and K of problems/truck_driveline.toml written out by hand (the file's numbers).

    Order p, s, gi, go, prop, pinion, diff, wheels, vehicle. A coupling with gear ratio n
    from a to b has twist x_a/n - x_b, so it adds k/n^2 at (a, a), k at (b, b), -k/n off the
    diagonal. The road load adds only damping.
    """
    J = [1.8, 0.9, 0.2, 0.1, 0.12, 0.05, 1.2, 90.0, 10000.0]
    k1, kg, kgb, kp, kfd, kds, kt = 12732.0, 1e5, 5e5, 6.4e5, 1e6, 1.4e5, 1e6
    ng, nf = 1.6, 3.4
    K = np.zeros((9, 9))
    K[0, 0] = k1
    K[0, 1] = K[1, 0] = -k1
    K[1, 1] = k1 + kg
    K[1, 2] = K[2, 1] = -kg
    K[2, 2] = kg + kgb / ng**2
    K[2, 3] = K[3, 2] = -kgb / ng
    K[3, 3] = kgb + kp
    K[3, 4] = K[4, 3] = -kp
    K[4, 4] = 2 * kp
    K[4, 5] = K[5, 4] = -kp
    K[5, 5] = kp + kfd / nf**2
    K[5, 6] = K[6, 5] = -kfd / nf
    K[6, 6] = kfd + kds
    K[6, 7] = K[7, 6] = -kds
    K[7, 7] = kds + kt
    K[7, 8] = K[8, 7] = -kt
    K[8, 8] = kt
    return np.diag(J), K


def test_truck_driveline_matrices_and_modes_by_hand():
    p = tvaopt.load_problem("truck_driveline", speed=1000)
    system = p.model.assemble(p.decode(p.design_vector("nominal")[None]))
    M, K = _truck_matrices()
    np.testing.assert_allclose(system.M[0], M, rtol=0, atol=0)
    np.testing.assert_allclose(system.K[0], K, rtol=1e-14, atol=1e-9)
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    expected_hz = np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)
    modes = tvaopt.modal_analysis(p.model, p.decode(p.design_vector("nominal")[None]))
    assert len(p.model.inertias) >= 7
    assert modes.undamped_hz[0, 0] == pytest.approx(0.0, abs=1e-6)  # the rigid-body mode
    np.testing.assert_allclose(modes.undamped_hz[0, 1:], expected_hz[1:], rtol=1e-10)
    assert 2.0 < modes.undamped_hz[0, 1] < 8.0  # the driveline shuffle of a heavy truck


@pytest.mark.parametrize(("name", "speed"), [("truck_driveline", 1000), ("dmf_cpva", 1400),
                                           ("dmf_tmd", 1200)])
def test_output_rows_are_built_for_any_rows_in_any_order(name, speed):
    """The output matrices are built for the rows asked for: any subset, in any order or
    repeated, is those rows of every signal's matrices, and an alias is its signal's row
    (gear stages' input torques, the road load, accelerations, pendulum angles)."""
    p = tvaopt.load_problem(name, speed=speed)
    model = p.model
    omega = np.array([speed * np.pi / 30]) if model.speed_dependent else None
    system = model.assemble(p.decode(p.design_vector("nominal")[None]), omega)
    every = list(range(len(system.signals)))
    full = system.outputs(every)
    rng = np.random.default_rng(3)
    for rows in (every[::-1], [every[-1]] * 2 + [0], list(rng.permutation(every)[:5])):
        # a fresh system: nothing built before but these rows
        fresh = model.assemble(p.decode(p.design_vector("nominal")[None]), omega)
        for got, want in zip(fresh.outputs(rows), full, strict=True):
            np.testing.assert_array_equal(got, want[:, rows])
    for alias, target in model.aliases.items():
        a, t = system.signal_rows([alias, target])
        for m in full:
            np.testing.assert_array_equal(m[:, a], m[:, t])


@pytest.mark.parametrize(("solver", "options"), [
    ("ivp", TIGHT), ("compiled", {"rtol": 1e-10, "atol": 1e-12})])
@COMPILED_KERNELS
def test_truck_driveline_exact_equals_the_integrators(solver, options):
    """Gear stages and the road load through each integrator's own equations of motion."""
    X = tvaopt.load_problem("truck_driveline", speed=800).design_vector("nominal")[None]
    ms = ["std_Tg", "ptp_Tg", "std_T_axle", "ptp_T_gear_in", "mean_T_axle", "std_T_tyre"]
    for speed in (800.0, 1300.0, 1900.0):
        ex = tvaopt.load_problem("truck_driveline", speed=speed).measure(X, ms)
        iv = tvaopt.load_problem("truck_driveline", speed=speed, solver=solver,
                                 solver_options=options).measure(X, ms)
        np.testing.assert_allclose(ex, iv, rtol=1e-6)


def test_gear_stage_torques_are_physical_on_each_side():
    """Mean torques: the engine's 300 N m before the gear, times the ratio after it, times
    both ratios at the axle; the road load reacts the mean torque at the wheels."""
    p = tvaopt.load_problem("truck_driveline", speed=1200, response="steady", objectives=[
        "mean_Tg", "mean_T_gear", "mean_T_gear_in", "mean_T_axle", "mean_T_road"])
    v = p.measure(p.design_vector("nominal")[None], p.objective_names)[0]
    np.testing.assert_allclose(v, [300.0, 480.0, 300.0, 300 * 1.6 * 3.4, 300 * 1.6 * 3.4],
                               rtol=1e-12)
    sim = tvaopt.simulate(p.model, p.decode(p.design_vector("nominal")[None]), 1200,
                          signals=["T_gear", "T_gear_in"])
    np.testing.assert_allclose(sim["T_gear"], 1.6 * sim["T_gear_in"], rtol=1e-12)
    # steady rotation: each inertia turns at the engine speed divided by the ratios crossed
    w = 2 * np.pi * 1200 / 60
    np.testing.assert_allclose(sim.mean_speeds[:9], [w, w, w] + [w / 1.6] * 3
                               + [w / 1.6 / 3.4] * 3, rtol=1e-14)


def test_range_problem_reads_the_network_of_another_file():
    p = tvaopt.load_problem("truck_driveline_range")
    assert [f.split("/")[-1] for f in p.spec.files] == ["truck_driveline_range.toml",
                                                      "truck_driveline.toml"]
    assert p.model.name == "truck_driveline"
    assert p.objective_names == ["F_std_Tg", "F_std_Tf"]
    assert p.objective_units == ["N m rpm", "N m rpm"]


# ---- problems behave as pymoo users expect -----------------------------------------------
@pytest.mark.parametrize("name", sorted(list_problems()))
@COMPILED_KERNELS
def test_every_shipped_problem_prints_pickles_and_copies(name):
    from tvaopt.problems.spec import load_spec
    spec = load_spec(list_problems()[name])
    p = tvaopt.load_problem(name, **({"speed": 1000} if spec.kind == "prescribed" else {}))
    text = str(p)
    assert text.startswith(f"# name: {name}") and f"n_var: {p.n_var}" in text
    assert name in repr(p) and p.name() == name and p.name == name
    X = (p.xl + p.xu)[None] / 2
    ref = p.evaluate(X, return_as_dictionary=True)
    for clone in (pickle.loads(pickle.dumps(p)), copy.deepcopy(p)):
        out = clone.evaluate(X, return_as_dictionary=True)
        for key in ("F", "G"):
            np.testing.assert_array_equal(out.get(key), ref.get(key))
    assert "nominal" in p.named_designs


def test_variable_nominals_make_the_nominal_design(tmp_path):
    path = _write(tmp_path, DMF_TMD_INLINE.replace('name = "k1"\n    unit',
                                                   'name = "k1"\n    nominal = 11000.0\n    unit'))
    assert "nominal" not in tvaopt.load_problem(path, speed=900).named_designs  # not all given
    text = DMF_TMD_INLINE
    for n, (lo, hi) in TABLE3_BOUNDS.items():
        text = text.replace(f'name = "{n}"\n    unit', f'name = "{n}"\n    nominal = '
                            f'{(lo + hi) / 2}\n    unit')
    p = tvaopt.load_problem(_write(tmp_path, text, "q.toml"), speed=900)
    assert p.named_designs["nominal"] == {n: (lo + hi) / 2 for n, (lo, hi) in
                                          TABLE3_BOUNDS.items()}


# ---- bad networks: one line, exit code 2 ---------------------------------------------------
BASE = """
version = 1
name = "bad"
kind = "prescribed"
objectives = ["std_Tg"]
[model]
name = "net"
engine = "e"
[[model.inertias]]
name = "e"
J = 1.0
[[model.inertias]]
name = "f"
J = 0.5
[[model.couplings]]
name = "Tf"
between = ["e", "f"]
k = "k"
c = 1.0
[[model.couplings]]
name = "Tg"
between = ["f", "drive"]
k = 1e5
c = 0.1
[[variables]]
name = "k"
unit = "N m/rad"
lower = 1e3
upper = 1e4
"""

BAD_NETWORKS = [
    ('between = ["e", "f"]', 'between = ["e", "x"]', r"between = 'x'.*one of drive, e, f"),
    ('between = ["e", "f"]', 'between = ["e", "e"]', r"between = \['e', 'e'\].*itself"),
    # the shape check names the whole value (a later name check would name only its 2)
    ('between = ["e", "f"]', 'between = ["e", 2]', r"between = \['e', 2\].*two inertia names"),
    ('between = ["e", "f"]', 'between = "e"', r"between = 'e'.*two inertia names"),
    ('between = ["e", "f"]', 'between = ["e", "f", "drive"]',
     r"between = \['e', 'f', 'drive'\].*two inertia names"),
    ('name = "f"\nJ = 0.5', 'name = "e"\nJ = 0.5', r"inertias.name = 'e'.*duplicate"),
    ('name = "Tg"\nbetween', 'name = "Tf"\nbetween', r"couplings.name = 'Tf'.*duplicate"),
    ('name = "f"\nJ = 0.5', 'name = "f"\nJ = 0.5\n[[model.inertias]]\nname = "g"\nJ = 0.3',
     r"inertias = 'g'.*at least one coupling"),
    ('between = ["f", "drive"]\nk = 1e5', 'between = ["f", "e"]\nk = 1e5',
     r"no load.*singular"),
    ('engine = "e"', 'engine = "crank"', r"engine = 'crank'.*one of e, f"),
    ('c = 1.0\n', 'c = 1.0\nratio = 0.0\n', r"couplings.Tf.ratio = 0.0.*> 0"),
    ('c = 1.0\n', 'c = 1.0\nratio = -3\n', r"couplings.Tf.ratio = -3.0.*> 0"),
    ('c = 1.0\n', 'c = 1.0\nkind = "spiral"\n',
     r"kind = 'spiral'.*friction, linear, stop, two_stage"),
    ('c = 1.0\n', 'c = 1.0\nkind = "two_stage"\nk2 = 2e4\ntheta1 = 0.0\n',
     r"theta1 = 0.0.*> 0"),
    ('c = 1.0\n', 'c = 1.0\nkind = "friction"\nfriction = -5.0\n', r"friction = -5.0.*>= 0"),
    ('c = 1.0\n', 'c = 1.0\nkind = "stop"\nstop_angle = -0.1\n', r"stop_angle = -0.1.*> 0"),
    ('c = 1.0\n', 'c = 1.0\nkinds = "stop"\n', r"kinds.*one of"),
    ('J = 1.0\n', 'J = 0.0\n', r"inertias.e.J = 0.0.*> 0"),
]


@pytest.mark.parametrize(("old", "new", "match"), BAD_NETWORKS)
def test_bad_networks_give_one_clear_line(tmp_path, capsys, old, new, match):
    assert old in BASE
    path = _write(tmp_path, BASE.replace(old, new, 1))
    with pytest.raises(InputError, match=match):
        tvaopt.load_problem(path, speed=1000)
    assert cli(["evaluate", str(path), "--design", "k=5000", "--speed", "1000"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err and str(path) in err


def test_ratios_that_disagree_around_a_loop_are_an_error():
    net = {"name": "loop", "engine": "a",
           "inertias": [{"name": "a", "J": 1.0}, {"name": "b", "J": 1.0}],
           "couplings": [{"name": "T1", "between": ["a", "b"], "k": 1e4, "c": 1.0, "ratio": 2.0},
                         {"name": "T2", "between": ["a", "b"], "k": 1e4, "c": 1.0, "ratio": 3.0},
                         {"name": "Tg", "between": ["b", "drive"], "k": 1e5, "c": 1.0}]}
    with pytest.raises(InputError, match=r"couplings.T2.ratio = 3.0.*agree"):
        from_dict(net).resolve({})
    net["couplings"][1]["ratio"] = 2.0
    from_dict(net).resolve({})  # consistent: fine


def test_road_load_and_drive_together_are_rejected():
    net = {"name": "both", "engine": "a", "inertias": [{"name": "a", "J": 1.0}],
           "couplings": [{"name": "Tg", "between": ["a", "drive"], "k": 1e5, "c": 1.0}],
           "road_load": {"on": "a", "c": 10.0}}
    with pytest.raises(InputError, match="either a coupling to the drive or a road load"):
        from_dict(net)


def test_truck_rotating_inertia_by_hand():
    """Sum of J s^2 with the speed factors of the gear stages: 1 to the gearbox input,
    1/1.6 behind the gear, 1/(1.6 3.4) behind the final drive (the file's numbers)."""
    p = tvaopt.load_problem("truck_driveline", speed=1000)
    d = p.decode(p.design_vector("nominal")[None])
    q = p.model.resolve(d)
    g, a = 1.6, 1.6 * 3.4
    expected = (q["Jp"] + q["Js"] + 0.2 + (0.1 + 0.12 + 0.05) / g**2
                + (1.2 + 90.0 + 10000.0) / a**2)
    np.testing.assert_allclose(p.model.rotating_inertia(d), expected, rtol=1e-14)


@pytest.mark.parametrize("solver", ["compiled", "ivp"])
@COMPILED_KERNELS
def test_road_load_on_the_first_listed_inertia(solver):
    """The road load's inertia first in the list (index 0): the integrators' static start
    and equations must still apply it (mean and oscillation against the exact solver)."""
    net = {"name": "road_first", "engine": "e",
           "inertias": [{"name": "v", "J": 40.0}, {"name": "e", "J": 1.5}],
           "couplings": [{"name": "T", "between": ["e", "v"], "k": 2.0e4, "c": 5.0}],
           "road_load": {"on": "v", "c": 30.0, "name": "T_road"}}
    model = tvaopt.model.from_dict(net)
    ms = ["mean_T", "std_T", "ptp_T", "mean_twist_T", "std_vel_v"]
    ex, _ = tvaopt.evaluate(model, {}, [900.0, 1600.0], ms)
    opts = {"rtol": 1e-10, "atol": 1e-12} if solver == "compiled" else TIGHT
    iv, _ = tvaopt.evaluate(model, {}, [900.0, 1600.0], ms, solver=solver, **opts)
    for m in ms:
        np.testing.assert_allclose(iv[m], ex[m], rtol=1e-6, err_msg=m)


@pytest.mark.parametrize("solver", ["compiled", "ivp"])
@COMPILED_KERNELS
def test_road_load_through_the_nonlinear_equations(solver):
    """The same network with its spring made a two-stage one whose second stage starts at
    10 rad, a twist never reached here: the integrators take their nonlinear right-hand
    sides (element by element, road load included), whose response must be the linear
    network's, by the exact solver."""
    linear = {"name": "road_first", "engine": "e",
              "inertias": [{"name": "v", "J": 40.0}, {"name": "e", "J": 1.5}],
              "couplings": [{"name": "T", "between": ["e", "v"], "k": 2.0e4, "c": 5.0}],
              "road_load": {"on": "v", "c": 30.0, "name": "T_road"}}
    staged = {**linear, "couplings": [{**linear["couplings"][0], "kind": "two_stage",
                                      "k2": 4.0e4, "theta1": 10.0}]}
    ms = ["mean_T", "std_T", "ptp_T", "std_vel_v", "max_twist_T"]
    ex, _ = tvaopt.evaluate(tvaopt.model.from_dict(linear), {}, [900.0, 1600.0], ms)
    opts = {"rtol": 1e-10, "atol": 1e-12} if solver == "compiled" else TIGHT
    nl, _ = tvaopt.evaluate(tvaopt.model.from_dict(staged), {}, [900.0, 1600.0], ms,
                            solver=solver, **opts)
    assert ex["max_twist_T"].max() < 0.1  # far below the second stage
    for m in ms:
        np.testing.assert_allclose(nl[m], ex[m], rtol=1e-6, err_msg=m)


@pytest.mark.parametrize(("solver", "kind"), [
    ("exact", "linear"), ("compiled", "linear"), ("ivp", "linear"),
    ("compiled", "two_stage"), ("ivp", "two_stage")])  # exact: linear networks only
@COMPILED_KERNELS
def test_static_angles_on_a_road_load_are_the_minimum_norm_ones(solver, kind):
    """With a road load the static equilibrium is a family x + phi s (s the speed factors:
    a rigid rotation twists nothing); every solver starts from its minimum-norm member, so
    ``simulate`` reports the same absolute angles whatever the solver. Written out for an
    engine e geared (ratio n = omega_e/omega_v = 3) to a vehicle v: the engine's balance
    T_m = T/n gives the static torque T = n T_m and twist theta = x_e/n - x_v = n T_m/k;
    with s = (1, 1/n) and s^T x = 0, x_e = theta n/(1 + n^2) and x_v = -n x_e. (The
    two-stage spring's second stage starts at 10 rad, far away: the same statics through
    the integrators' nonlinear equations.)"""
    n, k, Tm = 3.0, 2.0e4, 300.0
    coupling = {"name": "T", "between": ["e", "v"], "k": k, "c": 5.0, "ratio": n}
    if kind == "two_stage":
        coupling = {**coupling, "kind": "two_stage", "k2": 4.0e4, "theta1": 10.0}
    net = {"name": "geared_road", "engine": "e",
           "inertias": [{"name": "e", "J": 1.5}, {"name": "v", "J": 40.0}],
           "couplings": [coupling], "road_load": {"on": "v", "c": 30.0}}
    model = tvaopt.model.from_dict(net)
    assert tvaopt.Scenario().engine.mean == Tm
    theta = n * Tm / k
    x_e = theta * n / (1.0 + n**2)
    opts = {} if solver == "exact" else (
        {"rtol": 1e-10, "atol": 1e-12} if solver == "compiled" else TIGHT)
    r = tvaopt.simulate(model, {}, 1200.0, solver=solver, t=np.array([0.0, 0.01]), **opts)
    assert r.inertia_names == ["e", "v"]
    np.testing.assert_allclose(r.x[:, 0], [x_e, -n * x_e], rtol=1e-9)


def test_describe_lists_each_coupling_element_under_its_coupling():
    """``tvaopt show``'s description of a nonlinear coupling: the coupling's line, then one
    indented line per element with its parameters, roles and units."""
    from tvaopt.model import dmf_two_stage
    from tvaopt.model.schema import describe
    lines = describe(dmf_two_stage(), values={"k2": 40000.0, "theta1": 0.03})
    i = next(k for k, line in enumerate(lines) if line.startswith("  Tf "))
    assert "linear + two_stage" in lines[i]
    assert lines[i + 1] == ("             two_stage: k2 = k2 = 40000 [N m/rad], "
                            "theta1 = theta1 = 0.03 [rad]")


def test_a_gear_stage_listed_from_its_output_side_multiplies_the_speed():
    """``between = [a, b]`` with ratio n means omega_b = omega_a / n whichever side the
    engine is on: a stage listed from its output side (a downstream of b) turns a at n times
    b's speed, and the drive behind it at that speed too."""
    model = tvaopt.model.from_dict({
        "name": "reversed", "engine": "e",
        "inertias": [{"name": "e", "J": 1.0}, {"name": "g", "J": 0.2}],
        "couplings": [{"name": "T1", "between": ["g", "e"], "k": 2e4, "c": 5.0,
                       "ratio": 2.5},
                      {"name": "Tg", "between": ["g", "drive"], "k": 1e5, "c": 1.0}]})
    s = model.speed_factors(model.resolve({}))
    assert float(s["e"][0]) == 1.0 and float(s["g"][0]) == 2.5 and float(s["drive"][0]) == 2.5
    w = 1200 * np.pi / 30
    sim = tvaopt.simulate(model, {}, 1200, solver="exact", t=np.linspace(0, 0.01, 3))
    np.testing.assert_allclose(sim.mean_speeds, [w, 2.5 * w], rtol=1e-15)
