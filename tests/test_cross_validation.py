"""Independent solvers agree: closed form vs numerical integration vs frequency response."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import tvaopt
from helpers import NOMINAL, TABLE1_BOUNDS, TABLE3_BOUNDS, random_designs
from tvaopt.model import EngineOrder, EngineTorque, dmf, dmf_cpva, dmf_tmd
from tvaopt.scenario import Scenario
from tvaopt.solvers import evaluate, simulate

DMF_MEASURES = ["std_Tg", "ptp_Tg", "std_Tf", "ptp_Tf", "std_twist", "ptp_twist"]
TMD_MEASURES = [*DMF_MEASURES, "std_Tf0", "ptp_Tf0"]
TIGHT = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}


@pytest.mark.parametrize(("model", "bounds", "measures", "seed"), [
    (dmf(), TABLE1_BOUNDS, DMF_MEASURES, 11),
    (dmf_tmd(), TABLE3_BOUNDS, TMD_MEASURES, 12),
])
def test_exact_agrees_with_ivp_on_random_designs(model, bounds, measures, seed):
    n = 20
    designs = random_designs(bounds, n, seed)
    speeds = np.random.default_rng(seed + 100).uniform(600, 2000, n)
    for i in range(n):
        d = {k: v[i] for k, v in designs.items()}
        ex, _ = evaluate(model, d, speeds[i], measures, solver="exact")
        iv, _ = evaluate(model, d, speeds[i], measures, solver="ivp", **TIGHT)
        for m in measures:
            np.testing.assert_allclose(ex[m], iv[m], rtol=1e-6, err_msg=f"{m} design {i}")


TWO_ORDERS = Scenario(engine=EngineTorque(300.0, (EngineOrder(3.0, 500.0, 0.0),
                                                   EngineOrder(1.5, 120.0, 0.4))))


def _cpva_designs(n: int, seed: int) -> dict:
    """Random designs of problems/dmf_cpva.toml's box, with its fixed parameters."""
    p = tvaopt.load_problem("dmf_cpva", speed=1400)
    return p.decode(np.random.default_rng(seed).uniform(p.xl, p.xu, (n, p.n_var)))


@pytest.mark.parametrize("scenario", [Scenario(), TWO_ORDERS, Scenario(response="steady"),
                                      dataclasses.replace(TWO_ORDERS, response="steady")],
                         ids=["transient", "transient-two-orders", "steady",
                              "steady-two-orders"])
@pytest.mark.parametrize("model", ["dmf", "dmf_cpva"])  # rows per design, per design-speed
def test_exact_batch_equals_one_by_one(model, scenario):
    """A batch of designs in one call gives each design's numbers alone, for the transient
    and the steady response, with one and two engine orders (the extremum search over a
    common period), on a network whose rows are designs and on one whose rows are a design
    at one speed (pendulums: the matrices depend on the speed)."""
    net, designs = ((dmf(), random_designs(TABLE1_BOUNDS, 7, 3)) if model == "dmf"
                    else (dmf_cpva(), _cpva_designs(5, 4)))
    speeds = [650.0, 1325.0, 1990.0]
    ms = [*DMF_MEASURES, "max_Tg", "min_twist"]
    batch, ok = evaluate(net, designs, speeds, ms, scenario=scenario)
    assert ok.all()
    for i in range(len(next(iter(designs.values())))):
        one, _ = evaluate(net, {k: v[i] for k, v in designs.items()}, speeds, ms,
                          scenario=scenario)
        for m in ms:
            np.testing.assert_allclose(batch[m][i], one[m][0], rtol=1e-12, err_msg=m)


@pytest.mark.parametrize("model,design", [
    (dmf(), NOMINAL),
    (dmf_tmd(), {"k1": 10501, "c1": 51, "Jp": 3.6, "Js": 0.1, "k0": 8000, "J0": 0.1, "c0": 0.05}),
])
def test_long_window_exact_equals_steady(model, design):
    # transients decay (slowest time constant here < 3 s); observe 40-60 s
    late = Scenario(t_start=40.0, t_end=60.0)
    ms = ["std_Tg", "ptp_Tg", "std_Tf", "ptp_twist", "mean_Tg"]
    ex, _ = evaluate(model, design, [700, 1100, 1500, 1900], ms, scenario=late)
    st, _ = evaluate(model, design, [700, 1100, 1500, 1900], ms, solver="steady")
    for m in ms:
        np.testing.assert_allclose(ex[m], st[m], rtol=1e-4, err_msg=m)


def test_steady_with_two_orders_matches_exact_long_window():
    eng = EngineTorque(300.0, (EngineOrder(3.0, 500.0, 0.0), EngineOrder(1.5, 120.0, 0.4)))
    ms = ["std_Tg", "ptp_Tg"]
    st, _ = evaluate(dmf(), NOMINAL, [900, 1700], ms, scenario=Scenario(engine=eng),
                     solver="steady")
    ex, _ = evaluate(dmf(), NOMINAL, [900, 1700], ms,
                     scenario=Scenario(engine=eng, t_start=40.0, t_end=60.0))
    for m in ms:
        np.testing.assert_allclose(st[m], ex[m], rtol=1e-4, err_msg=m)


def test_time_series_exact_equals_ivp():
    ex = simulate(dmf_tmd(), {**NOMINAL, "k0": 8000, "J0": 0.1, "c0": 0.03}, 1200)
    iv = simulate(dmf_tmd(), {**NOMINAL, "k0": 8000, "J0": 0.1, "c0": 0.03}, 1200,
                  solver="ivp", **TIGHT)
    for name in ("Tg", "Tf", "Tf0", "twist"):
        scale = np.max(np.abs(ex[name]))
        assert np.max(np.abs(ex[name] - iv[name])) < 1e-7 * scale, name
    # absolute angles: everything turns at the engine speed on average
    assert np.allclose(ex.rates.mean(axis=1), 2 * np.pi * 1200 / 60, rtol=1e-3)


def test_drive_oscillation_cross_checked():
    """A drive with its own oscillation (a_g != 0, Eq. 22) through both solvers."""
    from tvaopt.model import LoadDrive
    sc = Scenario(drive=LoadDrive(amplitude=2e-4, frequency_ratio=1.0, phase=0.3))
    ms = ["std_Tg", "ptp_Tg", "std_twist_Tg"]
    ex, _ = evaluate(dmf(), NOMINAL, [1000, 1600], ms, scenario=sc)
    iv, _ = evaluate(dmf(), NOMINAL, [1000, 1600], ms, scenario=sc, solver="ivp", **TIGHT)
    for m in ms:
        np.testing.assert_allclose(ex[m], iv[m], rtol=1e-6, err_msg=m)


@pytest.mark.parametrize("solver", ["exact", "ivp"])
def test_a_signal_at_rest_has_its_value_as_extrema(solver):
    """No engine torque at all (mean and orders zero): every state stays exactly at the
    static state 0, so each signal is a constant, and its max and min are that value, its
    ptp 0 (an exactly flat grid, where every sample ties with the maximum)."""
    rest = Scenario(engine=EngineTorque(0.0, (EngineOrder(3.0, 0.0, 0.0),)))
    ms = ["max_Tg", "min_Tg", "ptp_Tg", "ptp_twist", "max_Tf"]
    v, ok = evaluate(dmf(), NOMINAL, [1000.0], ms, scenario=rest, solver=solver)
    assert ok.all()
    for m in ms:
        assert v[m][0, 0] == 0.0, m


def test_ivp_extrema_do_not_depend_on_a_coarse_sample_rate():
    """The ivp solver's extremum grid is at least 16 points per period of the fastest rate
    present, whatever the scenario's sample rate: at 40 Hz sampling (under one sample a
    period of the 90 Hz forcing at 1800 rpm) its ptp still equals the exact solver's."""
    coarse = Scenario(sample_rate=40.0)
    ms = ["ptp_Tg", "ptp_Tf", "ptp_twist"]
    ex, _ = evaluate(dmf(), NOMINAL, [1800.0], ms, scenario=coarse)
    iv, _ = evaluate(dmf(), NOMINAL, [1800.0], ms, scenario=coarse, solver="ivp", **TIGHT)
    for m in ms:
        np.testing.assert_allclose(iv[m], ex[m], rtol=1e-6, err_msg=m)
