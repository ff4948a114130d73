"""Couplings between inertias: the torque a spring-damper element transmits.

A coupling joins inertia ``a`` to inertia ``b`` (or to the kinematic load drive, ``b = DRIVE``)
and transmits the torque

.. math:: T = T(\\theta, \\dot\\theta), \\qquad \\theta = \\varphi_a - \\varphi_b,

acting as :math:`-T` on ``a`` and :math:`+T` on ``b`` (paper Eq. 17 for the DMF, Eq. 38 for the
TMD, Eq. 22 for the load). A linear coupling, :math:`T = k\\theta + c\\dot\\theta`, is what the
exact and steady solvers need; any other coupling (arc spring, friction) subclasses
:class:`Coupling`, overrides :meth:`Coupling.torque` and runs through the ``ivp`` solver.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

DRIVE = "drive"
"""Name of the kinematic load drive :math:`\\varphi_v(t)` (paper Eq. 22) as a coupling end."""


@dataclass(frozen=True)
class Coupling:
    """A massless spring-damper element between two inertias.

    Parameters
    ----------
    name : str
        Name of the coupling; its torque is the signal of this name (e.g. ``"Tf"``).
    a, b : str
        Inertia names; ``b`` may be :data:`DRIVE`. The twist is :math:`\\varphi_a - \\varphi_b`.
    k, c : str
        Names of the parameters holding the stiffness [N m/rad] and the viscous damping
        [N m s/rad].
    """

    name: str
    a: str
    b: str
    k: str
    c: str

    linear = True
    """The exact solvers need ``torque`` linear in twist and twist rate."""

    @property
    def parameters(self) -> tuple[str, ...]:
        """Names of the parameters this coupling reads."""
        return (self.k, self.c)

    @property
    def nonnegative(self) -> tuple[str, ...]:
        """Parameters that must be >= 0 (validated with the design)."""
        return self.parameters

    def torque(self, params: Mapping[str, np.ndarray], twist: np.ndarray,
               rate: np.ndarray) -> np.ndarray:
        """Transmitted torque [N m] for twist [rad] and twist rate [rad/s] (Eq. 17)."""
        return params[self.k] * twist + params[self.c] * rate


@dataclass(frozen=True)
class TwoStageCoupling(Coupling):
    """Two-stage (piecewise linear) arc spring with viscous damping; nonlinear, ``ivp`` only.

    .. math::

        T = k\\theta + (k_2 - k)\\,\\mathrm{sign}(\\theta)\\max(|\\theta| - \\theta_1, 0)
            + c\\dot\\theta

    Parameters
    ----------
    k2 : str
        Name of the second-stage stiffness parameter [N m/rad].
    theta1 : str
        Name of the parameter of the twist at which the second stage engages [rad].
    """

    k2: str = "k2"
    theta1: str = "theta1"

    linear = False

    @property
    def parameters(self) -> tuple[str, ...]:
        return (self.k, self.c, self.k2, self.theta1)

    def torque(self, params: Mapping[str, np.ndarray], twist: np.ndarray,
               rate: np.ndarray) -> np.ndarray:
        k, k2, th1 = params[self.k], params[self.k2], params[self.theta1]
        excess = np.sign(twist) * np.maximum(np.abs(twist) - th1, 0.0)
        return k * twist + (k2 - k) * excess + params[self.c] * rate
