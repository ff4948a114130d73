"""Centrifugal pendulum vibration absorbers (CPVA): pendulums on a rotating inertia.

A point mass :math:`m` moves on a path fixed to its host inertia (absolute angle
:math:`\\vartheta`, mean speed :math:`\\Omega`). With :math:`s` the arc length along the path
from its vertex, :math:`R(s)` the distance of the mass from the axis and
:math:`G(s) = \\sqrt{R^2 - \\tfrac14 (dR^2/ds)^2}`, the Lagrangian of host and pendulum is

.. math:: L = \\tfrac12 J_h \\dot\\vartheta^2 + \\tfrac12 m \\left(\\dot s^2
          + 2 G(s)\\, \\dot s\\, \\dot\\vartheta + R^2(s)\\, \\dot\\vartheta^2\\right)

(the general-path description of Shaw and co-workers, e.g. Alsuwaiyan and Shaw, "Performance
and dynamic stability of general-path centrifugal pendulum vibration absorbers", J. Sound Vib.
252(5), 2002, 791-815; the epicycloid after Denman, "Tautochronic bifilar pendulum torsion
absorbers for reciprocating engines", J. Sound Vib. 159(2), 1992, 251-277). :math:`G` is the
component of the path tangent along the direction of rotation, so for the circle
:math:`G = r + R\\cos\\varphi`. The equations below are derived here from this Lagrangian and
checked by the tests (the circle gives the simple pendulum, the epicycloid the harmonic
oscillator, energy is conserved). tvaopt uses the angle-like coordinate
:math:`\\varphi = s/r` and writes :math:`A(\\varphi) = R^2`, :math:`B(\\varphi) = r G`.
Lagrange's equations:

.. math::

    m r^2 \\ddot\\varphi + m B \\ddot\\vartheta - \\tfrac12 m A'(\\varphi)\\dot\\vartheta^2
        &= -c\\dot\\varphi \\\\
    (J_h + m A)\\ddot\\vartheta + m B \\ddot\\varphi + m\\left(B'(\\varphi)\\dot\\varphi^2
        + A'(\\varphi)\\dot\\varphi\\dot\\vartheta\\right) &= Q_h

with :math:`Q_h` the torques of the couplings and the engine on the host, :math:`c` the
viscous damping of the pendulum's relative motion [N m s/rad].

Paths, for a tuning order :math:`n_p` and length :math:`r` (pivot radius :math:`R = n_p^2 r`,
vertex radius :math:`R_0 = R + r`):

``circular``
    :math:`A = R^2 + r^2 + 2Rr\\cos\\varphi`, :math:`B = r^2 + Rr\\cos\\varphi`; at constant
    :math:`\\Omega`, :math:`\\ddot\\varphi + n_p^2\\Omega^2 \\sin\\varphi = 0`: a simple pendulum
    whose frequency falls with amplitude.
``epicycloidal``
    :math:`A = R_0^2 - n_p^2 r^2 \\varphi^2` (Denman's tautochrone),
    :math:`B = r\\sqrt{R_0^2 - n_p^2 (1 + n_p^2) r^2\\varphi^2}`; at constant :math:`\\Omega`,
    :math:`\\ddot\\varphi + n_p^2\\Omega^2\\varphi = 0` at every amplitude. Defined for
    :math:`|\\varphi| < \\sqrt{1 + n_p^2}/n_p` (the cusp).

Linearised about :math:`\\varphi = 0` both paths give the same element: host inertia
:math:`+mR_0^2`, coupling inertia :math:`m r R_0`, pendulum inertia :math:`m r^2` and a stiffness
:math:`m n_p^2 r^2 \\Omega^2` that grows with the square of the speed, so the pendulum stays tuned
to the engine order :math:`n_p` at every speed. ``count`` identical pendulums moving in unison
act as one of ``count`` times the mass and damping.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

PATHS = ("circular", "epicycloidal")
MAX_ORDER = 20.0
"""Tuning orders must lie in (0, MAX_ORDER]."""


@dataclass(frozen=True)
class Pendulum:
    """A set of identical centrifugal pendulums on a host inertia.

    Parameters
    ----------
    name : str
        Name; the pendulum angle :math:`\\varphi` is the signal ``phi_<name>`` [rad].
    host : str
        Name of the inertia carrying the pendulums.
    r : str
        Parameter name of the pendulum length (circular path radius) [m].
    c : str
        Parameter name of the viscous damping of one pendulum [N m s/rad].
    count : str
        Parameter name of the number of pendulums [-] (an integer >= 1).
    mass, inertia : str or None
        Parameter name of the mass of one pendulum [kg], or of its inertia about the pivot,
        :math:`m r^2` [kg m^2]: exactly one.
    order, R : str or None
        Parameter name of the tuning order :math:`n_p` [-], or of the pivot radius :math:`R`
        [m] (then :math:`n_p = \\sqrt{R/r}`): exactly one.
    path : {"circular", "epicycloidal"}
        Path shape (see the module docstring).
    """

    name: str
    host: str
    r: str
    c: str
    count: str
    mass: str | None = None
    inertia: str | None = None
    order: str | None = None
    R: str | None = None
    path: str = "circular"

    @property
    def parameters(self) -> tuple[str, ...]:
        """Names of the parameters this element reads."""
        names = [self.mass or self.inertia, self.r, self.order or self.R, self.c, self.count]
        return tuple(dict.fromkeys(n for n in names if n is not None))

    @property
    def checks(self) -> dict[str, str]:
        """Admissible values of each parameter (see :func:`tvaopt.model.network.check_value`)."""
        check = {self.mass: "positive", self.inertia: "positive", self.r: "positive",
                 self.order: "order", self.R: "positive", self.c: "nonnegative",
                 self.count: "count"}
        return {name: check[name] for name in self.parameters}

    def values(self, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Mass ``m`` [kg] (all pendulums), ``r`` [m], ``order`` [-], ``c`` [N m s/rad] (all
        pendulums) and the vertex radius ``R0`` [m], each (B,)."""
        r = p[self.r]
        count = p[self.count]
        m = p[self.mass] if self.mass is not None else p[self.inertia or ""] / r**2
        order = self.tuning_order(p)
        return {"m": count * m, "r": r, "order": order, "c": count * p[self.c],
                "R0": r * (1.0 + order**2)}

    def tuning_order(self, p: Mapping[str, Any]) -> Any:
        """Tuning order [-]: the given ``order``, or :math:`\\sqrt{R/r}` from the pivot radius
        ``R`` and the pendulum's radius ``r`` (values or arrays by parameter name)."""
        if self.order is not None:
            return p[self.order]
        return np.sqrt(p[self.R or ""] / p[self.r])


PATH_IDS = {name: i for i, name in enumerate(PATHS)}


@njit(cache=True)
def path_terms(path: int, phi: float, r: float, order: float
               ) -> tuple[float, float, float, float]:
    """:math:`A, A', B, B'` of a path at :math:`\\varphi` (module docstring), for the compiled
    and ivp solvers. ``path`` is an id of :data:`PATH_IDS`. An epicycloidal pendulum beyond
    its cusp gives NaN (the solvers report a failed simulation)."""
    n2 = order * order
    R = n2 * r
    if path == 0:
        cs, sn = math.cos(phi), math.sin(phi)
        return (R * R + r * r + 2.0 * R * r * cs, -2.0 * R * r * sn,
                r * r + R * r * cs, -R * r * sn)
    R0 = R + r
    g2 = R0 * R0 - n2 * (1.0 + n2) * r * r * phi * phi
    if g2 <= 0.0:
        return math.nan, math.nan, math.nan, math.nan
    g = math.sqrt(g2)
    return (R0 * R0 - n2 * r * r * phi * phi, -2.0 * n2 * r * r * phi,
            r * g, -r * n2 * (1.0 + n2) * r * r * phi / g)
