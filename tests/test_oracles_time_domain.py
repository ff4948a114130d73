"""tvaopt's solvers against the hand-written equations of motion of ``time_domain_oracle``.

The oracle shares no code with tvaopt (no ``assemble``, no ``harmonics``, no start state), so
these tests catch bugs that the exact, steady and ivp solvers would share: a wrong matrix, a
wrong phase of an engine order, a wrong window, a wrong start, a wrong default load.
"""

from __future__ import annotations

import numpy as np
import pytest

import tvaopt
from helpers import COMPILED_KERNELS, TABLE1_BOUNDS, random_designs
from time_domain_oracle import (
    PAPER_CV,
    PAPER_KV,
    PAPER_ORDERS,
    PAPER_TM,
    dmf_run,
    dmf_steady_std_Tg,
    dmf_tmd_run,
)
from tvaopt.model import EngineOrder, EngineTorque, LoadDrive

NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}  # Eq. 40, written out here
TABLE2_1200 = {"k1": 11157.0, "c1": 64.0, "Jp": 3.4, "Js": 2.0}
TMD = {**NOMINAL, "k0": 8000.0, "J0": 0.1, "c0": 0.03}
ORDERS = ((3.0, 500.0, 0.7), (1.5, 150.0, -1.2), (6.0, 90.0, 2.5))
TIGHT = {"method": "DOP853", "rtol": 1e-11, "atol": 1e-12}
COMPILED_TIGHT = {"rtol": 1e-11, "atol": 1e-12}
RTOL = 1e-8  # measured agreement is ~1e-12 for exact and ~4e-12 for ivp at TIGHT


def scenario(orders=ORDERS, mean=PAPER_TM, **kw) -> tvaopt.Scenario:
    eng = EngineTorque(mean, tuple(EngineOrder(n, a, ph) for n, a, ph in orders))
    return tvaopt.Scenario(engine=eng, **kw)


def reference(run, signals, t0, t1) -> dict[str, float]:
    out = {}
    for sig in signals:
        s = run.stats(sig, t0, t1)
        out.update({f"{k}_{sig}": s[k] for k in ("std", "ptp", "mean")})
    return out


def assert_measures(values, ref, rtol=RTOL, label=""):
    for m, v in ref.items():
        assert values[m][0, 0] == pytest.approx(v, rel=rtol), f"{label} {m}"


@pytest.mark.parametrize("solver", ["exact", "ivp"])
@pytest.mark.parametrize(("design", "speed"), [(NOMINAL, 800.0), (TABLE2_1200, 1400.0)])
def test_dmf_three_orders_with_phases_late_window(design, speed, solver):
    t0, t1 = 0.3, 0.6
    ref = reference(dmf_run(design, speed, t1, orders=ORDERS), ("Tg", "Tf", "twist"), t0, t1)
    opts = TIGHT if solver == "ivp" else {}
    values, _ = tvaopt.evaluate(tvaopt.dmf(), design, speed, list(ref),
                                scenario=scenario(t_start=t0, t_end=t1), solver=solver, **opts)
    assert_measures(values, ref, label=f"{solver} {speed}")


@pytest.mark.parametrize("solver", ["exact", "ivp"])
def test_dmf_tmd_two_orders_with_phases_late_window(solver):
    orders = ((3.0, 500.0, -0.4), (4.5, 120.0, 1.9))
    t0, t1 = 0.25, 0.5
    ref = reference(dmf_tmd_run(TMD, 1100.0, t1, orders=orders), ("Tg", "Tf", "Tf0", "twist"),
                    t0, t1)
    opts = TIGHT if solver == "ivp" else {}
    values, _ = tvaopt.evaluate(tvaopt.dmf_tmd(), TMD, 1100.0, list(ref),
                                scenario=scenario(orders, t_start=t0, t_end=t1), solver=solver,
                                **opts)
    assert_measures(values, ref, label=solver)


def test_default_scenario_is_eq_21_22():
    s = tvaopt.Scenario()
    assert s.engine.mean == PAPER_TM
    assert [(o.order, o.amplitude, o.phase) for o in s.engine.orders] == list(PAPER_ORDERS)
    # phi_v = omega t (a_g = 0); that the drive turns at the engine speed is checked by the
    # absolute angles against the oracle in test_time_series_and_signal_definitions
    assert (s.drive.amplitude, s.drive.phase) == (0.0, 0.0)
    assert (s.response, s.t_start, s.t_end) == ("transient", 0.0, 0.6)  # README "The scenario"


@pytest.mark.parametrize("speed", [800.0, 1200.0, 2000.0])
def test_default_scenario_nominal_std_Tg_against_oracle(speed):
    """A default amplitude, mean, load or window off by a few percent fails here, tightly."""
    ref = dmf_run(NOMINAL, speed, 0.6).stats("Tg", 0.0, 0.6)
    values, _ = tvaopt.evaluate(tvaopt.dmf(), NOMINAL, speed, ["std_Tg", "ptp_Tg", "mean_Tg"])
    assert values["std_Tg"][0, 0] == pytest.approx(ref["std"], rel=RTOL)
    assert values["ptp_Tg"][0, 0] == pytest.approx(ref["ptp"], rel=RTOL)
    assert values["mean_Tg"][0, 0] == pytest.approx(ref["mean"], rel=RTOL)


@pytest.mark.parametrize("speed", [700.0, 1100.0, 1600.0])
def test_steady_std_Tg_closed_form(speed):
    """The periodic steady state against the 2x2 complex frequency response written here."""
    default, _ = tvaopt.evaluate(tvaopt.dmf(), NOMINAL, speed, ["std_Tg"],
                                 scenario=tvaopt.Scenario(response="steady"))
    assert default["std_Tg"][0, 0] == pytest.approx(dmf_steady_std_Tg(NOMINAL, speed), rel=1e-10)
    two = ((3.0, 500.0, 0.3), (1.5, 200.0, 1.0))
    mixed, _ = tvaopt.evaluate(tvaopt.dmf(), {**NOMINAL, "kv": 8e4, "cv": 2.0}, speed,
                               ["std_Tg"], scenario=scenario(two, response="steady"))
    expected = dmf_steady_std_Tg(NOMINAL, speed, two, kv=8e4, cv=2.0)
    assert mixed["std_Tg"][0, 0] == pytest.approx(expected, rel=1e-10)


@pytest.mark.parametrize("speed", [700.0, 1600.0])
def test_steady_peak_to_peak_of_one_order_is_2_sqrt2_std(speed):
    """One engine order: every steady signal is one sinusoid about its mean, so its peak to
    peak (the extremum search) is 2 sqrt(2) times its std (the closed-form moments), for
    several signals of several designs in one call; Tg's std is the 2x2 frequency response
    written here."""
    designs = {k: np.array([v, 1.3 * v]) for k, v in NOMINAL.items()}
    names = ["Tg", "Tf", "twist"]
    out, ok = tvaopt.evaluate(tvaopt.dmf(), designs, [speed, speed + 150.0],
                              [f"{m}_{s}" for s in names for m in ("std", "ptp")],
                              scenario=tvaopt.Scenario(response="steady"))
    assert ok.all()
    for s in names:
        np.testing.assert_allclose(out[f"ptp_{s}"], 2 * np.sqrt(2) * out[f"std_{s}"],
                                   rtol=1e-10, err_msg=s)
    assert out["std_Tg"][0, 0] == pytest.approx(dmf_steady_std_Tg(NOMINAL, speed), rel=1e-10)


@pytest.mark.parametrize("speed", [900.0, 1.0])
def test_steady_extrema_of_two_orders_for_several_signals_at_once(speed):
    """Two orders (the extremum search over one common period): the max and min of three
    signals asked together equal each asked alone, and bracket a dense sampling (400k points
    a period) of the steady time series from above and below by less than 1e-9. Also at
    1 rpm (0.105 rad/s), below 1 rad/s, where a window of 2 pi omega / g instead of
    2 pi / (g omega) would be 1% of the period (above 1 rad/s it covers whole periods and
    more, with the same extrema); the extrema lie at 10% and 37% of it."""
    two = ((3.0, 500.0, 0.3), (1.5, 200.0, 1.0))
    sc = scenario(two, response="steady")
    names = ["Tg", "Tf", "twist"]
    asked = [f"{m}_{s}" for s in names for m in ("max", "min")]
    together, _ = tvaopt.evaluate(tvaopt.dmf(), NOMINAL, [speed, 1400.0], asked, scenario=sc)
    period = 2 * np.pi / (1.5 * 2 * np.pi * speed / 60)
    t = np.linspace(0.0, period, 400_001)
    series = tvaopt.simulate(tvaopt.dmf(), NOMINAL, speed, scenario=sc, solver="steady", t=t)
    for s in names:
        alone, _ = tvaopt.evaluate(tvaopt.dmf(), NOMINAL, [speed, 1400.0],
                                   [f"max_{s}", f"min_{s}"], scenario=sc)
        for m in ("max", "min"):
            np.testing.assert_allclose(together[f"{m}_{s}"], alone[f"{m}_{s}"], rtol=1e-13)
        scale = np.ptp(series[s])
        hi, lo = together[f"max_{s}"][0, 0], together[f"min_{s}"][0, 0]
        assert 0.0 <= hi - series[s].max() < 1e-9 * scale
        assert 0.0 <= series[s].min() - lo < 1e-9 * scale


def test_steady_extrema_of_two_orders_for_a_batch_of_designs():
    """Several designs in one call at common speeds (each speed's period is searched for all
    rows at once): every design's max and min equal that design evaluated alone, and
    bracket a dense sampling (200k points a period) of its own steady time series by less
    than 1e-9 of its range."""
    two = ((3.0, 500.0, 0.3), (1.5, 200.0, 1.0))
    sc = scenario(two, response="steady")
    designs = random_designs(TABLE1_BOUNDS, 3, seed=11)
    speeds = [900.0, 1400.0]
    asked = ["max_Tg", "min_Tg", "max_twist", "min_twist"]
    batch, ok = tvaopt.evaluate(tvaopt.dmf(), designs, speeds, asked, scenario=sc)
    assert ok.all() and batch["max_Tg"].shape == (3, 2)
    t = np.linspace(0.0, 2 * np.pi / (1.5 * 2 * np.pi * 900.0 / 60), 200_001)
    for b in range(3):
        one = {k: v[b:b + 1] for k, v in designs.items()}
        alone, _ = tvaopt.evaluate(tvaopt.dmf(), one, speeds, asked, scenario=sc)
        for m in asked:
            np.testing.assert_allclose(batch[m][b], alone[m][0], rtol=1e-13, err_msg=m)
        series = tvaopt.simulate(tvaopt.dmf(), one, 900.0, scenario=sc, solver="steady", t=t)
        for s in ("Tg", "twist"):
            scale = np.ptp(series[s])
            assert 0.0 <= batch[f"max_{s}"][b, 0] - series[s].max() < 1e-9 * scale
            assert 0.0 <= series[s].min() - batch[f"min_{s}"][b, 0] < 1e-9 * scale


@pytest.mark.parametrize("solver", ["exact", "ivp", "compiled"])
@COMPILED_KERNELS
def test_time_series_and_signal_definitions(solver):
    """Each solver's time series (from t = 0, so the first sample is the static start's)
    against the hand-written oracle, and its signals by their definitions."""
    speed, sc = 1300.0, scenario(((3.0, 500.0, 1.1), (1.0, 80.0, -0.5)))
    t = np.linspace(0.0, 0.4, 801)
    opts = {"ivp": TIGHT, "compiled": COMPILED_TIGHT}.get(solver, {})
    r = tvaopt.simulate(tvaopt.dmf(), NOMINAL, speed, scenario=sc, solver=solver, t=t, **opts)
    run = dmf_run(NOMINAL, speed, 0.4, orders=((3.0, 500.0, 1.1), (1.0, 80.0, -0.5)))
    omega = 2 * np.pi * speed / 60
    p, s = r.inertia_names.index("p"), r.inertia_names.index("s")
    phi, rate = r.angles, r.rates
    np.testing.assert_allclose(phi, run.angles(t), rtol=0, atol=1e-10)
    # the signals by their definitions (Eqs. 17, 22 and F3 of Eq. 26) from the same result
    np.testing.assert_allclose(r["twist"], phi[p] - phi[s], rtol=0, atol=1e-12)
    Tf = NOMINAL["k1"] * (phi[p] - phi[s]) + NOMINAL["c1"] * (rate[p] - rate[s])
    Tg = PAPER_KV * (phi[s] - omega * t) + PAPER_CV * (rate[s] - omega)
    np.testing.assert_allclose(r["Tf"], Tf, rtol=0, atol=1e-6)
    np.testing.assert_allclose(r["Tg"], Tg, rtol=0, atol=1e-6)
    # Newton's law for each inertia (Eq. 17), with the engine torque written out here
    Te = PAPER_TM + 500.0 * np.sin(3.0 * omega * t + 1.1) + 80.0 * np.sin(omega * t - 0.5)
    np.testing.assert_allclose(r["acc_p"], (Te - Tf) / NOMINAL["Jp"], rtol=0, atol=1e-8)
    np.testing.assert_allclose(r["acc_s"], (Tf - Tg) / NOMINAL["Js"], rtol=0, atol=1e-8)
    np.testing.assert_allclose(r["vel_p"], rate[p] - omega, rtol=0, atol=1e-9)  # deviation
    for name in ("Tg", "Tf", "twist"):
        scale = np.max(np.abs(run.signal(name, t)))
        np.testing.assert_allclose(r[name], run.signal(name, t), rtol=0, atol=1e-9 * scale)


def test_start_is_static_equilibrium_at_mean_speed():
    r = tvaopt.simulate(tvaopt.dmf(), NOMINAL, 900.0, t=np.array([0.0, 1e-3]))
    omega = 2 * np.pi * 900 / 60
    assert r.rates[:, 0] == pytest.approx([omega, omega], rel=1e-12)
    assert r["twist"][0] == pytest.approx(PAPER_TM / NOMINAL["k1"], rel=1e-12)
    assert r["Tg"][0] == pytest.approx(PAPER_TM, rel=1e-12)


@pytest.mark.parametrize("solver", ["exact", "ivp"])
@pytest.mark.parametrize(("model", "design"), [(tvaopt.dmf(), NOMINAL), (tvaopt.dmf_tmd(), TMD)])
def test_an_engine_without_orders_holds_the_static_state(model, design, solver):
    """A mean torque alone: the static start is the whole response. Every coupling on the
    path carries T_m (Tg, Tf; the TMD spring nothing), the twist is T_m / k1, every inertia
    turns at the mean speed, and std and ptp are 0, also in a late window."""
    sc = scenario(orders=(), t_end=0.4)
    t = np.linspace(0.0, 0.4, 81)
    opts = TIGHT if solver == "ivp" else {}
    r = tvaopt.simulate(model, design, 1100.0, scenario=sc, solver=solver, t=t, **opts)
    omega = 2 * np.pi * 1100 / 60
    # ivp integrates the angles (up to omega t = 46 rad here) at rtol 1e-11: the torques,
    # stiffness x a difference of them, drift from T_m by up to 1.1e-10 of it (measured)
    rtol = 1e-10 if solver == "exact" else 1e-9
    np.testing.assert_allclose(r["Tg"], PAPER_TM, rtol=rtol)
    np.testing.assert_allclose(r["Tf"], PAPER_TM, rtol=rtol)
    np.testing.assert_allclose(r["twist"], PAPER_TM / design["k1"], rtol=rtol)
    np.testing.assert_allclose(r.rates, omega, rtol=1e-12 if solver == "exact" else 1e-10)
    if "Tf0" in model.signal_names:
        np.testing.assert_allclose(r["Tf0"], 0.0, atol=1e-9 * PAPER_TM)
    # ivp's extremum search refines every sample of a flat signal (no cap on the peaks):
    # 3.5 s a design-speed for dmf_tmd, so its ptp is left to the exact solver here
    ptp = ["ptp_Tg", "ptp_Tf"] if solver == "exact" else []
    for window in ({}, {"t_start": 0.25}):
        v, ok = tvaopt.evaluate(model, design, [800.0, 1100.0],
                                ["std_Tg", "std_twist", "mean_Tg", *ptp],
                                scenario=sc.with_(**window), solver=solver, **opts)
        assert ok.all()
        for m in ("std_Tg", *ptp):
            assert np.all(np.abs(v[m]) <= 1e-9 * PAPER_TM), (m, window)
        assert np.all(np.abs(v["std_twist"]) <= 1e-9 * PAPER_TM / design["k1"])
        np.testing.assert_allclose(v["mean_Tg"], PAPER_TM, rtol=rtol)


@pytest.mark.parametrize(("model", "design"), [(tvaopt.dmf(), NOMINAL), (tvaopt.dmf_tmd(), TMD)])
def test_window_means_tend_to_mean_engine_torque(model, design):
    """Over a long window the mean of every coupling torque on the path is T_m (a periodic
    response has zero mean acceleration); the TMD spring carries no mean torque."""
    sc = scenario(((3.0, 500.0, 0.7), (1.5, 150.0, -1.2)), mean=250.0)
    scaled = []
    for t_end in (6.0, 60.0, 600.0):
        v, _ = tvaopt.evaluate(model, design, 800.0, ["mean_Tg", "mean_Tf"],
                               scenario=sc.with_(t_end=t_end))
        # the transient adds a fixed integral, so the error falls as 1/T (whole periods here)
        scaled.append((v["mean_Tg"][0, 0] - 250.0) * t_end)
        assert abs(v["mean_Tf"][0, 0] - 250.0) < 5.0 / t_end
    assert scaled[1] == pytest.approx(scaled[0], rel=1e-3)
    assert scaled[2] == pytest.approx(scaled[0], rel=1e-3)
    assert abs(scaled[2]) < 5.0
    late, _ = tvaopt.evaluate(model, design, 800.0, ["mean_Tg", "mean_Tf"],
                              scenario=sc.with_(t_start=40.0, t_end=60.0))
    assert late["mean_Tg"][0, 0] == pytest.approx(250.0, rel=1e-9)
    assert late["mean_Tf"][0, 0] == pytest.approx(250.0, rel=1e-9)
    if "Tf0" in model.signal_names:
        v, _ = tvaopt.evaluate(model, design, 800.0, ["mean_Tf0"],
                               scenario=sc.with_(t_start=40.0, t_end=60.0))
        assert abs(v["mean_Tf0"][0, 0]) < 1e-9 * 250.0


@pytest.mark.parametrize("solver", ["exact", "ivp"])
def test_drive_oscillation_matches_eq_22(solver):
    """phi_v = omega t + a_g sin(omega_g t + alpha_g): T_g with the drive's own oscillation,
    from each solver's own angles and rates (ivp's signals are computed apart from its
    equations of motion)."""
    drive = LoadDrive(amplitude=2e-4, frequency_ratio=2.0, phase=0.3)
    sc = tvaopt.Scenario(drive=drive)
    t = np.linspace(0.0, 0.2, 401)
    opts = TIGHT if solver == "ivp" else {}
    r = tvaopt.simulate(tvaopt.dmf(), NOMINAL, 1000.0, scenario=sc, t=t, solver=solver, **opts)
    omega = 2 * np.pi * 1000 / 60
    s = r.inertia_names.index("s")
    phiv = omega * t + 2e-4 * np.sin(2 * omega * t + 0.3)
    phiv_rate = omega + 2e-4 * 2 * omega * np.cos(2 * omega * t + 0.3)
    Tg = PAPER_KV * (r.angles[s] - phiv) + PAPER_CV * (r.rates[s] - phiv_rate)
    np.testing.assert_allclose(r["Tg"], Tg, rtol=0, atol=1e-6)
