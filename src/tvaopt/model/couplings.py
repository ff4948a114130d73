"""Couplings between inertias: the torque a spring-damper element transmits.

A coupling joins inertia ``a`` to inertia ``b`` (or to the kinematic load drive, ``b = DRIVE``),
optionally through a gear stage of speed ratio :math:`n = \\omega_a/\\omega_b`, and transmits

.. math:: T = k\\theta + c\\dot\\theta + \\sum_e T_e(\\theta, \\dot\\theta, u_e),
          \\qquad \\theta = \\varphi_a / n - \\varphi_b,

acting as :math:`+T` on ``b`` and :math:`-T/n` on ``a`` (paper Eq. 17 for the DMF, Eq. 38 for
the TMD, Eq. 22 for the load; :math:`n = 1` without a gear stage). The twist and the torque
``T`` are those of the ``b`` side of the gear stage (the spring sits on the output shaft); the
``a`` side carries :math:`T/n`, available as the signal ``<name>_in``. The work is
:math:`T\\,d\\theta` on both sides, so the gear stage is lossless.

The elements :math:`T_e` are nonlinear parts of kinds listed in :mod:`tvaopt.model.kinds`
(two-stage spring, friction, stops). A coupling with no element is linear, which the exact,
steady and modal solvers need. A Python-only coupling may instead subclass :class:`Coupling`,
set ``linear = False`` and override :meth:`Coupling.torque`; only the ``ivp`` solver runs it
(``compiled`` runs the couplings made of the kind table's elements).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from tvaopt.model.kinds import get_kind

DRIVE = "drive"
"""Name of the kinematic load drive :math:`\\varphi_v(t)` (paper Eq. 22) as a coupling end."""


@dataclass(frozen=True)
class Element:
    """A nonlinear element of a coupling: a kind and the names of its parameters.

    Parameters
    ----------
    kind : str
        A name of :data:`tvaopt.model.kinds.KINDS`.
    params : tuple of str
        Parameter names, in the order of the kind's parameters (``CouplingKind.roles``).
    """

    kind: str
    params: tuple[str, ...]

    def __post_init__(self) -> None:
        kind = get_kind(self.kind)
        if len(self.params) != len(kind.params):
            from tvaopt.errors import InputError
            raise InputError(f"element {self.kind}", self.params,
                             "parameter names for " + ", ".join(kind.roles))


@dataclass(frozen=True)
class Coupling:
    """A massless spring-damper element between two inertias, optionally through a gear.

    Parameters
    ----------
    name : str
        Name of the coupling; its torque is the signal of this name (e.g. ``"Tf"``).
    a, b : str
        Inertia names; ``b`` may be :data:`DRIVE`. The twist is :math:`\\varphi_a/n -
        \\varphi_b`.
    k, c : str
        Names of the parameters holding the stiffness [N m/rad] and the viscous damping
        [N m s/rad] (of the ``b`` side).
    ratio : str, optional
        Name of the parameter holding the gear speed ratio :math:`n = \\omega_a/\\omega_b`
        [-] (> 0); ``None``: no gear stage.
    elements : tuple of Element
        Nonlinear elements in parallel with the spring and damper.
    """

    name: str
    a: str
    b: str
    k: str
    c: str
    ratio: str | None = None
    elements: tuple[Element, ...] = ()

    @property
    def linear(self) -> bool:
        """Whether the torque is linear in twist and twist rate (no elements)."""
        return not self.elements

    @property
    def parameters(self) -> tuple[str, ...]:
        """Names of the parameters this coupling reads (k, c, ratio, element parameters)."""
        out = [self.k, self.c] + ([self.ratio] if self.ratio else [])
        for e in self.elements:
            out += [p for p in e.params if p not in out]
        return tuple(dict.fromkeys(out))

    @property
    def checks(self) -> dict[str, str]:
        """Admissible values of each parameter: ``"nonnegative"`` or ``"positive"``."""
        out = {self.k: "nonnegative", self.c: "nonnegative"}
        if self.ratio:
            out[self.ratio] = "positive"
        for e in self.elements:
            for q, name in zip(get_kind(e.kind).params, e.params, strict=True):
                if out.get(name) != "positive":
                    out[name] = q.check
        return out

    def torque(self, params: Mapping[str, np.ndarray], twist: np.ndarray,
               rate: np.ndarray) -> np.ndarray:
        """Linear torque [N m] for twist [rad] and twist rate [rad/s] (Eq. 17).

        Python-only nonlinear couplings override this (and set ``linear = False``); couplings
        with elements are evaluated by the solvers through the kind table.
        """
        return params[self.k] * twist + params[self.c] * rate

    @property
    def python_only(self) -> bool:
        """Nonlinear through an overridden :meth:`torque`, not through elements: only the
        ``ivp`` solver can run it."""
        return not self.linear and not self.elements


def TwoStageCoupling(name: str, a: str, b: str, k: str, c: str, *, k2: str = "k2",
                     theta1: str = "theta1", ratio: str | None = None) -> Coupling:
    """A coupling with a two-stage arc spring: stiffness ``k`` up to a twist ``theta1`` [rad],
    ``k2`` [N m/rad] beyond (the kind ``two_stage`` of :mod:`tvaopt.model.kinds`)."""
    return Coupling(name, a, b, k, c, ratio=ratio, elements=(Element("two_stage", (k2, theta1)),))
