"""Measures: closed-form window statistics against sampled ones; grid-rate convergence."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import NOMINAL, TABLE1_BOUNDS, random_designs
from tvaopt.errors import InputError
from tvaopt.measures import measure_names, parse_measure, speed_integral
from tvaopt.model import dmf, dmf_tmd
from tvaopt.scenario import Scenario
from tvaopt.solvers import evaluate, simulate
from tvaopt.solvers._expsum import ExpSum
from tvaopt.solvers._forcing import Outputs
from tvaopt.solvers.exact import transient_expsum


def test_closed_form_std_equals_std_of_a_fine_sample():
    sc = Scenario()
    r = simulate(dmf(), NOMINAL, 900, scenario=sc, t=np.linspace(0, 0.6, 600_001))
    vals, _ = evaluate(dmf(), NOMINAL, 900, ["std_Tg", "mean_Tg", "max_Tg", "min_Tg"])
    # a 1 MHz sample: rectangle-rule error of the window integrals ~ 1/N
    assert vals["std_Tg"][0, 0] == pytest.approx(np.std(r["Tg"]), rel=2e-5)
    assert vals["mean_Tg"][0, 0] == pytest.approx(np.mean(r["Tg"]), rel=2e-5)
    # a sample can only miss an extremum, by at most |s''| h^2 / 8 ~ 300 N m (2 pi 60/s)^2
    # (1e-6 s)^2 / 8 ~ 5e-6 N m here
    miss_max = vals["max_Tg"][0, 0] - np.max(r["Tg"])
    miss_min = np.min(r["Tg"]) - vals["min_Tg"][0, 0]
    assert -1e-9 <= miss_max < 1e-5
    assert -1e-9 <= miss_min < 1e-5


def test_ptp_converged_at_default_rate():
    """The search grid only brackets extrema; Newton refinement makes ptp grid-free.

    Justifies the default ``sample_rate`` (2 kHz): ptp at 500 Hz, 2 kHz and 50 kHz agree to
    1e-10, while the raw maximum of a 5 kHz sample is off measurably.
    """
    d = random_designs(TABLE1_BOUNDS, 30, 8)
    ms = ["ptp_Tg", "ptp_Tf", "ptp_twist"]
    fine, _ = evaluate(dmf(), d, [700, 1500], ms, scenario=Scenario(sample_rate=50_000))
    default, _ = evaluate(dmf(), d, [700, 1500], ms)
    coarse, _ = evaluate(dmf(), d, [700, 1500], ms, scenario=Scenario(sample_rate=500))
    for m in ms:
        np.testing.assert_allclose(default[m], fine[m], rtol=1e-10)
        np.testing.assert_allclose(coarse[m], fine[m], rtol=1e-10)
    # without refinement, even a 5 kHz sample misses the peaks measurably
    system = dmf().assemble(d)
    es, _ = transient_expsum(system, np.array([2 * np.pi * 1500 / 60]), Scenario(),
                             Outputs.signals(system, system.signal_rows(["Tg"])))
    raw = es.on_grid(np.linspace(0, 0.6, 3001))
    raw_ptp = raw.max(-1) - raw.min(-1)
    err = np.abs(raw_ptp[:, 0] / fine["ptp_Tg"][:, 1] - 1)
    assert err.max() > 1e-5


def test_expsum_moments_of_a_pure_sine():
    # s = 3 + 2 sin(5 t) over [0, 2 pi / 5 * 7]: mean 3, std sqrt(2)
    es = ExpSum(np.array([[3.0]]), np.array([[[1 / 1j, -1 / 1j]]]), np.array([[[5j, -5j]]]))
    T = 2 * np.pi / 5 * 7
    mean, std = es.window_moments(0.0, T)
    assert mean[0, 0] == pytest.approx(3.0, abs=1e-12)
    assert std[0, 0] == pytest.approx(np.sqrt(2.0), rel=1e-12)
    vmax, vmin = es.extrema(0.0, T, 0.05)
    assert vmax[0, 0] == pytest.approx(5.0, rel=1e-12)
    assert vmin[0, 0] == pytest.approx(1.0, rel=1e-12)


def test_speed_integral_rules():
    speeds = np.linspace(600, 2000, 29)
    vals = 2.0 * speeds + 1.0
    exact = (2000**2 - 600**2) + 1400
    assert speed_integral(vals, speeds) == pytest.approx(exact, rel=1e-12)
    assert speed_integral(vals**2, speeds, "simpson") == pytest.approx(
        np.polyval(np.polyint([4, 4, 1]), 2000) - np.polyval(np.polyint([4, 4, 1]), 600),
        rel=1e-12)


@pytest.mark.parametrize("speeds", [[600.0, 600.0, 800.0], [600.0, 800.0, 700.0], [800.0],
                                    [[600.0, 800.0]]])
def test_speed_integral_needs_strictly_increasing_speeds(speeds):
    """A repeated speed is a zero-width panel (the rules would integrate a duplicate as if
    it were data), a decreasing one a negative width: both are input errors, as is a lone
    speed or a 2-D grid."""
    values = np.ones(np.shape(speeds)[-1])
    with pytest.raises(InputError, match=r"speeds = .*at least 2 strictly increasing"):
        speed_integral(values, speeds)


def test_measure_names():
    names = measure_names(dmf_tmd())
    for n in ("std_Tg", "ptp_Tg", "std_Tf", "ptp_Tf", "std_twist", "ptp_twist", "std_Tf0",
              "ptp_Tf0", "peak_twist"):
        assert n in names
    assert "std_Tf0" not in measure_names(dmf())
    assert parse_measure("peak_twist", dmf()).needs_extrema
    assert not parse_measure("std_Tg", dmf()).needs_extrema
