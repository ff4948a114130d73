"""The arc-spring studies of configs/beyond/arc_spring and the README's claims about them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize

import tvaopt
from tvaopt.io import read_table_csv
from tvaopt.studies import run

BEYOND = Path(__file__).parents[2] / "configs" / "beyond"


def _best(path: Path, objective: str) -> dict[str, float]:
    t = read_table_csv(path)
    rows = [i for i, m in enumerate(t["minimises"]) if m == objective]
    return {k: v[rows[0]] for k, v in t.items()}


@pytest.mark.slow
def test_arc_spring_studies(tmp_path):
    run([BEYOND / "pareto_dmf_range.toml", BEYOND / "arc_spring"], tmp_path, workers=2,
        quiet=True)
    # friction sweep: F1 109.2k, 113.6k, 125.0k, 164.9k; peaks 219.1 @1120, 214.1 @1130 (15 N m),
    # 195.5 @1200 (50 N m); largest ptp twist 0.0397 -> 0.0334 rad
    f = read_table_csv(tmp_path / "sweep_arc_spring_friction" / "integrals.csv")
    F1 = dict(zip(f["design"], f["std_Tg"], strict=True))
    for label, value in (("no friction", 109.2e3), ("T_fr = 5 N m", 113.6e3),
                         ("T_fr = 15 N m", 125.0e3), ("T_fr = 50 N m", 164.9e3)):
        assert F1[label] == pytest.approx(value, rel=5e-4), label
    s = read_table_csv(tmp_path / "sweep_arc_spring_friction" / "sweep.csv")
    design, speed = np.array(s["design"]), np.array(s["speed_rpm"])
    for label, peak, at, twist in (("no friction", 219.1, 1120, 0.0397),
                                   ("T_fr = 15 N m", 214.1, 1130, None),
                                   ("T_fr = 50 N m", 195.5, 1200, 0.0334)):
        m = (design == label) & (speed >= 900) & (speed <= 1500)
        i = int(np.argmax(np.array(s["std_Tg"])[m]))
        assert np.array(s["std_Tg"])[m][i] == pytest.approx(peak, abs=0.05)
        assert speed[m][i] == at
        if twist is not None:
            assert np.array(s["ptp_twist"])[design == label].max() == pytest.approx(twist,
                                                                                abs=5e-5)
    # range: the optimiser removes the friction; F1 61.9k vs linear 62.1k; nominal arc 88.2k
    b = _best(tmp_path / "pareto_arc_spring_range" / "best.csv", "F_std_Tg")
    assert b["T_fr"] == pytest.approx(5.0, abs=0.05) and b["mu_r"] < 1e-6
    assert b["clearance"] == pytest.approx(1.6e-3, abs=1e-4)
    r = read_table_csv(tmp_path / "sweep_arc_spring_rescored" / "integrals.csv")
    R = dict(zip(r["design"], r["std_Tg"], strict=True))
    assert R["nonlinear optimum"] == pytest.approx(61.9e3, rel=1e-3)
    assert R["linear optimum, linear spring"] == pytest.approx(62.1e3, rel=1e-3)
    assert R["linear optimum, nominal arc spring"] == pytest.approx(88.2e3, rel=1e-3)
    assert R["linear optimum, nominal arc spring"] / R["nonlinear optimum"] == \
        pytest.approx(1.42, abs=0.005)
    # single speeds: 36.97 at 800 (T_fr 15.3, clearance 2.5 mrad), 15.9 at 1400 rpm
    t = read_table_csv(tmp_path / "pareto_arc_spring" / "best.csv")
    mins = {sp: v for sp, m, v in zip(t["speed_rpm"], t["minimises"], t["std_Tg"], strict=True)
            if m == "std_Tg"}
    assert mins[800.0] == pytest.approx(36.97, abs=0.01)
    assert mins[1400.0] == pytest.approx(15.95, abs=0.01)
    for sp, gain in ((800.0, 0.956), (1400.0, 0.975)):  # README: 38.7 and 16.3 N m linear
        linear = tvaopt.load_problem("dmf", speed=sp)
        arc = tvaopt.load_problem("dmf_arc_spring", speed=sp)
        assert linear.xl.tolist() == arc.xl[:4].tolist()  # the same bounds
        assert linear.xu.tolist() == arc.xu[:4].tolist()
        best = minimize(linear, NSGA2(pop_size=100), ("n_gen", 100), seed=1).F[:, 0].min()
        assert mins[sp] == pytest.approx(gain * best, abs=0.002 * best)
