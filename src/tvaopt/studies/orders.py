"""Order analysis of the periodic steady state: the amplitude of each engine order in a
signal and in the angular accelerations, and the isolation ratio between two inertias.

The steady response of a linear drivetrain is periodic with the common period of its forcing,
:math:`T = 2\\pi / (g\\,\\omega)` with :math:`g` the greatest common divisor of the orders
present (engine orders and the drive's frequency ratio). One period sampled at :math:`N`
points gives every order's complex amplitude exactly by the discrete Fourier transform
(:math:`N` above twice the highest harmonic), from the ``steady`` solver's frequency response
sampled over one period at every speed at once
(:func:`tvaopt.solvers.steady.period_samples`):

.. math:: s(t) = s_0 + \\sum_o \\mathrm{Re}\\big(S_o e^{i o \\omega t}\\big), \\qquad
          |S_o| = \\frac{2}{N} \\Big|\\sum_{j<N} s(t_j) e^{-i o \\omega t_j}\\Big|.

The angular acceleration of an inertia is the model's signal ``acc_<inertia>`` [rad/s^2]
(every network has one per inertia; :math:`|A_o| = (o\\omega)^2 |X_o|`). The
isolation ratio of order :math:`o` is :math:`20 \\log_{10}(|A_{o,gearbox}| / |A_{o,engine}|)`
[dB]: negative where the absorber isolates the gearbox input from the engine.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from tvaopt.errors import InputError
from tvaopt.model.couplings import DRIVE
from tvaopt.model.excitation import check_speeds, rpm_to_rad_s
from tvaopt.scenario import Scenario
from tvaopt.solvers import assemble_for_speeds, steady

__all__ = ["ACC_SIGNAL", "OrderResult", "base_order", "isolation_inertias", "order_amplitudes"]

ACC_SIGNAL = "acc_{}"
"""Name of a model's angular-acceleration signal of an inertia [rad/s^2], when it has one."""

_PERIOD_RTOL = 1e-9


@dataclass(frozen=True)
class OrderResult:
    """Amplitudes of engine orders against speed for one design.

    Attributes
    ----------
    speeds_rpm : ndarray (S,)
    orders : ndarray (O,)
    signals : dict of str to ndarray (S, O)
        Amplitude :math:`|S_o|` of each order in each signal [the signal's unit].
    accelerations : dict of str to ndarray (S, O)
        Amplitude of each order in the angular acceleration of each inertia [rad/s^2].
    """

    speeds_rpm: np.ndarray
    orders: np.ndarray
    signals: dict[str, np.ndarray]
    accelerations: dict[str, np.ndarray]

    def isolation_db(self, gearbox: str, engine: str) -> np.ndarray:
        """:math:`20 \\log_{10}(|A_{gearbox}| / |A_{engine}|)` per speed and order [dB]."""
        return 20.0 * np.log10(self.accelerations[gearbox] / self.accelerations[engine])


def base_order(orders: Sequence[float]) -> float:
    """The greatest common divisor of the orders (1.5 and 3 -> 1.5; 3 and 4.5 -> 1.5)."""
    fr = [Fraction(float(o)).limit_denominator(1000) for o in orders]
    num = math.gcd(*(f.numerator for f in fr))
    den = math.lcm(*(f.denominator for f in fr))
    return num / den


def isolation_inertias(model: Any) -> tuple[str, str]:
    """``(engine, gearbox)``: the inertia the engine drives and the gearbox input: the inertia
    coupled to the load drive (the DMF's secondary flywheel in the paper's models), or in a
    network without a drive the output inertia of the coupling ``Tg`` (the gearbox input
    shaft, the paper's name for it)."""
    to_drive = [c.a for c in model.couplings if c.b == DRIVE]
    tg = [c.b for c in model.couplings if c.name == "Tg" and c.b != DRIVE]
    if len(to_drive) == 1:
        return model.engine_on, to_drive[0]
    if not to_drive and tg:
        return model.engine_on, tg[0]
    raise InputError("isolation", model.name, "a model with one inertia coupled to the drive "
                     "or a coupling Tg into the gearbox input, or isolation = {engine = ..., "
                     "gearbox = ...}")


def _forcing_orders(scenario: Scenario) -> list[float]:
    out = [float(o.order) for o in scenario.engine.orders]
    if scenario.drive.amplitude != 0:
        out.append(float(scenario.drive.frequency_ratio))
    return out


def _amplitudes(y: np.ndarray, k: np.ndarray, period: float, orders: Sequence[float]
                ) -> np.ndarray:
    """|S_o| of bins ``k`` from one period sampled at N points plus the first again (which
    must repeat: otherwise the response is not periodic in ``period``)."""
    n = y.size - 1
    scale = max(float(np.max(np.abs(y))), 1e-300)
    if abs(y[-1] - y[0]) > _PERIOD_RTOL * scale:
        raise InputError("orders", list(orders), f"orders whose common period {period:g} s "
                         "is the steady response's")
    return 2.0 / n * np.abs(np.fft.rfft(y[:-1])[k])


def order_amplitudes(model: Any, params: Mapping[str, float], speeds_rpm: Sequence[float],
                     orders: Sequence[float], scenario: Scenario, signals: Sequence[str],
                     inertias: Sequence[str]) -> OrderResult:
    """Amplitudes of ``orders`` in ``signals`` and in the angular accelerations of
    ``inertias`` of one design's steady state, at each speed.

    Parameters
    ----------
    model : Drivetrain
        A linear drivetrain.
    params : mapping
        One design's parameter values.
    speeds_rpm : sequence of float
        Engine speeds [rpm].
    orders : sequence of float
        Engine orders to report (e.g. the excitation's, ``[3.0]``).
    scenario : Scenario
        Loads; the response is the periodic steady state whatever ``scenario.response``.
    signals, inertias : sequence of str
        Signal names and inertia names (``"p"``, ``"s"``).

    Raises
    ------
    InputError
        A nonlinear model, or a forcing that is not periodic in the orders' common period.
    """
    if not model.is_linear:
        raise InputError("model", model.name, "a linear model (the order analysis uses the "
                         "frequency response)")
    orders_arr = np.asarray(orders, dtype=float)
    g = base_order([*orders_arr, *_forcing_orders(scenario)])
    k = np.rint(orders_arr / g).astype(int)
    n = max(64, 8 * int(max([k.max(), *(r / g for r in _forcing_orders(scenario))])))
    speeds = check_speeds(speeds_rpm, "speeds_rpm")
    p = model.resolve(params)
    if next(iter(p.values())).shape[0] != 1:
        raise InputError("params", "a batch", "one design for the order analysis")
    acc_signal = {i: ACC_SIGNAL.format(i) for i in inertias}
    known = set(model.signal_names)
    for i, name in acc_signal.items():
        if name not in known:
            raise InputError("inertias", i, "names of the model's inertias: "
                             + ", ".join(model.inertia_names))
    wanted = list(dict.fromkeys([*signals, *acc_signal.values()]))
    canon = [model.canonical_signal(s) for s in wanted]
    omega = rpm_to_rad_s(speeds)
    S = speeds.size
    system, w = assemble_for_speeds(model, p, omega)  # all speeds at once
    sig = steady.period_samples(system, w, scenario, system.signal_rows(canon), g, n)
    sig = sig.reshape(S, len(canon), n + 1)
    sig_out = {s: np.empty((S, k.size)) for s in signals}
    acc_out = {i: np.empty((S, k.size)) for i in inertias}
    for si in range(S):
        period = 2.0 * np.pi / (g * float(omega[si]))

        def amp(y: np.ndarray, period: float = period) -> np.ndarray:
            return _amplitudes(y, k, period, orders)

        for s in signals:
            sig_out[s][si] = amp(sig[si, wanted.index(s)])
        for i in inertias:
            acc_out[i][si] = amp(sig[si, wanted.index(acc_signal[i])])
    return OrderResult(np.asarray(speeds_rpm, dtype=float), orders_arr, sig_out, acc_out)
