"""Order amplitudes of the steady response against a frequency response written by hand.

Oracle: the DMF's matrices typed here (Jp -(k1, c1)- Js -(kv, cv)- drive at constant speed),
the engine's 3rd order on the primary flywheel, and

.. math:: (K - W^2 M + i W C) X = F, \\qquad W = 3\\omega,

so :math:`|T_{g,3}| = |(k_v + i W c_v) X_s|` and :math:`|A_{i,3}| = W^2 |X_i|`.
"""

from __future__ import annotations

import numpy as np
import pytest

import tvaopt
from tvaopt.scenario import Scenario
from tvaopt.studies.orders import base_order, isolation_inertias, order_amplitudes

DESIGN = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9, "kv": 1.0e5, "cv": 0.1}
SPEEDS = [600.0, 950.0, 1100.0, 1400.0, 2000.0]


def hand_response(speed_rpm: float, order: float = 3.0, amplitude: float = 500.0
                  ) -> np.ndarray:
    d = DESIGN
    M = np.array([[d["Jp"], 0.0], [0.0, d["Js"]]])
    K = np.array([[d["k1"], -d["k1"]], [-d["k1"], d["k1"] + d["kv"]]])
    C = np.array([[d["c1"], -d["c1"]], [-d["c1"], d["c1"] + d["cv"]]])
    W = order * speed_rpm * 2.0 * np.pi / 60.0
    return np.linalg.solve(K - W**2 * M + 1j * W * C, np.array([amplitude, 0.0]))


def test_order_amplitudes_match_the_hand_written_frequency_response() -> None:
    model = tvaopt.dmf()
    res = order_amplitudes(model, DESIGN, SPEEDS, [3.0], Scenario(), ["Tg", "Tf"], ["p", "s"])
    for i, n in enumerate(SPEEDS):
        X = hand_response(n)
        W = 3.0 * n * 2.0 * np.pi / 60.0
        tg = abs((DESIGN["kv"] + 1j * W * DESIGN["cv"]) * X[1])
        tf = abs((DESIGN["k1"] + 1j * W * DESIGN["c1"]) * (X[0] - X[1]))
        assert res.signals["Tg"][i, 0] == pytest.approx(tg, rel=1e-10)
        assert res.signals["Tf"][i, 0] == pytest.approx(tf, rel=1e-10)
        assert res.accelerations["p"][i, 0] == pytest.approx(W**2 * abs(X[0]), rel=1e-10)
        assert res.accelerations["s"][i, 0] == pytest.approx(W**2 * abs(X[1]), rel=1e-10)
        iso = 20 * np.log10(abs(X[1]) / abs(X[0]))
        assert res.isolation_db("s", "p")[i, 0] == pytest.approx(iso, rel=1e-10, abs=1e-9)


def test_an_order_not_excited_has_no_amplitude_and_two_orders_are_separated() -> None:
    from tvaopt.model.excitation import EngineOrder, EngineTorque
    scen = Scenario(engine=EngineTorque(orders=(EngineOrder(3.0, 500.0),
                                                EngineOrder(1.5, 120.0, 0.4))))
    res = order_amplitudes(tvaopt.dmf(), DESIGN, SPEEDS, [1.5, 3.0, 4.5], scen, ["Tg"],
                           ["p", "s"])
    for i, n in enumerate(SPEEDS):
        for j, (order, a) in enumerate(((1.5, 120.0), (3.0, 500.0))):
            X = hand_response(n, order, a)
            W = order * n * 2.0 * np.pi / 60.0
            want = abs((DESIGN["kv"] + 1j * W * DESIGN["cv"]) * X[1])
            assert res.signals["Tg"][i, j] == pytest.approx(want, rel=1e-10)
        assert res.signals["Tg"][i, 2] < 1e-9 * res.signals["Tg"][i, 1]


def test_base_order_and_isolation_inertias() -> None:
    assert base_order([3.0]) == 3.0
    assert base_order([1.5, 3.0, 4.5]) == 1.5
    assert base_order([3.0, 4.5]) == 1.5
    assert isolation_inertias(tvaopt.dmf()) == ("p", "s")
    assert isolation_inertias(tvaopt.dmf_tmd()) == ("p", "s")


def test_nonlinear_model_is_refused() -> None:
    model = tvaopt.get_model("dmf_two_stage")
    with pytest.raises(tvaopt.InputError, match="linear model"):
        order_amplitudes(model, {**DESIGN, "k2": 4e4, "theta1": 0.03}, SPEEDS, [3.0],
                         Scenario(), ["Tg"], ["p", "s"])


def test_sweep_study_writes_orders_and_isolation(tmp_path) -> None:
    from tvaopt.io import read_table_csv
    from tvaopt.studies import run
    cfg = tmp_path / "sweep.toml"
    cfg.write_text('version = 1\nkind = "sweep"\nname = "sw"\nproblem = "dmf"\n'
                   'speeds = {start = 600, stop = 2000, step = 350}\ndesigns = ["nominal"]\n')
    run([cfg], tmp_path / "out", workers=1, quiet=True)
    folder = tmp_path / "out" / "sw"
    assert (folder / "orders_Tg.png").is_file() and (folder / "isolation.png").is_file()
    t = read_table_csv(folder / "orders.csv")
    assert list(t["speed_rpm"]) == [600.0, 950.0, 1300.0, 1650.0, 2000.0]
    assert set(t["order"]) == {3.0}
    for i, n in enumerate(t["speed_rpm"]):
        X = hand_response(n)
        W = 3.0 * n * 2.0 * np.pi / 60.0
        assert t["amp_Tg"][i] == pytest.approx(abs((1e5 + 0.1j * W) * X[1]), rel=1e-10)
        assert t["acc_s"][i] == pytest.approx(W**2 * abs(X[1]), rel=1e-10)
        assert t["isolation_dB"][i] == pytest.approx(20 * np.log10(abs(X[1] / X[0])),
                                                     rel=1e-10)


def test_pendulum_order_amplitudes_match_the_hand_written_frequency_response() -> None:
    """A speed-dependent network (all speeds assembled at once, one row a speed): a host
    inertia with a linearised pendulum of order 2.9, matrices typed here (those
    ``tests/test_cpva.py`` checks by hand), and the tuned order 3 cancelling the host's 3rd
    order at every speed."""
    from tvaopt.model import from_dict
    from tvaopt.model.excitation import EngineOrder, EngineTorque

    def host(order: float) -> tvaopt.model.Drivetrain:
        return from_dict({
            "name": "host", "engine": "h", "inertias": [{"name": "h", "J": 2.0}],
            "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 2.0e4, "c": 5.0}],
            "pendulums": [{"name": "p", "on": "h", "mass": 0.5, "order": order, "r": 0.02,
                           "c": 0.0, "count": 4, "path": "circular"}]})

    scen = Scenario(engine=EngineTorque(orders=(EngineOrder(3.0, 500.0),)))
    res = order_amplitudes(host(2.9), {}, SPEEDS, [3.0], scen, ["Tg"], ["h"])
    m, r, n = 4 * 0.5, 0.02, 2.9
    R0 = r * (1 + n**2)
    M = np.array([[2.0 + m * R0**2, m * r * R0], [m * r * R0, m * r**2]])
    for i, speed in enumerate(SPEEDS):
        w = speed * 2.0 * np.pi / 60.0
        W = 3.0 * w
        K = np.array([[2.0e4, 0.0], [0.0, m * n**2 * r**2 * w**2]])
        C = np.array([[5.0, 0.0], [0.0, 0.0]])
        X = np.linalg.solve(K - W**2 * M + 1j * W * C, np.array([500.0, 0.0]))
        assert res.signals["Tg"][i, 0] == pytest.approx(abs((2.0e4 + 5.0j * W) * X[0]),
                                                        rel=1e-10)
        assert res.accelerations["h"][i, 0] == pytest.approx(W**2 * abs(X[0]), rel=1e-10)
    tuned = order_amplitudes(host(3.0), {}, SPEEDS, [3.0], scen, ["Tg"], ["h"])
    assert np.all(tuned.accelerations["h"] <= 1e-9 * res.accelerations["h"])


def test_order_analysis_names_what_it_refuses() -> None:
    with pytest.raises(tvaopt.InputError, match=r"inertias.*'q'.*p, s"):
        order_amplitudes(tvaopt.dmf(), DESIGN, SPEEDS, [3.0], Scenario(), ["Tg"], ["p", "q"])
    with pytest.raises(tvaopt.InputError, match=r"params.*one design"):
        order_amplitudes(tvaopt.dmf(), {**DESIGN, "k1": [1e4, 2e4]}, SPEEDS, [3.0],
                         Scenario(), ["Tg"], ["p", "s"])
    with pytest.raises(tvaopt.InputError, match="speeds_rpm"):
        order_amplitudes(tvaopt.dmf(), DESIGN, [600.0, -1.0], [3.0], Scenario(), ["Tg"],
                         ["p", "s"])


def test_no_oscillating_torque_has_no_order_amplitude() -> None:
    from tvaopt.model.excitation import EngineTorque
    res = order_amplitudes(tvaopt.dmf(), DESIGN, SPEEDS, [1.5, 3.0], Scenario(
        engine=EngineTorque(orders=())), ["Tg"], ["p", "s"])
    assert res.signals["Tg"].shape == (len(SPEEDS), 2)
    assert np.all(res.signals["Tg"] == 0.0) and np.all(res.accelerations["s"] == 0.0)
