"""The two-stage arc spring (``tvaopt.model.dmf_two_stage``) against closed-form cases and the
hand-written piecewise equations of ``time_domain_oracle``.

Spring law (stage 1 slope k1 up to |theta| = theta1, slope k2 beyond):
``T = k1 theta`` for ``|theta| <= theta1``, else
``T = sign(theta) (k1 theta1 + k2 (|theta| - theta1))``.
"""

from __future__ import annotations

import pytest

import tvaopt
from helpers import COMPILED_KERNELS
from time_domain_oracle import PAPER_TM, dmf_run, two_stage_static_twist
from tvaopt.model import EngineOrder, EngineTorque, dmf_two_stage

NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}
TIGHT = {"method": "DOP853", "rtol": 1e-11, "atol": 1e-12}
SOLVERS = {"ivp": TIGHT, "compiled": {"rtol": 1e-11, "atol": 1e-12}}
"""Both integrators of nonlinear networks, each at a tight tolerance (their right-hand sides
are written apart: each is checked against the closed forms here)."""
solvers = pytest.mark.parametrize("solver", list(SOLVERS))
MEASURES = ["std_Tg", "ptp_Tg", "std_Tf", "ptp_twist", "mean_twist"]


@solvers
@COMPILED_KERNELS
def test_vanishing_first_stage_with_equal_slopes_is_the_linear_dmf(solver):
    """theta1 -> 0 and k2 = k1: the linear DMF with k = k1."""
    lin, _ = tvaopt.evaluate(tvaopt.dmf(), NOMINAL, [900.0, 1500.0], MEASURES)
    two, _ = tvaopt.evaluate(dmf_two_stage(), {**NOMINAL, "k2": NOMINAL["k1"], "theta1": 1e-9},
                             [900.0, 1500.0], MEASURES, solver=solver, **SOLVERS[solver])
    for m in MEASURES:
        assert two[m] == pytest.approx(lin[m], rel=1e-8), m


@solvers
@COMPILED_KERNELS
def test_vanishing_first_stage_is_the_linear_dmf_with_the_second_slope(solver):
    """theta1 -> 0: every twist is in stage 2, so T = k2 theta: the linear DMF with k = k2."""
    k2 = 20000.0
    lin, _ = tvaopt.evaluate(tvaopt.dmf(), {**NOMINAL, "k1": k2}, [900.0, 1500.0], MEASURES)
    two, _ = tvaopt.evaluate(dmf_two_stage(), {**NOMINAL, "k2": k2, "theta1": 1e-9},
                             [900.0, 1500.0], MEASURES, solver=solver, **SOLVERS[solver])
    for m in MEASURES:
        assert two[m] == pytest.approx(lin[m], rel=1e-6), m


@pytest.mark.parametrize(("T", "theta1", "k2"), [
    (300.0, 0.01, 40000.0),    # T > k1 theta1 = 127 N m: in stage 2
    (600.0, 0.005, 25000.0),   # deep in stage 2
    (100.0, 0.01, 40000.0),    # T < k1 theta1: stage 1 only, T / k1
    # an end stop: a hair of free play, then a stage 1e4 times stiffer. Newton's first steps
    # (stage 1's tangent) overshoot it 470-fold, so the static start's line search must take
    # steps of 2^-9 to 2^-13 of them (its sufficient-decrease test scaled by the step)
    (600.0, 1e-4, 1e4 * NOMINAL["k1"]),
])
@solvers
@COMPILED_KERNELS
def test_static_twist_under_constant_torque(T, theta1, k2, solver):
    """No oscillating torque: the DMF sits at the analytic angle of its stage."""
    quiet = tvaopt.Scenario(engine=EngineTorque(T, (EngineOrder(3.0, 0.0, 0.0),)),
                            t_start=0.5, t_end=1.0)
    d = {**NOMINAL, "k2": k2, "theta1": theta1}
    v, _ = tvaopt.evaluate(dmf_two_stage(), d, 1000.0, ["mean_twist", "std_twist", "mean_Tf",
                                                        "mean_twist_Tg"], scenario=quiet,
                           solver=solver, **SOLVERS[solver])
    k1 = NOMINAL["k1"]
    expected = theta1 + (T - k1 * theta1) / k2 if T > k1 * theta1 else T / k1
    assert expected == pytest.approx(two_stage_static_twist(T, k1, k2, theta1), rel=1e-15)
    assert v["mean_twist"][0, 0] == pytest.approx(expected, rel=1e-9)
    assert v["std_twist"][0, 0] < 1e-9 * expected
    assert v["mean_Tf"][0, 0] == pytest.approx(T, rel=1e-9)
    assert v["mean_twist_Tg"][0, 0] == pytest.approx(T / 1e5, rel=1e-9)  # the load spring


@solvers
@COMPILED_KERNELS
def test_static_twist_is_where_the_response_starts(solver):
    d = {**NOMINAL, "k2": 40000.0, "theta1": 0.01}
    r = tvaopt.simulate(dmf_two_stage(), d, 800.0, solver=solver, t=[0.0, 1e-4],
                        **SOLVERS[solver])
    assert r["twist"][0] == pytest.approx(0.01 + (PAPER_TM - NOMINAL["k1"] * 0.01) / 40000.0,
                                          rel=1e-9)
    # the load spring carries the mean torque at rest (its damper none: no twist rate)
    assert r["twist_Tg"][0] == pytest.approx(PAPER_TM / 1e5, rel=1e-9)


@pytest.mark.parametrize(("speed", "theta1"), [(800.0, 0.03), (1100.0, 0.025)])
@solvers
@COMPILED_KERNELS
def test_engaging_second_stage_matches_hand_written_piecewise_dmf(speed, theta1, solver):
    """Oscillation across the kink (the twist crosses theta1 every cycle)."""
    k2 = 40000.0
    t0, t1 = 0.2, 0.6
    run = dmf_run(NOMINAL, speed, t1, two_stage=(k2, theta1))
    ref_tw = run.stats("twist", t0, t1)
    assert ref_tw["min"] < theta1 < ref_tw["max"]  # the case really engages the second stage
    ref_tg = run.stats("Tg", t0, t1)
    ref_tf = run.stats("Tf", t0, t1)
    v, _ = tvaopt.evaluate(dmf_two_stage(), {**NOMINAL, "k2": k2, "theta1": theta1}, speed,
                           ["std_Tg", "ptp_Tg", "std_Tf", "ptp_Tf", "ptp_twist", "mean_twist"],
                           scenario=tvaopt.Scenario(t_start=t0, t_end=t1), solver=solver,
                           **SOLVERS[solver])
    assert v["std_Tg"][0, 0] == pytest.approx(ref_tg["std"], rel=1e-7)
    assert v["ptp_Tg"][0, 0] == pytest.approx(ref_tg["ptp"], rel=1e-7)
    assert v["std_Tf"][0, 0] == pytest.approx(ref_tf["std"], rel=1e-7)
    assert v["ptp_Tf"][0, 0] == pytest.approx(ref_tf["ptp"], rel=1e-7)
    assert v["ptp_twist"][0, 0] == pytest.approx(ref_tw["ptp"], rel=1e-7)
    assert v["mean_twist"][0, 0] == pytest.approx(ref_tw["mean"], rel=1e-7)
