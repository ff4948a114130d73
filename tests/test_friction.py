"""Friction and stops against closed forms (not against another solver).

A Jenkins element driven through a cycle of twist amplitude A dissipates
4 T_f (A - clearance - slip) per cycle above its slip threshold and nothing below it (its
loop is rate-independent, so the drive's frequency does not matter); a stop holds the twist
at its angle plus the contact compliance; the static start solves the piecewise-linear
spring law exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers import COMPILED_KERNELS
from tvaopt.model import EngineOrder, EngineTorque, LoadDrive, dmf_arc_spring
from tvaopt.model.kinds import KINDS
from tvaopt.model.schema import from_dict
from tvaopt.scenario import Scenario
from tvaopt.solvers import evaluate, simulate

SLIP = 1e-3
FRICTION = KINDS["friction"].torque.py_func


def element_loop_energy(T0: float, mu_r: float, speed: float, clearance: float, A: float,
                        n: int = 40000, cycles: int = 3) -> float:
    """Energy [J] the friction element takes in over the last of ``cycles`` cycles of the
    twist A sin(2 pi t): its slider integrated by explicit midpoint steps, n a cycle, and
    the loop area by the trapezoidal rule (an integration independent of both solvers)."""
    p = np.array([T0, mu_r, SLIP, clearance])
    u, theta_old, T_old, energy = 0.0, 0.0, 0.0, 0.0
    for i in range(cycles * n):
        tm = (i + 0.5) / n
        _, du = FRICTION(p, 0.0, 0.0, A * np.sin(2 * np.pi * tm),
                         2 * np.pi * A * np.cos(2 * np.pi * tm), u, speed)
        u += du / n
        theta = A * np.sin(2 * np.pi * (i + 1) / n)
        T, _ = FRICTION(p, 0.0, 0.0, theta, 0.0, u, speed)
        if i >= (cycles - 1) * n:
            energy += 0.5 * (T + T_old) * (theta - theta_old)
        theta_old, T_old = theta, T
    return energy


@pytest.mark.parametrize(("T0", "mu_r", "speed", "clearance", "A"), [
    (20.0, 0.0, 0.0, 0.0, 5 * SLIP),
    (20.0, 0.0, 0.0, 0.0, 2 * SLIP),
    (10.0, 1e-3, 150.0, 0.0, 20 * SLIP),      # level 10 + 22.5 N m: centrifugal friction
    (15.0, 0.0, 0.0, 3 * SLIP, 10 * SLIP),   # behind a clearance
    (0.4, 0.0, 0.0, 0.0, 5 * SLIP),          # a level below 1 N m (a light hysteresis)
    (0.0, 2e-5, 100.0, 0.0, 5 * SLIP),       # centrifugal only: level 0.2 N m
])
def test_element_loop_dissipates_4_T_A_minus_slip(T0, mu_r, speed, clearance, A):
    level = T0 + mu_r * speed**2
    closed = 4 * level * (A - clearance - SLIP)
    energy = element_loop_energy(T0, mu_r, speed, clearance, A)
    assert energy == pytest.approx(closed, rel=0.02)   # the target
    assert energy == pytest.approx(closed, rel=1e-3)   # what the element achieves


def test_element_below_slip_dissipates_nothing():
    above = element_loop_energy(20.0, 0.0, 0.0, 0.0, 5 * SLIP)
    for A in (0.3 * SLIP, 0.9 * SLIP):
        assert abs(element_loop_energy(20.0, 0.0, 0.0, 0.0, A)) <= 1e-6 * above
    # behind a clearance, an amplitude inside the play and the stick twist neither
    assert abs(element_loop_energy(20.0, 0.0, 0.0, 2 * SLIP, 2.8 * SLIP)) <= 1e-6 * above


def rig():
    """A friction element between a very heavy inertia (held by a weak spring) and the
    drive: its twist is the drive's prescribed oscillation."""
    return from_dict({
        "name": "friction_rig", "engine": "a",
        "inertias": [{"name": "a", "J": 1e9}],
        "couplings": [
            {"name": "F", "between": ["a", "drive"], "k": 0.0, "c": 0.0, "kind": "friction",
             "friction": "T0", "mu_r": "mu_r", "slip": SLIP, "clearance": "clearance"},
            {"name": "H", "between": ["a", "drive"], "k": 1.0, "c": 0.0}]})


@pytest.mark.parametrize("solver", ["compiled", "ivp"])
@COMPILED_KERNELS
def test_solvers_reproduce_the_loop_energy(solver):
    A, speed_rpm, T0, mu_r, clearance = 6 * SLIP, 600.0, 12.0, 2e-4, 1.5 * SLIP
    omega = 2 * np.pi * speed_rpm / 60
    ratio = 0.05  # drive frequency 0.05 omega: a period of 2 s
    sc = Scenario(engine=EngineTorque(mean=0.0, orders=(EngineOrder(3.0, 0.0),)),
                  drive=LoadDrive(amplitude=A, frequency_ratio=ratio), t_end=6.0)
    period = 2 * np.pi / (ratio * omega)
    t = np.linspace(0.0, 3 * period, 30001)
    opts = {} if solver == "compiled" else {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}
    r = simulate(rig(), {"T0": T0, "mu_r": mu_r, "clearance": clearance}, speed_rpm,
                 scenario=sc, solver=solver, signals=["F", "twist_F"], t=t, **opts)
    last = t >= 2 * period
    T, theta = r["F"][last], r["twist_F"][last]
    energy = abs(np.sum(0.5 * (T[1:] + T[:-1]) * np.diff(theta)))
    level = T0 + mu_r * omega**2   # the friction level grows with the square of the speed
    assert np.max(np.abs(theta + A * np.sin(ratio * omega * t[last]))) < 1e-4 * A
    assert energy == pytest.approx(4 * level * (A - clearance - SLIP), rel=2e-3)


STOP_DESIGN = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9, "k2": 12732.0, "theta1": 1.0,
               "T_fr": 0.0, "mu_r": 0.0, "slip": SLIP, "clearance": 0.0, "kv": 1e5, "cv": 0.1}
ARC_DESIGN = {**STOP_DESIGN, "T_fr": 15.0, "theta1": 0.035, "k2": 40000.0, "theta_stop": 0.07,
              "k_stop": 1e6}  # all three kinds active: friction, a second stage, stops


@pytest.mark.parametrize("k_stop", [2e5, 1e6])
@COMPILED_KERNELS
def test_stop_limits_the_twist_to_its_angle_plus_compliance(k_stop):
    stop, k1 = 0.03, STOP_DESIGN["k1"]
    free, _ = evaluate(dmf_arc_spring(), {**STOP_DESIGN, "theta_stop": 1.0, "k_stop": k_stop},
                       800, ["max_twist"], solver="compiled")
    assert free["max_twist"][0, 0] > 1.2 * stop   # without the stop the twist goes past it
    v, _ = evaluate(dmf_arc_spring(), {**STOP_DESIGN, "theta_stop": stop, "k_stop": k_stop},
                    800, ["max_twist", "max_Tf"], solver="compiled")
    # at the largest twist the twist rate is 0, so the coupling torque is the springs':
    # k1 theta + k_stop (theta - stop) <= max Tf
    bound = (v["max_Tf"][0, 0] + k_stop * stop) / (k1 + k_stop)
    assert stop < v["max_twist"][0, 0] <= 1.01 * bound
    assert v["max_twist"][0, 0] < 0.5 * (stop + free["max_twist"][0, 0])


@COMPILED_KERNELS
def test_static_start_solves_the_piecewise_linear_springs():
    """Mean torque 300 N m through a first stage to 0.01 rad, a second stage and stops."""
    Tm, k1, k2, th1, ks, stop = 300.0, 12732.0, 30000.0, 0.01, 4e5, 0.014
    d = {**STOP_DESIGN, "k2": k2, "theta1": th1, "theta_stop": 1.0, "k_stop": ks}
    # the second stage: k1 th1 + k2 (theta - th1) = Tm
    twist = simulate(dmf_arc_spring(), d, 800, solver="compiled", signals=["twist"],
                     t=np.array([0.0, 1e-6]))["twist"][0]
    assert twist == pytest.approx(th1 + (Tm - k1 * th1) / k2, rel=1e-10)
    # and into the stop: k1 th1 + k2 (theta - th1) + ks (theta - stop) = Tm
    twist = simulate(dmf_arc_spring(), {**d, "theta_stop": stop}, 800, solver="compiled",
                     signals=["twist"], t=np.array([0.0, 1e-6]))["twist"][0]
    expected = (Tm - k1 * th1 + k2 * th1 + ks * stop) / (k2 + ks)
    assert stop < expected < (Tm - k1 * th1) / k2 + th1
    assert twist == pytest.approx(expected, rel=1e-10)


@pytest.mark.parametrize("solver", ["compiled", "ivp"])
@COMPILED_KERNELS
def test_time_series_states_are_the_inertias_only(solver):
    """A friction slider's state is internal: the result's angles and rates are those of
    the two flywheels, and agree between the integrators."""
    t = np.linspace(0.0, 0.2, 201)
    opts = {"rtol": 1e-10, "atol": 1e-12}
    if solver == "ivp":
        opts["method"] = "DOP853"
    r = simulate(dmf_arc_spring(), ARC_DESIGN, 900, solver=solver, t=t, **opts)
    ref = simulate(dmf_arc_spring(), ARC_DESIGN, 900, solver="compiled", t=t, rtol=1e-10,
                   atol=1e-12)
    assert r.x.shape == (2, t.size) and r.v.shape == (2, t.size)
    np.testing.assert_allclose(r.x, ref.x, atol=1e-8)
    np.testing.assert_allclose(r.v, ref.v, atol=1e-6)


def test_only_the_friction_slider_is_an_element_state():
    """The kind table's state counts: a friction element carries its slider position, the
    two-stage spring and the stops are functions of the twist alone (no memory), so the
    arc-spring DMF (all three kinds on one coupling) integrates exactly one element state."""
    from tvaopt.solvers._network import encode
    assert {name: k.n_states for name, k in KINDS.items()} == {
        "two_stage": 0, "friction": 1, "stop": 0}
    model = dmf_arc_spring()
    kinds = sorted(e.kind for c in model.couplings for e in c.elements)
    assert kinds == ["friction", "stop", "two_stage"]
    assert encode(model, model.resolve(ARC_DESIGN)).n_states == 1


def test_stateless_elements_are_handed_the_state_zero_by_both_integrators(monkeypatch):
    """The kind table's contract (``tvaopt.model.kinds``): a kind without states is called
    with the state 0.0. Each kind's torque function is wrapped to record the state it gets,
    in the ivp right-hand side (a short run of the arc-spring DMF, whose one coupling
    carries all three kinds) and in the compiled torques run as Python (numba's
    ``py_func``), from the static start (no element states yet) and from a state vector
    that holds the friction slider at 0.02 rad."""
    from tvaopt.model.kinds import KIND_IDS
    from tvaopt.solvers import _compiled_rhs as crhs
    from tvaopt.solvers import _rhs
    from tvaopt.solvers._network import encode, signal_codes
    seen: dict[str, list[float]] = {name: [] for name in KINDS}
    names = {i: name for name, i in KIND_IDS.items()}

    def recording(name):
        func = KINDS[name].torque.py_func

        def torque(p, k, c, twist, rate, state, speed):
            seen[name].append(float(state))
            return func(p, k, c, twist, rate, state, speed)
        return torque

    monkeypatch.setattr(_rhs, "_KIND_FUNCS", {KIND_IDS[n]: recording(n) for n in KINDS})
    model = dmf_arc_spring()
    _, ok = evaluate(model, ARC_DESIGN, [900.0], ["std_Tf"], solver="ivp",
                     scenario=Scenario(t_end=0.02))
    assert ok.all()
    ivp = {name: list(v) for name, v in seen.items()}
    for v in seen.values():
        v.clear()
    monkeypatch.setattr(crhs, "_element_torque", lambda kind, *a: recording(names[kind])(*a))
    codes, idx = signal_codes(model, ["Tf"])
    iv, fv, _ = crhs.pack(encode(model, model.resolve(ARC_DESIGN)), Scenario(), codes, idx)
    row, w = np.ascontiguousarray(fv[0]), np.zeros(iv[crhs.W_SIZE])
    w[iv[crhs.W_TW]:iv[crhs.W_TW] + 2] = 0.05, 0.001
    z = np.zeros(4 + 1)
    z[4] = 0.02  # the slider's state
    crhs.torques.py_func(z, -1, 90.0, iv, row, w)
    crhs.torques.py_func(z, 4, 90.0, iv, row, w)
    for calls, where in ((ivp, "ivp"), (seen, "compiled")):
        for name in ("two_stage", "stop"):
            assert calls[name] and set(calls[name]) == {0.0}, (where, name)
        assert calls["friction"] and set(calls["friction"]) != {0.0}, where
    assert seen["friction"] == [0.05, 0.02]  # at its twist from the static start, then z's


def test_static_start_tangent_is_the_derivative_of_the_static_forces():
    """Newton's Jacobian of the static start (``_tangent``) against central differences of
    the static forces it solves for (``_static_residual``, elements unstressed): on the
    second stage and against a stop of the arc-spring DMF (with friction, which must not
    act at rest), and on the truck driveline (gear ratios, road load)."""
    import tvaopt
    from tvaopt.solvers._compiled_rhs import NI, W_SIZE, pack
    from tvaopt.solvers._network import encode, signal_codes
    from tvaopt.solvers.compiled import probes
    arc = {**STOP_DESIGN, "T_fr": 40.0, "slip": 2e-4, "theta1": 0.035, "k2": 40000.0,
           "theta_stop": 0.07, "k_stop": 1e6}
    truck = tvaopt.load_problem("truck_driveline", speed=900)
    cases = [(dmf_arc_spring(), arc, [0.06, 0.03]), (dmf_arc_spring(), arc, [0.1, 0.05]),
             (dmf_arc_spring(), arc, [0.08, 0.001]),
             (truck.model, {k: v[0] for k, v in truck.decode(
                 truck.design_vector("nominal")[None]).items()}, None)]
    for model, d, x0 in cases:
        codes, idx = signal_codes(model, ["Tg"] if "Tg" in model.signal_names else
                                  [model.signal_names[0]])
        iv, fv, sc = pack(encode(model, model.resolve(d)), Scenario(), codes, idx)
        row, omega, ni = np.ascontiguousarray(fv[0]), 2 * np.pi * 900 / 60, int(iv[NI])
        x = (np.linspace(0.0, 0.02, ni) if x0 is None else np.array(x0, dtype=float))
        w = np.empty(iv[W_SIZE])
        jac = probes().tangent(x, omega, iv, row, w)
        fd = np.empty((ni, ni))
        for j in range(ni):
            h = 1e-7
            xp, xm = x.copy(), x.copy()
            xp[j] += h
            xm[j] -= h
            rp, rm = np.empty(ni), np.empty(ni)
            probes().static_residual(xp, omega, iv, row, sc, w, rp)
            probes().static_residual(xm, omega, iv, row, sc, w, rm)
            fd[:, j] = (rp - rm) / (2 * h)
        np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))


def test_omitted_kind_parameters_take_the_documented_defaults():
    """A friction element given only its level has no centrifugal growth, a 1 mrad stick
    twist and no clearance; a stop given only its angle a 1e6 N m/rad contact: what
    ``tvaopt schema`` and the problem files' comments promise."""
    m = from_dict({"name": "r", "engine": "a", "inertias": [{"name": "a", "J": 1.0}],
                   "couplings": [{"name": "F", "between": ["a", "drive"], "k": 100.0,
                                  "c": 0.0, "kind": ["friction", "stop"], "friction": "T0",
                                  "stop_angle": 0.1}]})
    assert {k: m.defaults[k] for k in ("F.mu_r", "F.slip", "F.clearance",
                                       "F.stop_stiffness")} == {
        "F.mu_r": 0.0, "F.slip": 1e-3, "F.clearance": 0.0, "F.stop_stiffness": 1e6}


def _geared_absorber(kind: dict) -> dict:
    """An engine inertia, a gear stage of ratio 2 to a second inertia (speed factor 1/2)
    that drives the load, and a side absorber on that second inertia (its coupling carries
    no mean torque, so the static start leaves it untwisted)."""
    return {"name": "geared_absorber", "engine": "p",
            "inertias": [{"name": "p", "J": 1.0}, {"name": "g", "J": 0.5},
                         {"name": "a", "J": 0.05}],
            "couplings": [{"name": "T1", "between": ["p", "g"], "k": 2e4, "c": 20.0,
                           "ratio": 2.0},
                          {"name": "Tg", "between": ["g", "drive"], "k": 1e5, "c": 1.0},
                          {"name": "Ta", "between": ["g", "a"], "k": "ka", "c": 0.5, **kind}]}


@pytest.mark.parametrize("solver", ["compiled", "ivp"])
def test_centrifugal_friction_takes_the_speed_of_its_geared_inertia(solver):
    """A friction element that never leaves its stick phase is the stiffness
    T_f / slip with T_f = T0 + mu_r (s Omega)^2, s the speed factor of its coupling's first
    inertia (here 1/2, behind the gear stage): the nonlinear network then equals the linear
    one with that stiffness added, solved by the exact solver, speed by speed."""
    T0, mu_r, slip, ka = 50.0, 2e-3, 0.05, 3000.0
    nonlinear = from_dict(_geared_absorber({"kind": "friction", "friction": T0,
                                            "mu_r": mu_r, "slip": slip}))
    linear = from_dict(_geared_absorber({}))
    ms = ["std_Ta", "std_Tg", "mean_Ta"]
    options = {"rtol": 1e-10, "atol": 1e-12} | ({"method": "DOP853"} if solver == "ivp" else {})
    for rpm in (900.0, 1800.0):
        k_stick = (T0 + mu_r * (0.5 * rpm * np.pi / 30) ** 2) / slip
        got, _ = evaluate(nonlinear, {"ka": ka}, [rpm], [*ms, "ptp_twist_Ta"], solver=solver,
                          **options)
        assert got["ptp_twist_Ta"][0, 0] < slip  # in stick throughout: the premise holds
        want, _ = evaluate(linear, {"ka": ka + k_stick}, [rpm], ms, solver="exact")
        np.testing.assert_allclose(got["std_Ta"], want["std_Ta"], rtol=1e-6)
        np.testing.assert_allclose(got["std_Tg"], want["std_Tg"], rtol=1e-6)
        np.testing.assert_allclose(got["mean_Ta"], want["mean_Ta"],
                                   atol=1e-6 * want["std_Ta"][0, 0])


@COMPILED_KERNELS
def test_friction_beside_a_pendulum_starts_at_its_static_twist_in_both_integrators():
    """A friction slider's state comes after the angles and rates of the inertias and of the
    pendulums (2 (n_inertias + n_pendulums) of them): in a network with both, its slider on
    the coupling that carries the mean torque (so its static twist is not 0), the compiled
    integrator (its own start) and solve_ivp (the Python right-hand side and start) give the
    same motion from t = 0."""
    net = _geared_absorber({})
    net["couplings"][0] |= {"kind": "friction", "friction": 40.0, "slip": 0.02}
    net["pendulums"] = [{"name": "pd", "on": "p", "mass": 0.5, "order": 3.0, "r": 0.02,
                         "c": 0.01, "count": 4}]
    model = from_dict(net)
    t = np.linspace(0.0, 0.1, 101)
    d = {"ka": 3000.0}
    ref = simulate(model, d, 1200, solver="ivp", t=t, method="DOP853", rtol=1e-10,
                   atol=1e-12)
    got = simulate(model, d, 1200, solver="compiled", t=t, rtol=1e-10, atol=1e-12)
    assert abs(ref["twist_T1"][0]) > 1e-3  # the slider starts twisted
    np.testing.assert_allclose(got.x, ref.x, atol=1e-8)
    np.testing.assert_allclose(got.v, ref.v, atol=1e-6)
    np.testing.assert_allclose(got["T1"], ref["T1"], atol=1e-6 * np.abs(ref["T1"]).max())
