"""The compiled solver: its integrator is scipy's RK45, its physics agrees with the closed
form, and its failures are errors (or NaN by policy), never plausible numbers."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import RK45

import tvaopt
from helpers import COMPILED_KERNELS, NOMINAL, TABLE1_BOUNDS, TABLE3_BOUNDS, random_designs
from tvaopt.errors import FAILED_OBJECTIVE, InputError, SimulationError
from tvaopt.model import Coupling, Drivetrain, dmf, dmf_tmd, dmf_two_stage
from tvaopt.solvers import _dopri, compiled, evaluate, simulate
from tvaopt.solvers.compiled import probes

PROBLEMS = Path(__file__).parents[1] / "problems"
STD_PTP = ["std_Tg", "ptp_Tg", "std_Tf", "ptp_Tf", "std_twist", "ptp_twist"]
TWO_STAGE = {**NOMINAL, "k2": 40000.0, "theta1": 0.03}


def test_the_pair_is_scipys_dormand_prince():
    np.testing.assert_array_equal(_dopri.C[:6], RK45.C)
    np.testing.assert_array_equal(_dopri.A, RK45.A)
    np.testing.assert_array_equal(_dopri.B, RK45.B)
    np.testing.assert_array_equal(_dopri.E, RK45.E)
    np.testing.assert_allclose(_dopri.P, RK45.P, rtol=1e-15, atol=1e-15)


@COMPILED_KERNELS
def test_same_steps_as_scipy_rk45():
    """Same pair, same step-size control, same start: the measures of a network without
    element states match scipy's RK45 at the same tolerances (not only to the tolerance)."""
    for model, p in ((dmf_two_stage(), TWO_STAGE), (dmf(), NOMINAL)):
        c, _ = evaluate(model, p, [800, 1500], ["std_Tg", "std_Tf"], solver="compiled",
                        rtol=1e-5, atol=1e-5)
        s, _ = evaluate(model, p, [800, 1500], ["std_Tg", "std_Tf"], solver="ivp",
                        method="RK45", rtol=1e-5, atol=1e-5)
        for m in c:
            np.testing.assert_allclose(c[m], s[m], rtol=1e-9)


@pytest.mark.parametrize(("model", "bounds", "extra"), [
    (dmf, TABLE1_BOUNDS, []), (dmf_tmd, TABLE3_BOUNDS, ["std_Tf0", "ptp_Tf0"])])
@COMPILED_KERNELS
def test_agrees_with_the_exact_solver(model, bounds, extra):
    d = random_designs(bounds, 20, seed=7)
    ms = STD_PTP + extra
    c, ok = evaluate(model(), d, [800, 1300, 1900], ms, solver="compiled")
    ex, _ = evaluate(model(), d, [800, 1300, 1900], ms)
    assert ok.all()
    for m in ms:
        np.testing.assert_allclose(c[m], ex[m], rtol=1e-7, err_msg=m)


@COMPILED_KERNELS
def test_time_series_agrees_with_the_exact_solver():
    t = np.linspace(0.0, 0.3, 601)
    c = simulate(dmf(), NOMINAL, 1100, solver="compiled", t=t)
    ex = simulate(dmf(), NOMINAL, 1100, t=t)
    for name in ("Tg", "Tf", "twist", "vel_s", "acc_p"):
        scale = np.ptp(ex[name])
        np.testing.assert_allclose(c[name], ex[name], atol=1e-7 * scale, err_msg=name)
    np.testing.assert_allclose(c.x, ex.x, atol=1e-9)


@COMPILED_KERNELS
def test_a_batch_is_its_rows():
    d = random_designs({**TABLE1_BOUNDS, "k2": (20000, 60000), "theta1": (0.02, 0.04)}, 6,
                       seed=3)
    batch, _ = evaluate(dmf_two_stage(), d, [900, 1700], STD_PTP, solver="compiled")
    for b in (0, 5):
        one, _ = evaluate(dmf_two_stage(), {k: v[b] for k, v in d.items()}, [900, 1700],
                          STD_PTP, solver="compiled")
        for m in STD_PTP:
            np.testing.assert_array_equal(batch[m][b], one[m][0])  # deterministic rows


def test_python_only_coupling_points_to_ivp():
    @dataclass(frozen=True)
    class Custom(Coupling):
        linear = False

    base = dmf()
    model = Drivetrain("custom", base.inertias, (Custom("Tf", "p", "s", "k1", "c1"),
                                                 base.couplings[1]), "p", base.defaults,
                       base.aliases)
    with pytest.raises(InputError, match=r"couplings.Tf = 'Custom'.*use solver 'ivp'"):
        evaluate(model, NOMINAL, 800, ["std_Tg"], solver="compiled")
    with pytest.raises(InputError, match=r"use solver 'ivp'"):
        simulate(model, NOMINAL, 800, solver="compiled")


def test_options_are_checked():
    with pytest.raises(InputError, match=r"option = 'method'"):
        evaluate(dmf(), NOMINAL, 800, ["std_Tg"], solver="compiled", method="RK45")
    with pytest.raises(InputError, match=r"rtol = -1"):
        evaluate(dmf(), NOMINAL, 800, ["std_Tg"], solver="compiled", rtol=-1.0)
    with pytest.raises(InputError, match=r"max_steps = 0"):
        evaluate(dmf(), NOMINAL, 800, ["std_Tg"], solver="compiled", max_steps=0)
    with pytest.raises(InputError, match=r"response = 'steady'"):
        from tvaopt.scenario import Scenario
        evaluate(dmf(), NOMINAL, 800, ["std_Tg"], solver="compiled",
                 scenario=Scenario(response="steady"))


@COMPILED_KERNELS
def test_failures_raise_or_give_nan_by_policy():
    loose = {**NOMINAL, "k1": np.array([12732.0, 0.0]), "c1": 0.0}  # a primary held by nothing
    with pytest.raises(SimulationError, match=r"design 1 at 800 rpm: no static equilibrium"):
        evaluate(dmf(), loose, 800, ["std_Tg"], solver="compiled")
    vals, ok = evaluate(dmf(), loose, [800, 1000], ["std_Tg", "ptp_Tg"], solver="compiled",
                        errors="nan")
    assert list(ok) == [True, False]
    assert np.isnan(vals["std_Tg"][1]).all() and np.isfinite(vals["ptp_Tg"][0]).all()
    with pytest.raises(SimulationError, match="more than max_steps"):
        evaluate(dmf(), NOMINAL, 800, ["std_Tg"], solver="compiled", max_steps=50)
    with pytest.raises(SimulationError, match="more than max_steps"):
        simulate(dmf(), NOMINAL, 800, solver="compiled", max_steps=50)


def test_kernel_cache_key_covers_the_inlined_sources():
    """numba's cache checks only a function's own file: the kernels' key is the hash of
    every file they inline, so an edit to a kind recompiles them."""
    names = {p.rsplit("/", 1)[-1] for p in compiled.kernel_sources()}
    assert {"kinds.py", "pendulums.py", "_compiled_rhs.py", "_compiled_rows.py",
            "_dopri.py", "_network.py"} <= names


@COMPILED_KERNELS
def test_step_size_collapse_is_a_failed_design_never_a_number():
    """An end stop of 1e36 N m/rad needs steps below the spacing of the floating-point
    times: the solver raises, and the Problem's failure policy makes it a failed design while
    the design that stays off the stop keeps its values."""
    stiff = {"k_stop": 1e36, "theta_stop": 0.026}
    p = tvaopt.load_problem("dmf_arc_spring", speed=800, parameters=stiff)
    on_stop = p.design_vector("nominal")              # max twist 0.038 rad: hits the stop
    off = on_stop.copy()
    off[p.var_names.index("k1")], off[p.var_names.index("Js")] = 26242.0, 2.0  # 0.023 rad
    with pytest.raises(SimulationError, match=r"design 0 at 800 rpm: .*step-size collapse"):
        p.measure(on_stop[None], ["std_Tg"])
    F = p.evaluate(np.array([on_stop, off]))
    assert (F[0] == FAILED_OBJECTIVE).all() and p.n_failed == 1
    free = tvaopt.load_problem("dmf_arc_spring", speed=800).evaluate(off[None])
    np.testing.assert_array_equal(F[1], free[0])      # the stop is not reached: same numbers


def test_tolerance_below_the_floating_point_limit_is_rejected():
    with pytest.raises(InputError, match=r"rtol = 1e-300.*>= 2.22e-14"):
        evaluate(dmf(), NOMINAL, 800, ["std_Tg"], solver="compiled", rtol=1e-300)


@COMPILED_KERNELS
def test_nonlinear_problems_default_to_the_compiled_solver_and_one_call(monkeypatch, tmp_path):
    """A problem file without ``solver`` on a nonlinear model uses ``compiled``, and the
    pymoo Problem hands it the whole population at once (no elementwise loop)."""
    text = (PROBLEMS / "dmf_arc_spring.toml").read_text()
    assert 'solver = "compiled"\n' in text
    path = tmp_path / "no_solver.toml"
    path.write_text(text.replace('solver = "compiled"\n', "").replace(
        'name = "dmf_arc_spring"', 'name = "no_solver"'))
    calls = []
    real = compiled.statistics

    def counting(model, params, *args, **kwargs):
        calls.append(next(iter(params.values())).shape[0])
        return real(model, params, *args, **kwargs)

    monkeypatch.setattr(compiled, "statistics", counting)
    p = tvaopt.load_problem(path, speed=800)
    assert p.spec.solver == "compiled" and not p.elementwise
    p.evaluate(np.random.default_rng(0).uniform(p.xl, p.xu, (12, p.n_var)))
    assert calls == [12]


def _nominal_arc_spring(_: int) -> float:
    p = tvaopt.load_problem("dmf_arc_spring", speed=800)
    return float(p.evaluate(p.design_vector("nominal")[None])[0, 0])


@COMPILED_KERNELS
def test_workers_forked_after_the_parent_ran_the_kernels_and_threads_take_turns():
    """A study run validates (runs the kernels) in the parent, then forks its workers: with
    GNU OpenMP as numba's threading layer the workers were killed. Python threads calling
    the kernels at once must not crash the process either (the workqueue layer)."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

    from tvaopt.studies.executors import worker_init
    here = _nominal_arc_spring(0)
    ctx = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(2, mp_context=ctx, initializer=worker_init,
                             initargs=(os.getpid(),)) as ex:
        assert list(ex.map(_nominal_arc_spring, range(2))) == [here, here]
    with ThreadPoolExecutor(2) as ex:
        assert list(ex.map(_nominal_arc_spring, range(4))) == [here] * 4


def _two_stage_state():
    """The compiled right-hand side of ``dmf_two_stage`` at 900 rpm as a Python function of
    (t, z), its static start, and the arguments the integrator's functions take."""
    from tvaopt.scenario import Scenario
    from tvaopt.solvers._compiled_rhs import NI, NPD, NST, W_SIZE, pack
    from tvaopt.solvers._network import encode, signal_codes
    from tvaopt.solvers._rhs import NetworkRHS
    model = dmf_two_stage()
    codes, idx = signal_codes(model, ["Tg"])
    p = model.resolve(TWO_STAGE)
    iv, fv, sc = pack(encode(model, p), Scenario(), codes, idx)
    row, omega = np.ascontiguousarray(fv[0]), 2 * np.pi * 900 / 60
    nsys = 2 * (iv[NI] + iv[NPD]) + iv[NST]
    ns = nsys + 2
    w, z = np.full(iv[W_SIZE], np.nan), np.zeros(ns)  # rhs's scratch: written before read
    # the static start, from the ivp solver's Python network (compiling the compiled
    # solver's own start for a call from Python would take most of this test's time)
    z[:nsys] = NetworkRHS(model, encode(model, p), p, omega, Scenario(), ["Tg"]).z0
    y0, sig = np.empty(1), np.empty(1)
    probes().rhs(0.0, z, omega, iv, row, sc, w, np.empty(ns), 0, y0)
    args = (omega, iv, row, sc, w, y0, sig, nsys, 1)

    def fun(t, y):
        out = np.empty(ns)
        probes().f(t, np.array(y, dtype=float), out, 0, *args)
        return out

    return fun, z, args


def test_a_derivative_without_room_for_the_quadrature_states_is_an_error():
    """The integrator's right-hand side writes nsys states and 2 nq quadrature states from
    d0: a buffer one entry short is an IndexError (numba checks no bounds: it would write
    past the end), the exact size is taken."""
    _, z, args = _two_stage_state()
    ns = z.size  # nsys + 2 nq, nq = 1
    probes().f(0.0, z, np.empty(ns), 0, *args)
    probes().f(0.0, z, np.empty(3 * ns), 2 * ns, *args)
    for size, d0 in ((ns - 1, 0), (3 * ns - 1, 2 * ns), (ns, 1)):
        with pytest.raises(IndexError, match="no room for the quadrature states"):
            probes().f(0.0, z, np.empty(size), d0, *args)


def test_first_step_is_scipys_select_initial_step():
    """The compiled integrator's first step against scipy's own rule on the same state, from
    the start of the integration and from a time close to its end (the interval left)."""
    from scipy.integrate._ivp.common import select_initial_step
    fun, z, args = _two_stage_state()
    ns = z.size
    # the static start, and a state away from it (the rule weighs each state by
    # atol + |z| rtol: at the start most states are 0)
    moved = z + np.random.default_rng(5).normal(0.0, 1e-2, ns) * (1 + np.abs(z))
    for t0, state in ((0.0, z), (0.0, moved), (0.6 - 1e-9, z), (0.6 - 1e-9, moved)):
        f0 = fun(t0, state)
        for rtol, atol, max_step in ((1e-5, 1e-5, np.inf), (1e-9, 1e-11, np.inf),
                                     (1e-9, 1e-11, 1e-5), (1e-3, 1e-9, np.inf)):
            mine = probes().initial_step(t0, state.copy(), f0, 0.6, max_step, rtol, atol,
                                       np.empty(ns), np.empty(ns), *args)
            ref = select_initial_step(fun, t0, state, 0.6, max_step, f0, 1, 4, rtol, atol)
            assert mine == pytest.approx(ref, rel=1e-12)
            if t0 > 0:  # the interval left bounds it
                assert mine == pytest.approx(0.6 - t0, rel=1e-12)


def test_a_step_below_the_smallest_is_raised_to_it_and_taken_as_scipy_does():
    """A proposed step below 10 spacings of the time is raised to that minimum and attempted
    (scipy's RK45: only a step that must shrink below it is a collapse)."""
    fun, z, args = _two_stage_state()
    t = 0.1
    ref = RK45(fun, t, z.copy(), 0.6, first_step=1e-30, rtol=1e-5, atol=1e-5)
    ref.step()
    ns = z.size
    K = np.empty(7 * ns)
    K[:ns] = fun(t, z)
    status, t_new, _ = probes().step(t, 0.6, z.copy(), K, np.empty(ns), 1e-30, 1e-5, 1e-5,
                                   np.inf, *args)
    assert ref.status == "running" and status == _dopri.OK
    assert t_new == ref.t == t + 10 * (np.nextafter(t, np.inf) - t)


@COMPILED_KERNELS
def test_two_stage_spring_on_a_later_coupling_through_both_integrators():
    """A two-stage spring on the second coupling of a chain (its own first-stage stiffness
    and index, unlike the first coupling's): compiled against the ivp solver's separate
    right-hand side (DOP853, tight), std and ptp of both torques."""
    from tvaopt.model import from_dict
    model = from_dict({
        "name": "later_two_stage", "engine": "p",
        "inertias": [{"name": "p", "J": 1.6}, {"name": "q", "J": 0.4},
                     {"name": "s", "J": 0.9}],
        "couplings": [
            {"name": "T0", "between": ["p", "q"], "k": 60000.0, "c": 4.0},
            {"name": "Tf", "between": ["q", "s"], "k": "k1", "c": "c1", "kind": "two_stage",
             "k2": 45000.0, "theta1": 0.015},
            {"name": "Tg", "between": ["s", "drive"], "k": 1e5, "c": 0.1}]})
    d = {"k1": 9000.0, "c1": 25.0}
    ms = ["std_Tg", "ptp_Tg", "std_Tf", "ptp_twist_Tf"]
    a, _ = evaluate(model, d, [800.0, 1300.0], ms, solver="compiled", rtol=1e-10, atol=1e-12)
    b, _ = evaluate(model, d, [800.0, 1300.0], ms, solver="ivp", method="DOP853", rtol=1e-10,
                    atol=1e-12)
    # the second stage matters: the same network with k2 = k1 (linear) differs
    lin, _ = evaluate(model.linearised(), d, [800.0, 1300.0], ms)
    assert np.max(np.abs(b["std_Tf"] / lin["std_Tf"] - 1)) > 0.01
    for m in ms:
        np.testing.assert_allclose(a[m], b[m], rtol=1e-6, err_msg=m)


@COMPILED_KERNELS
def test_elements_on_two_couplings_through_both_integrators():
    """Nonlinear elements on different couplings (a two-stage spring between the flywheels,
    end stops in the clutch): each element acts on its own coupling. Compiled against the
    ivp solver's separate right-hand side (DOP853, tight), std and ptp of both torques."""
    from tvaopt.model import from_dict
    model = from_dict({
        "name": "two_elements", "engine": "p",
        "inertias": [{"name": "p", "J": "Jp"}, {"name": "s", "J": "Js"},
                     {"name": "g", "J": 0.3}],
        "couplings": [
            {"name": "Tf", "between": ["p", "s"], "k": "k1", "c": "c1", "kind": "two_stage",
             "k2": 40000.0, "theta1": 0.02},
            {"name": "Tc", "between": ["s", "g"], "k": 30000.0, "c": 5.0, "kind": "stop",
             "stop_angle": 0.004, "stop_stiffness": 2e5},
            {"name": "Tg", "between": ["g", "drive"], "k": "kv", "c": "cv"}],
        "defaults": {"kv": 1e5, "cv": 0.1}})
    d = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}
    ms = ["std_Tg", "ptp_Tg", "std_Tc", "ptp_Tf"]
    a, _ = evaluate(model, d, [900.0, 1500.0], ms, solver="compiled", rtol=1e-10, atol=1e-12)
    b, _ = evaluate(model, d, [900.0, 1500.0], ms, solver="ivp", method="DOP853", rtol=1e-10,
                    atol=1e-12)
    for m in ms:
        np.testing.assert_allclose(a[m], b[m], rtol=1e-6)
    lin, _ = evaluate(model.linearised(), d, [900.0, 1500.0], ["std_Tc", "std_Tg"])
    for m in ("std_Tc", "std_Tg"):  # both elements act: the response is not the linear one
        assert np.all(np.abs(a[m] / lin[m] - 1) > 1e-3)


@COMPILED_KERNELS
def test_element_states_are_held_to_the_tighter_tolerance():
    """A friction slider's position is a memory whose errors never decay, so the compiled
    integrator holds element states :data:`~tvaopt.solvers._dopri.ELEMENT_TOLERANCE` tighter
    (its docstring). ``dmf_arc_spring`` at 1900 rpm, rtol 1e-9 against the same solver at
    rtol 1e-12: measured 4e-9 to 9e-9 relative (std and ptp); with the slider at the plain
    tolerance, or the tightening applied to the wrong states, 2e-7 to 1.2e-6."""
    from tvaopt import load_problem
    p = load_problem("dmf_arc_spring", speed=1900.0)
    params = {k: np.atleast_1d(float(v)) for k, v in
              (p.named_designs["nominal"] | p.spec.parameters).items()}
    ms = ["std_Tg", "std_Tf", "ptp_Tg"]
    run = {"scenario": p.spec.scenario, "solver": "compiled"}
    ref, _ = evaluate(p.model, params, [1900.0], ms, rtol=1e-12, atol=1e-14, **run)
    got, _ = evaluate(p.model, params, [1900.0], ms, rtol=1e-9, atol=1e-11, **run)
    for m in ms:
        assert abs(got[m][0, 0] / ref[m][0, 0] - 1) < 5e-8, m


RESONATOR_RPM = 100.0 / 3.0 * 60 / (2 * np.pi)  # order 3 at its natural frequency, 100 rad/s
RESONATOR_PERIOD = 2 * np.pi / 100.0  # [s]


def resonator() -> Drivetrain:
    """A lightly damped inertia on a spring to the drive (natural frequency 100 rad/s)."""
    return tvaopt.model.from_dict({
        "name": "resonator", "engine": "h", "inertias": [{"name": "h", "J": 1.0}],
        "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 1.0e4, "c": 0.5}]})


@COMPILED_KERNELS
def test_a_peak_in_the_windows_last_sample_interval_is_refined():
    """A lightly damped inertia forced at its natural frequency: the oscillation grows, so
    the largest peak of a window is its last one. With the window ending a little after that
    peak (at distances from 1e-4 to 3e-2 periods: some inside the last sample interval, on
    its later half, which only the window's end-refinement searches), max and ptp must
    equal the exact solver's to the integration's accuracy."""
    model, rpm, period = resonator(), RESONATOR_RPM, RESONATOR_PERIOD

    def scenario(t_end: float) -> tvaopt.Scenario:
        return tvaopt.Scenario.from_dict({"engine": {"mean": 0.0, "orders": [
            {"order": 3.0, "amplitude": 100.0}]}, "t_end": t_end})

    t = np.linspace(0.1, 0.1 + period, 200_001)
    tg = simulate(model, {}, rpm, scenario=scenario(0.2), t=t)["Tg"]
    i = int(np.argmax(tg))
    t_peak = t[i]  # within 3e-7 s of the true peak
    worst = 0.0
    for delta in period * np.logspace(-4, -1.5, 16):
        sc = scenario(float(t_peak + delta))
        c, _ = evaluate(model, {}, [rpm], ["max_Tg", "ptp_Tg"], scenario=sc,
                        solver="compiled", rtol=1e-9, atol=1e-12)
        ex, _ = evaluate(model, {}, [rpm], ["max_Tg", "ptp_Tg"], scenario=sc)
        assert ex["max_Tg"][0, 0] >= tg[i]  # the peak is inside the window
        for m in ("max_Tg", "ptp_Tg"):
            worst = max(worst, abs(c[m][0, 0] / ex[m][0, 0] - 1))
    # measured 9.3e-10 at every distance (the integration's error at rtol 1e-9); the last
    # interval refined only to its two golden points instead: up to 2.4e-6
    assert worst < 1e-8


@COMPILED_KERNELS
def test_a_window_starting_on_a_falling_slope_has_its_maximum_at_its_start():
    """The same resonator, its window starting a little after a peak (1e-4 to 3e-2 periods)
    and ending 0.3 periods later, before the trough: the signal falls all the way, so the
    window's maximum is its first point, which the compiled sampler must take as a sample
    (max and ptp equal to the exact solver's, and max to the signal at the window's start)."""
    model, rpm, period = resonator(), RESONATOR_RPM, RESONATOR_PERIOD

    def scenario(t_start: float) -> tvaopt.Scenario:
        return tvaopt.Scenario.from_dict({"engine": {"mean": 0.0, "orders": [
            {"order": 3.0, "amplitude": 100.0}]}, "t_start": t_start,
            "t_end": t_start + 0.3 * period})

    t = np.linspace(0.1, 0.1 + period, 200_001)
    tg = simulate(model, {}, rpm, scenario=scenario(0.1), t=t)["Tg"]
    t_peak = t[int(np.argmax(tg))]
    worst = 0.0
    for delta in period * np.logspace(-4, -1.5, 8):
        t0 = float(t_peak + delta)
        sc = scenario(t0)
        at_start = simulate(model, {}, rpm, scenario=sc, t=np.array([t0, t0 + 1e-6]))["Tg"][0]
        c, _ = evaluate(model, {}, [rpm], ["max_Tg", "ptp_Tg"], scenario=sc,
                        solver="compiled", rtol=1e-9, atol=1e-12)
        ex, _ = evaluate(model, {}, [rpm], ["max_Tg", "ptp_Tg"], scenario=sc)
        assert abs(ex["max_Tg"][0, 0] / at_start - 1) < 1e-12
        for m in ("max_Tg", "ptp_Tg"):
            worst = max(worst, abs(c[m][0, 0] / ex[m][0, 0] - 1))
    assert worst < 1e-8


@pytest.mark.parametrize("solver", ["compiled", "ivp"])
@COMPILED_KERNELS
def test_a_peak_just_inside_the_windows_first_sample_interval_is_refined(solver):
    """The same resonator, its window starting a little before a peak (1e-4 to 3e-2 periods)
    and ending 0.3 periods later: the window's maximum is that peak, which can lie inside
    the first sample interval with the first sample above the second (the peak nearer the
    start), so only the refinement of the window's first sample finds it. max and ptp must
    equal the exact solver's to the integration's accuracy, and max is at least the
    signal's value at the peak; the compiled sampler and the ivp solver's grid search (whose
    first bracket must start at the window's start) alike."""
    model, rpm, period = resonator(), RESONATOR_RPM, RESONATOR_PERIOD

    def scenario(t_start: float) -> tvaopt.Scenario:
        return tvaopt.Scenario.from_dict({"engine": {"mean": 0.0, "orders": [
            {"order": 3.0, "amplitude": 100.0}]}, "t_start": t_start,
            "t_end": t_start + 0.3 * period})

    t = np.linspace(0.1, 0.1 + period, 200_001)
    tg = simulate(model, {}, rpm, scenario=scenario(0.1), t=t)["Tg"]
    i = int(np.argmax(tg))
    worst = 0.0
    for delta in period * np.logspace(-4, -1.5, 8):
        sc = scenario(float(t[i] - delta))
        tight = {"method": "DOP853", "rtol": 1e-10} if solver == "ivp" else {"rtol": 1e-9}
        c, _ = evaluate(model, {}, [rpm], ["max_Tg", "ptp_Tg"], scenario=sc,
                        solver=solver, atol=1e-12, **tight)
        ex, _ = evaluate(model, {}, [rpm], ["max_Tg", "ptp_Tg"], scenario=sc)
        assert ex["max_Tg"][0, 0] >= tg[i]
        for m in ("max_Tg", "ptp_Tg"):
            worst = max(worst, abs(c[m][0, 0] / ex[m][0, 0] - 1))
    # measured 9.3e-10; without the first sample's refinement: 2.7e-5
    assert worst < 1e-8


def _assert_agrees_with_exact(d, speeds, sc):
    """STD_PTP of ``dmf`` designs ``d``: compiled (rtol 1e-9, atol 1e-12) against exact to
    1e-7, every design ok."""
    c, ok = evaluate(dmf(), d, speeds, STD_PTP, scenario=sc, solver="compiled", rtol=1e-9,
                     atol=1e-12)
    ex, _ = evaluate(dmf(), d, speeds, STD_PTP, scenario=sc)
    assert ok.all()
    for m in STD_PTP:
        np.testing.assert_allclose(c[m], ex[m], rtol=1e-7, err_msg=m)


@COMPILED_KERNELS
def test_engine_orders_with_phases_agree_with_the_exact_solver():
    """Two engine orders with non-zero phases (the phase enters the compiled right-hand
    side's own torque formula) and a window starting after t = 0."""
    sc = tvaopt.Scenario.from_dict({"engine": {"mean": 300.0, "orders": [
        {"order": 3.0, "amplitude": 500.0, "phase": 0.7},
        {"order": 1.5, "amplitude": 200.0, "phase": -1.9}]}, "t_start": 0.1, "t_end": 0.4})
    _assert_agrees_with_exact(random_designs(TABLE1_BOUNDS, 4, seed=11), [900, 1500], sc)


def test_compiled_torques_run_as_python_read_each_elements_own_parameters(monkeypatch):
    """The compiled coupling torques run as plain Python (numba's ``py_func``, under NumPy's
    bounds checks: compiled code would read past a wrong parameter view silently), with the
    kind table's torque functions as Python too: two two-stage springs with their own
    (k2, theta1) on two couplings of a chain, at twists and rates set here; each coupling's
    torque against k theta + c theta' + (k2 - k) sign(theta) max(|theta| - theta1, 0)
    written out by hand."""
    from tvaopt.model import from_dict
    from tvaopt.model.kinds import KIND_IDS, KINDS
    from tvaopt.scenario import Scenario
    from tvaopt.solvers import _compiled_rhs as crhs
    from tvaopt.solvers._network import encode, signal_codes
    model = from_dict({
        "name": "two_two_stage", "engine": "p",
        "inertias": [{"name": "p", "J": 1.6}, {"name": "q", "J": 0.4},
                     {"name": "s", "J": 0.9}],
        "couplings": [
            {"name": "T0", "between": ["p", "q"], "k": 60000.0, "c": 4.0, "kind": "two_stage",
             "k2": 90000.0, "theta1": 0.01},
            {"name": "Tf", "between": ["q", "s"], "k": 9000.0, "c": 25.0, "kind": "two_stage",
             "k2": 45000.0, "theta1": 0.015},
            {"name": "Tg", "between": ["s", "drive"], "k": 1e5, "c": 0.1}]})
    python_kinds = {i: getattr(KINDS[name].torque, "py_func", KINDS[name].torque)
                    for name, i in KIND_IDS.items()}

    def dispatch(kind, p, k, c, twist, rate, state, speed):
        return python_kinds[int(kind)](p, k, c, twist, rate, state, speed)

    monkeypatch.setattr(crhs, "_element_torque", dispatch)
    codes, idx = signal_codes(model, ["Tg"])
    iv, fv, _ = crhs.pack(encode(model, model.resolve({})), Scenario(), codes, idx)
    row, w = np.ascontiguousarray(fv[0]), np.full(iv[crhs.W_SIZE], np.nan)
    twist, rate = np.array([0.03, -0.02, 0.001]), np.array([0.5, -1.0, 2.0])
    w[iv[crhs.W_TW]:iv[crhs.W_TW] + 3], w[iv[crhs.W_RT]:iv[crhs.W_RT] + 3] = twist, rate
    crhs.torques.py_func(np.zeros(6), -1, 90.0, iv, row, w)
    expected = [60000.0 * 0.03 + 4.0 * 0.5 + (90000.0 - 60000.0) * (0.03 - 0.01),
                9000.0 * -0.02 + 25.0 * -1.0 - (45000.0 - 9000.0) * (0.02 - 0.015),
                1e5 * 0.001 + 0.1 * 2.0]
    np.testing.assert_allclose(w[iv[crhs.W_T]:iv[crhs.W_T] + 3], expected, rtol=1e-13)


@pytest.mark.parametrize("amplitude", [0.0, 1e-3, 1.0])
@COMPILED_KERNELS
def test_drive_oscillations_of_any_amplitude_agree_with_the_exact_solver(amplitude):
    """The drive's oscillation through the compiled right-hand side's loads, whose shortcut
    for no oscillation must be taken at an amplitude of exactly zero only (1.0 rad is
    exactly representable too, and linear: the response scales with it)."""
    sc = tvaopt.Scenario.from_dict({"drive": {"amplitude": amplitude, "frequency_ratio": 0.5,
                                              "phase": 0.4}, "t_end": 0.3})
    _assert_agrees_with_exact(random_designs(TABLE1_BOUNDS, 2, seed=4), [1000], sc)

@COMPILED_KERNELS
def test_time_series_is_scipys_rk45_step_for_step():
    """The compiled time series (``series_row``) against scipy's RK45 on the same compiled
    right-hand side, tolerances and output times: the same integrator, so the same steps and
    the same dense output, to rounding (5e-11 and 1e-10 of the angles' ranges here). The
    error control alone would let a wrong stage through: with the first step's first stage
    taken at t = 1 s instead of 0 the series still meets the tolerance, but is 3.5e-6 and
    6.6e-6 away. (At rtol 1e-9 one of the hundreds of accept-or-reject decisions flips on
    rounding and the two agree only to the tolerance, 3e-9.)"""
    from scipy.integrate import solve_ivp
    _, z, args = _two_stage_state()
    nsys = args[-2]
    series_args = (*args[:-1], 0)  # no quadrature states, as series_row integrates

    def system(t, y):
        out = np.empty(nsys)
        probes().f(t, np.array(y, dtype=float), out, 0, *series_args)
        return out

    t = np.linspace(0.0, 0.3, 301)
    ref = solve_ivp(system, (0.0, t[-1]), z[:nsys], method="RK45", t_eval=t, rtol=1e-6,
                    atol=1e-8)
    mine = simulate(dmf_two_stage(), TWO_STAGE, 900, solver="compiled", t=t, rtol=1e-6,
                    atol=1e-8)
    n = mine.x.shape[0]  # the inertias' angles (n, N): the first n states
    dev = np.max(np.abs(mine.x - ref.y[:n]), axis=1) / np.ptp(ref.y[:n], axis=1)
    assert np.all(dev < 1e-8), dev


@COMPILED_KERNELS
def test_a_sampled_peak_below_the_running_maximum_is_refined_when_it_may_be_higher():
    """Three engine orders make maxima of near-equal height: a sampled local maximum can sit
    below the running maximum while the true peak between the samples is above it, so the
    search must refine maxima within its margin of the running maximum, not only new ones.
    The designs and speeds came from a search over 150 random DMF designs x 29 speeds in which
    refining only new maxima moved ptp by up to 2.2e-4; against the exact solver's closed form
    (its own extremum search) to 1e-6 here."""
    from tvaopt.model import EngineOrder, EngineTorque

    designs = {"k1": np.array([18903.994388, 15873.688806, 17012.525416]),
               "c1": np.array([13.664436, 29.947589, 47.512852]),
               "Jp": np.array([0.33934, 0.309606, 0.496587]),
               "Js": np.array([1.70248, 1.92348, 1.57394])}
    eng = EngineTorque(300.0, (EngineOrder(3.0, 500.0, 0.0), EngineOrder(1.5, 300.0, 0.4),
                               EngineOrder(4.5, 200.0, 1.0)))
    sc = tvaopt.Scenario(engine=eng)
    measures = ["ptp_Tg", "ptp_Tf", "ptp_twist"]
    c, _ = evaluate(dmf(), designs, [1050.0, 1200.0, 1250.0], measures, scenario=sc,
                    solver="compiled")
    e, _ = evaluate(dmf(), designs, [1050.0, 1200.0, 1250.0], measures, scenario=sc)
    for m in measures:
        np.testing.assert_allclose(c[m], e[m], rtol=1e-6, err_msg=m)
