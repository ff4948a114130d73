"""Operating loads: the engine torque and the kinematic load drive (paper Eqs. 21-24).

Speeds enter as the engine angular velocity :math:`\\omega = 2\\pi n_e/60` [rad/s]; the
conversion from rpm happens once, in :func:`rpm_to_rad_s`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tvaopt._validate import as_finite_array, check_positive
from tvaopt.errors import InputError


def rpm_to_rad_s(speed_rpm: np.ndarray | float) -> np.ndarray:
    """Engine speed [rpm] to angular velocity [rad/s], :math:`\\omega = 2\\pi n_e / 60` (Eq. 21)."""
    return 2.0 * np.pi * np.asarray(speed_rpm, dtype=float) / 60.0


def check_speeds(speed_rpm: np.ndarray | float, field_name: str = "speed") -> np.ndarray:
    """Validate engine speeds [rpm]: finite and > 0; return a 1-D float array."""
    return np.atleast_1d(check_positive(speed_rpm, field_name)).astype(float).ravel()


@dataclass(frozen=True)
class EngineOrder:
    """One harmonic of the engine torque, :math:`a \\sin(n\\omega t + \\alpha)`.

    Parameters
    ----------
    order : float
        Engine order :math:`n` (3 for the firing order of a six-cylinder four-stroke) [-].
    amplitude : float
        :math:`a` [N m].
    phase : float
        :math:`\\alpha` [rad].
    """

    order: float = 3.0
    amplitude: float = 500.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        check_positive(self.order, "engine.orders.order")
        as_finite_array(self.amplitude, "engine.orders.amplitude")
        as_finite_array(self.phase, "engine.orders.phase")


@dataclass(frozen=True)
class EngineTorque:
    """Engine torque on the engine-side inertia (Eq. 21, with any number of orders).

    .. math:: T_e(t) = T_m + \\sum_k a_k \\sin(n_k \\omega t + \\alpha_k)

    Parameters
    ----------
    mean : float
        Mean torque :math:`T_m` [N m] (paper: 300).
    orders : tuple of EngineOrder
        The harmonics (paper: one, order 3, :math:`a_e = 500` N m, :math:`\\alpha_e = 0`).
    """

    mean: float = 300.0
    orders: tuple[EngineOrder, ...] = field(default_factory=lambda: (EngineOrder(),))

    def __post_init__(self) -> None:
        as_finite_array(self.mean, "engine.mean")
        if not all(isinstance(o, EngineOrder) for o in self.orders):
            raise InputError("engine.orders", self.orders, "a tuple of EngineOrder")

    def torque(self, t: np.ndarray | float, omega: float) -> np.ndarray:
        """:math:`T_e(t)` [N m] at times ``t`` [s] for engine speed ``omega`` [rad/s]."""
        t = np.asarray(t, dtype=float)
        out = np.full_like(t, self.mean)
        for o in self.orders:
            out = out + o.amplitude * np.sin(o.order * omega * t + o.phase)
        return out

    def torque_at(self, t: float, omega: float) -> float:
        """:meth:`torque` [N m] at one time ``t`` [s], in scalar arithmetic (an integrator's
        every stage: no array is made)."""
        out = float(self.mean)
        for o in self.orders:
            out += float(o.amplitude) * math.sin(o.order * omega * t + float(o.phase))
        return out


@dataclass(frozen=True)
class LoadDrive:
    """Oscillation of the kinematic drive at the far end of the load coupling (Eq. 22).

    .. math:: \\varphi_v(t) = \\omega_v t + a_g \\sin(\\omega_g t + \\alpha_g)

    The mean speed :math:`\\omega_v` follows from the network: the engine speed divided by the
    gear ratios between the engine and the drive (the paper: no gear, :math:`\\omega_v =
    \\omega`).

    Parameters
    ----------
    amplitude : float
        :math:`a_g` [rad] (paper: 0).
    frequency_ratio : float
        :math:`\\omega_g/\\omega` [-] (paper: :math:`\\omega_{n_0}/3 = \\omega`, so 1).
    phase : float
        :math:`\\alpha_g` [rad] (paper: 0).
    """

    amplitude: float = 0.0
    frequency_ratio: float = 1.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        as_finite_array(self.amplitude, "drive.amplitude")
        check_positive(self.frequency_ratio, "drive.frequency_ratio")
        as_finite_array(self.phase, "drive.phase")

    def oscillation(self, t: np.ndarray | float, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """Angle [rad] and rate [rad/s] of the drive about its mean rotation :math:`\\omega_v t`."""
        t = np.asarray(t, dtype=float)
        wg = self.frequency_ratio * omega
        arg = wg * t + self.phase
        return self.amplitude * np.sin(arg), self.amplitude * wg * np.cos(arg)

    def oscillation_at(self, t: float, omega: float) -> tuple[float, float]:
        """:meth:`oscillation` (angle [rad], rate [rad/s]) at one time ``t`` [s], in scalar
        arithmetic."""
        a, wg = float(self.amplitude), self.frequency_ratio * omega
        arg = wg * t + float(self.phase)
        return a * math.sin(arg), a * wg * math.cos(arg)
