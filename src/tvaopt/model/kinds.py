"""The coupling-kind table: nonlinear elements that a coupling may carry beside its k and c.

Every coupling transmits its linear part :math:`k\\theta + c\\dot\\theta` plus the torques of its
*elements*, each of a kind listed in :data:`KINDS`. A kind is a short definition: its
parameters (with units and admissible ranges) and one scalar torque function, written once in
plain Python and compiled with numba. Every solver reads the kinds from this table: the
``compiled`` solver calls the compiled functions through :func:`compiled_dispatch`, the ``ivp``
solver calls the same functions as plain Python (``py_func``). A new nonlinear kind is a new
entry here, not a new solver.

The torque function of a kind has the signature

``torque(p, k, c, twist, rate, state, speed) -> (T, dstate)``

with ``p`` the element's parameter values (float64 array, in the order of
:attr:`CouplingKind.params`), ``k``, ``c`` the coupling's linear stiffness [N m/rad] and damping
[N m s/rad], ``twist`` [rad] and ``rate`` [rad/s] the coupling's twist and twist rate, ``state``
the element's internal state (a kind has at most one; 0.0 for stateless kinds), ``speed`` the
mean rotation speed [rad/s] of the coupling's first inertia. It returns the element's torque
[N m] (acting like the coupling torque: :math:`-T` on the first inertia, :math:`+T` on the
second) and the time derivative of its state.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import Any

from numba import njit

from tvaopt.errors import unknown_name

CHECKS = ("nonnegative", "positive")


@dataclass(frozen=True)
class KindParam:
    """A parameter of a coupling kind.

    Parameters
    ----------
    role : str
        Its key in a coupling table of the ``[model]`` schema (e.g. ``"k2"``).
    unit : str
        Unit (e.g. ``"N m/rad"``).
    check : {"nonnegative", "positive"}
        Admissible values.
    default : float or None
        Value when the coupling table omits the key; ``None``: required.
    description : str
        Meaning, one line.
    """

    role: str
    unit: str
    check: str
    default: float | None
    description: str


@dataclass(frozen=True)
class CouplingKind:
    """A nonlinear element kind: parameters, internal states and its torque function."""

    name: str
    params: tuple[KindParam, ...]
    n_states: int
    torque: Any
    """numba dispatcher of the torque function (``torque.py_func`` is the Python function)."""
    description: str

    @property
    def roles(self) -> tuple[str, ...]:
        """Parameter keys, in the order of ``p``."""
        return tuple(q.role for q in self.params)


@njit(cache=True, inline="always")
def _sign(x: float) -> float:
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@njit(cache=True)
def two_stage_torque(p, k, c, twist, rate, state, speed):
    """Second stage of an arc spring (on top of :math:`k\\theta`).

    .. math:: T_2 = (k_2 - k)\\,\\mathrm{sign}(\\theta)\\max(|\\theta| - \\theta_1, 0)

    so the total spring torque has slope :math:`k` up to :math:`|\\theta| = \\theta_1` and
    :math:`k_2` beyond. ``p = (k2, theta1)``.
    """
    excess = abs(twist) - p[1]
    if excess <= 0.0:
        return 0.0, 0.0
    return (p[0] - k) * excess * _sign(twist), 0.0


@njit(cache=True)
def friction_torque(p, k, c, twist, rate, state, speed):
    """Coulomb friction with stick-slip (a Jenkins element), optionally behind a clearance.

    A slider at twist ``state`` (:math:`u`) carries an elastic stick phase of width
    :math:`\\theta_s` (``slip``) and, around it, a free play of :math:`\\pm\\theta_c`
    (``clearance``; a friction control plate). With :math:`e = \\theta - u`,
    :math:`d = |e| - \\theta_c` and the friction level
    :math:`T_f = T_0 + \\mu_r \\Omega^2` (arc springs pressed outward by the centrifugal
    force; :math:`\\Omega` the mean speed of the first inertia):

    .. math::

        T = \\mathrm{sign}(e)\\, T_f \\min(\\max(d, 0)/\\theta_s,\\ 1), \\qquad
        \\dot u = \\begin{cases} \\dot\\theta & d \\ge \\theta_s,\\
        \\dot\\theta\\, e > 0 \\ \\text{(sliding)}\\\\ 0 & \\text{otherwise (stick or play)}
        \\end{cases}

    The stick stiffness is :math:`T_f/\\theta_s`, finite, so no sign function makes the
    equations stiff. Driven through a slow cycle of amplitude :math:`A` the element dissipates
    :math:`4 T_f (A - \\theta_c - \\theta_s)` per cycle above the slip threshold and nothing
    below it. ``p = (T0, mu_r, slip, clearance)``.
    """
    level = p[0] + p[1] * speed * speed
    e = twist - state
    d = abs(e) - p[3]
    if d <= 0.0 or level <= 0.0:
        return 0.0, 0.0
    s = _sign(e)
    if d < p[2]:
        return s * level * d / p[2], 0.0
    if rate * s > 0.0:
        return s * level, rate
    return s * level, 0.0


@njit(cache=True)
def stop_torque(p, k, c, twist, rate, state, speed):
    """End stops: a stiff contact beyond :math:`\\pm\\theta_{stop}`.

    .. math:: T_s = k_s\\,\\mathrm{sign}(\\theta)\\max(|\\theta| - \\theta_{stop}, 0)

    ``p = (stop_angle, stop_stiffness)``.
    """
    excess = abs(twist) - p[0]
    if excess <= 0.0:
        return 0.0, 0.0
    return p[1] * excess * _sign(twist), 0.0


KINDS: dict[str, CouplingKind] = {
    "two_stage": CouplingKind(
        "two_stage",
        (KindParam("k2", "N m/rad", "nonnegative", None, "second-stage stiffness"),
         KindParam("theta1", "rad", "positive", None, "twist at which the second stage "
                   "engages")),
        0, two_stage_torque, "two-stage (piecewise linear) arc spring"),
    "friction": CouplingKind(
        "friction",
        (KindParam("friction", "N m", "nonnegative", None, "friction torque T0 at rest"),
         KindParam("mu_r", "N m s^2/rad^2", "nonnegative", 0.0, "growth of the friction "
                   "torque with the square of the speed (arc-spring centrifugal friction)"),
         KindParam("slip", "rad", "positive", 1e-3, "stick twist: the friction torque builds "
                   "up elastically over this twist before the element slides"),
         KindParam("clearance", "rad", "nonnegative", 0.0, "free play each way before the "
                   "friction acts (friction control plate)")),
        1, friction_torque, "Coulomb friction with stick-slip (Jenkins element)"),
    "stop": CouplingKind(
        "stop",
        (KindParam("stop_angle", "rad", "positive", None, "twist at which the stops "
                   "engage, either direction"),
         KindParam("stop_stiffness", "N m/rad", "nonnegative", 1e6, "contact stiffness "
                   "of the stops")),
        0, stop_torque, "end stops (stiff contact beyond a maximum twist)"),
}
"""The coupling kinds, by name (``"linear"``, the base of every coupling, is not listed)."""

KIND_IDS: dict[str, int] = {name: i for i, name in enumerate(KINDS)}
"""Integer id of each kind in compiled code (the order of :data:`KINDS`)."""


def get_kind(name: str, where: str | None = None) -> CouplingKind:
    """The kind of this name (an :class:`~tvaopt.errors.InputError` names the known ones)."""
    if name not in KINDS:
        raise unknown_name("kind", name, ["linear", *KINDS], where=where)
    return KINDS[name]


@cache
def compiled_dispatch() -> Callable[..., tuple[float, float]]:
    """One compiled function ``dispatch(kind_id, p, k, c, twist, rate, state, speed)`` that
    calls the torque function of kind ``kind_id`` (:data:`KIND_IDS`), generated from
    :data:`KINDS` so that compiled solvers never hold a per-kind copy."""
    lines = ["def dispatch(kind, p, k, c, twist, rate, state, speed):"]
    namespace: dict[str, Any] = {}
    for name, i in KIND_IDS.items():
        # inlined (numba IR) with error_model="numpy" (a division by zero gives inf/NaN, no
        # exception path): the compiled right-hand side then holds no calls at all
        torque = KINDS[name].torque
        namespace[f"f{i}"] = njit(inline="always", error_model="numpy")(
            getattr(torque, "py_func", torque))
        lines += [f"    if kind == {i}:",
                  f"        return f{i}(p, k, c, twist, rate, state, speed)"]
    lines.append("    return 0.0, 0.0")
    exec("\n".join(lines), namespace)
    return njit(inline="always", error_model="numpy")(namespace["dispatch"])
