"""Measures of a response, by name: ``<stat>_<signal>`` (paper Eqs. 26-27, 35-36, 44).

========  =====================================================  =====================
stat      meaning                                                paper
========  =====================================================  =====================
``std``   standard deviation over the window (continuous time)   F1-F3 of Eq. 26, Eq. 35
``ptp``   peak-to-peak value, max - min (continuous time)         F4-F6 of Eq. 27, Eq. 36
``mean``  mean over the window                                   --
``max``   maximum                                                --
``min``   minimum                                                --
``peak``  largest absolute value, max(|max|, |min|)              --
========  =====================================================  =====================

The signals are those of the model (:attr:`tvaopt.model.Drivetrain.signal_names`): ``Tg``,
``Tf``, ``Tf0``, ``twist``, ``twist_<coupling>``. Speed-range functionals (Eq. 44) integrate a
measure over engine speed with :func:`speed_integral`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson, trapezoid

from tvaopt._validate import check_choice
from tvaopt.errors import InputError, unknown_name
from tvaopt.model.network import Drivetrain

STATS = ("std", "ptp", "mean", "max", "min", "peak")
NEEDS_EXTREMA = frozenset({"ptp", "max", "min", "peak"})
QUADRATURES = ("trapezoid", "simpson")


@dataclass(frozen=True)
class Measure:
    """A parsed measure name."""

    name: str
    stat: str
    signal: str

    @property
    def needs_extrema(self) -> bool:
        """Whether the measure needs the window extrema (a grid search plus refinement)."""
        return self.stat in NEEDS_EXTREMA


def measure_names(model: Drivetrain) -> list[str]:
    """Every measure name valid for ``model``."""
    return [f"{s}_{sig}" for sig in model.signal_names for s in STATS]


def parse_measure(name: str, model: Drivetrain) -> Measure:
    """Split ``"std_Tg"`` into stat and signal, checking both against ``model``."""
    stat, _, signal = name.partition("_") if isinstance(name, str) else ("", "", "")
    if stat not in STATS or signal not in model.signal_names:
        raise unknown_name("measure", name, measure_names(model))
    return Measure(name, stat, signal)


def unit(measure: Measure) -> str:
    """Unit of a measure: [N m] for torques, [rad] for twists."""
    return unit_of(measure.signal)


def unit_of(name: str) -> str:
    """Unit of a measure or signal given by name (no model needed)."""
    signal = name.partition("_")[2] if name.partition("_")[0] in STATS else name
    return "rad" if signal.startswith("twist") else "N m"


def combine(stat: str, stats: dict[str, np.ndarray]) -> np.ndarray:
    """One measure from the solver's window statistics (mean, std, max, min)."""
    if stat == "ptp":
        return stats["max"] - stats["min"]
    if stat == "peak":
        return np.maximum(np.abs(stats["max"]), np.abs(stats["min"]))
    return stats[stat]


def speed_integral(values: np.ndarray, speeds_rpm: np.ndarray, rule: str = "trapezoid"
                   ) -> np.ndarray:
    """Integral of a measure over engine speed (Eq. 44), along the last axis.

    .. math:: F = \\int_{n_{min}}^{n_{max}} m(n_e)\\, dn_e

    Parameters
    ----------
    values : ndarray (..., S)
        The measure at each speed.
    speeds_rpm : ndarray (S,)
        Increasing engine speeds [rpm].
    rule : {"trapezoid", "simpson"}
        Quadrature rule.

    Returns
    -------
    ndarray (...)
        In the measure's unit times rpm.
    """
    check_choice(rule, "quadrature", QUADRATURES)
    speeds = np.asarray(speeds_rpm, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2 or np.any(np.diff(speeds) <= 0):
        raise InputError("speeds", speeds.tolist(), "at least 2 strictly increasing speeds [rpm]")
    if rule == "simpson":
        return simpson(values, x=speeds, axis=-1)
    return trapezoid(values, x=speeds, axis=-1)
