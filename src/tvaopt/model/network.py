"""The generic drivetrain of paper Eq. 2 as a network of inertias, couplings and pendulums.

A :class:`Drivetrain` is a topology whose numbers are parameter *names*;
:meth:`Drivetrain.resolve` validates a mapping of parameter values (scalars or arrays, one
entry per design of a batch) and :meth:`Drivetrain.assemble` builds the batched linear system

.. math:: \\mathbf M \\ddot{\\mathbf x} + \\mathbf C \\dot{\\mathbf x} + \\mathbf K \\mathbf x =
          \\mathbf b_e T_e(t) + \\mathbf f_r T_m + \\mathbf k_d \\delta\\varphi_v(t)
          + \\mathbf c_d \\delta\\dot\\varphi_v(t)

in coordinates relative to the steady rotation of each inertia, :math:`\\varphi_i = s_i\\omega t
+ x_i`, with :math:`\\omega` the engine speed and :math:`s_i` the speed factor of inertia *i*
(1 on the engine side, divided by each gear ratio on the way to the wheels). Steady rotation
stores no energy in the couplings, so the ramp of Eq. 22 cancels exactly; what is left is linear
time-invariant with constant plus harmonic forcing. The load end is either the kinematic drive
of Eq. 22 (a coupling to ``"drive"``) or a viscous road load on an inertia
(:class:`RoadLoad`), whose constant part :math:`\\mathbf f_r T_m` balances the mean engine
torque (steady driving at the engine speed); with a road load the network keeps its rigid-body
mode.

The network's topology is checked when it is built (names, ends, connectivity, a load), its
values when they are resolved (signs, ratios, speed consistency around loops).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np

from tvaopt._validate import as_finite_array
from tvaopt.errors import InputError, unknown_name
from tvaopt.model.assembly import inverse_mass
from tvaopt.model.couplings import DRIVE, Coupling
from tvaopt.model.pendulums import MAX_ORDER, Pendulum

SIGNAL_PREFIXES = ("twist_", "vel_", "acc_", "phi_")
"""Prefixes of generated signal names (a coupling name may not start with one)."""


@dataclass(frozen=True)
class Inertia:
    """A rigid rotating body.

    Parameters
    ----------
    name : str
        Name of the body (e.g. ``"p"`` for the primary flywheel).
    J : str
        Name of the parameter holding its moment of inertia [kg m^2].
    """

    name: str
    J: str


@dataclass(frozen=True)
class RoadLoad:
    """A viscous road load on an inertia, linearised about steady driving.

    The load torque is :math:`T_m/s_v + c\\,\\dot x_v`: its constant part balances the mean
    engine torque reflected to the inertia (the vehicle drives steadily at the engine speed),
    :math:`c = dT_{road}/d\\Omega` [N m s/rad] damps the rigid-body mode.

    Parameters
    ----------
    on : str
        The inertia (usually the vehicle).
    c : str
        Parameter name of the damping [N m s/rad] (> 0).
    name : str
        Name of its torque signal [N m].
    """

    on: str
    c: str
    name: str = "T_road"


@dataclass(frozen=True)
class LinearSystem:
    """Batched matrices of a linear drivetrain, for ``B`` rows with ``n`` degrees of freedom.

    A row is a design, or (for speed-dependent networks, those with pendulums) a design at one
    engine speed, given in :attr:`omega`.

    Attributes
    ----------
    M, C, K : ndarray, shape (B, n, n)
        Inertia [kg m^2], damping [N m s/rad] and stiffness [N m/rad] matrices.
    engine : ndarray, shape (n,)
        Where the engine torque acts (a unit vector).
    mean_force : ndarray, shape (B, n)
        Generalised force per unit mean engine torque [-]: the engine plus the road load's
        constant reaction; the static state solves :math:`\\mathbf K\\mathbf x =
        \\mathbf f T_m`.
    drive_k, drive_c : ndarray, shape (B, n)
        Forcing by the drive oscillation angle [N m/rad] and rate [N m s/rad].
    signals : tuple of str
        Signal names, in the row order of the output matrices.
    output_rows : callable
        Signal rows (a list of K indices into :attr:`signals`) to their output matrices
        ``(out_x, out_v, out_dk, out_dc, out_e, out_m)``, see :meth:`outputs`; each set of
        rows is built once, when first asked for.
    omega : ndarray (B,) or None
        Engine speed of each row [rad/s] for speed-dependent networks; ``None`` otherwise.
    rigid : bool
        Whether the network keeps its rigid-body mode (a road load, no drive): then
        :attr:`K` is singular by construction.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    engine: np.ndarray
    mean_force: np.ndarray
    drive_k: np.ndarray
    drive_c: np.ndarray
    signals: tuple[str, ...]
    output_rows: Callable[[list[int]], tuple[np.ndarray, ...]] = field(repr=False)
    omega: np.ndarray | None = None
    rigid: bool = False

    def outputs(self, rows: Sequence[int]) -> tuple[np.ndarray, ...]:
        """Output matrices of the signals at ``rows`` (K of them): ``out_x, out_v`` (B, K,
        n), ``out_dk, out_dc, out_e, out_m`` (B, K), with

        signal = out_x @ x + out_v @ xdot + out_dk dphi_v + out_dc dphi_v_dot
        + out_e T_e(t) + out_m T_m

        (the drive oscillation's angle and rate, the engine torque, the mean torque). The
        arrays are shared between calls: read them, do not write them."""
        return self.output_rows([int(r) for r in rows])

    @property
    def batch(self) -> int:
        """Number of rows ``B``."""
        return self.M.shape[0]

    @property
    def dof(self) -> int:
        """Number of degrees of freedom ``n`` (inertias, then pendulums)."""
        return self.M.shape[1]

    def state_matrix(self) -> np.ndarray:
        r"""First-order system matrix (B, 2n, 2n) of :math:`\dot z = A z + \dots`,
        :math:`z = (x, \dot x)`: :math:`A = [[0, I], [-M^{-1}K, -M^{-1}C]]` (Eq. 2)."""
        n = self.dof
        Minv = inverse_mass(self.M)
        A = np.zeros((self.batch, 2 * n, 2 * n))
        A[:, :n, n:] = np.eye(n)
        A[:, n:, :n] = -Minv @ self.K
        A[:, n:, n:] = -Minv @ self.C
        return A

    def signal_rows(self, names: list[str] | tuple[str, ...]) -> list[int]:
        """Row indices of the named signals."""
        rows = []
        for name in names:
            if name not in self.signals:
                raise unknown_name("signal", name, self.signals)
            rows.append(self.signals.index(name))
        return rows


_BAD = {"positive": lambda a: a <= 0, "nonnegative": lambda a: a < 0,
        "order": lambda a: (a <= 0) | (a > MAX_ORDER),
        "count": lambda a: (a < 1) | (a != np.round(a))}
"""The values each check of :func:`check_value` rejects."""
_STRICTNESS = {"any": 0, "nonnegative": 1, "positive": 2, "order": 3, "count": 4}
"""Which check a parameter read in several places takes (the highest): each admits a
subset of the one below it, except ``count`` against ``order``, where a count is the
stricter (an order shared with a count of pendulums is a modelling error no value
repairs)."""


def check_value(value: Any, check: str, name: str, where: str) -> np.ndarray:
    """Validate parameter values against a check of the kind table or the network.

    ``"positive"`` (> 0), ``"nonnegative"`` (>= 0), ``"order"`` (a tuning order in
    (0, 20]), ``"count"`` (an integer >= 1), ``"any"`` (finite).
    """
    arr = as_finite_array(value, name, where=where)
    if check == "any":
        return arr
    bad = _BAD[check](arr)
    if np.any(bad):
        allowed = {"positive": "a value > 0", "nonnegative": "a value >= 0",
                   "order": f"a tuning order in (0, {MAX_ORDER:g}]",
                   "count": "an integer >= 1"}[check]
        raise InputError(name, float(arr[bad].ravel()[0]), allowed, where=where)
    return arr


@dataclass(frozen=True)
class Drivetrain:
    """A drivetrain model: inertias, couplings, pendulums, the engine, the load, and defaults.

    Parameters
    ----------
    name : str
        Model name (e.g. ``"dmf"``).
    inertias : tuple of Inertia
        The bodies, engine side first by convention.
    couplings : tuple of Coupling
        Spring-damper elements, optionally through gear stages and with nonlinear elements.
    engine_on : str
        Name of the inertia the engine torque acts on (speed factor 1).
    defaults : mapping of str to float
        Values of parameters that are not design variables (e.g. the load ``kv``, ``cv``).
    aliases : mapping of str to str
        Extra signal names (e.g. ``"twist": "twist_Tf"`` for the DMF twist
        :math:`\\varphi_p - \\varphi_s`).
    pendulums : tuple of Pendulum
        Centrifugal pendulum absorbers (:mod:`tvaopt.model.pendulums`).
    road : RoadLoad, optional
        A viscous road load instead of (or in the absence of) a coupling to the drive.
    description : str
        One line for ``tvaopt show``.
    """

    name: str
    inertias: tuple[Inertia, ...]
    couplings: tuple[Coupling, ...]
    engine_on: str
    defaults: Mapping[str, float] = field(default_factory=dict)
    aliases: Mapping[str, str] = field(default_factory=dict)
    pendulums: tuple[Pendulum, ...] = ()
    road: RoadLoad | None = None
    description: str = ""

    def __post_init__(self) -> None:
        from tvaopt.model.topology import check_topology
        check_topology(self)

    # ---- names -------------------------------------------------------------------------
    # The names and checks below depend only on the (frozen) fields and are read on every
    # evaluation: each is built once per network (``cached_property`` stores it in the
    # instance's ``__dict__``, which a frozen dataclass allows and ``replace`` starts afresh)
    # and handed out as a new list or dict, so a caller that edits one changes nothing here.
    @cached_property
    def _inertia_names(self) -> tuple[str, ...]:
        return tuple(i.name for i in self.inertias)

    @cached_property
    def _dof_names(self) -> tuple[str, ...]:
        return self._inertia_names + tuple(p.name for p in self.pendulums)

    @property
    def inertia_names(self) -> list[str]:
        """Names of the bodies, in the order of the state vector."""
        return list(self._inertia_names)

    @property
    def dof_names(self) -> list[str]:
        """Degrees of freedom: the inertias, then the pendulums."""
        return list(self._dof_names)

    @property
    def parameter_names(self) -> list[str]:
        """All parameter names the model reads, inertias first."""
        return list(self._checks)

    @property
    def checks(self) -> dict[str, str]:
        """Admissible values of every parameter (see :func:`check_value`), inertias first."""
        return dict(self._checks)

    @cached_property
    def _checks(self) -> dict[str, str]:
        out: dict[str, str] = {i.J: "positive" for i in self.inertias}
        groups = [c.checks for c in self.couplings] + [p.checks for p in self.pendulums]
        if self.road is not None:
            groups.append({self.road.c: "positive"})
        for g in groups:
            for k, v in g.items():  # a name read in several places takes the strictest check
                if _STRICTNESS[v] > _STRICTNESS[out.get(k, "any")]:
                    out[k] = v
        return out

    @property
    def is_linear(self) -> bool:
        """Whether every coupling is linear (then the exact solvers apply; pendulums are then
        taken in their linearised form)."""
        return all(c.linear for c in self.couplings)

    @property
    def speed_dependent(self) -> bool:
        """Whether the linear system depends on the engine speed (pendulums)."""
        return bool(self.pendulums)

    def _base_signals(self) -> list[str]:
        return list(self._base_signal_names)

    @cached_property
    def _base_signal_names(self) -> tuple[str, ...]:
        out: list[str] = []
        for c in self.couplings:
            out += [c.name, f"twist_{c.name}"] + ([f"{c.name}_in"] if c.ratio else [])
        if self.road is not None:
            out.append(self.road.name)
        out += [f"{p}_{i}" for i in self._inertia_names for p in ("vel", "acc")]
        out += [f"phi_{p.name}" for p in self.pendulums]
        return tuple(out)

    @property
    def signal_names(self) -> list[str]:
        """Coupling torques by coupling name [N m] (``<name>_in``: the input side of a gear
        stage), twists ``twist_<name>`` [rad], the road load torque [N m], speed deviations
        ``vel_<inertia>`` [rad/s] and angular accelerations ``acc_<inertia>`` [rad/s^2],
        pendulum angles ``phi_<pendulum>`` [rad], aliases."""
        return self._base_signals() + list(self.aliases)

    def canonical_signal(self, name: str) -> str:
        """Resolve an alias to its base signal name (raises on unknown names)."""
        if name in self.aliases:
            return self.aliases[name]
        if name not in self._base_signal_names:
            raise unknown_name("signal", name, self.signal_names)
        return name

    # ---- parameters --------------------------------------------------------------------
    def resolve(self, params: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """Validate parameter values and broadcast them to one batch.

        Parameters
        ----------
        params : mapping
            Values by parameter name (scalars or 1-D arrays of a common length); missing names
            take :attr:`defaults`.

        Returns
        -------
        dict of str to ndarray, each of shape (B,)

        Raises
        ------
        InputError
            Unknown or missing names, NaN or inf, a value outside its admissible range, gear
            ratios that disagree around a loop.
        """
        where = f"model {self.name}"
        if not isinstance(params, Mapping):
            raise InputError("params", params, "a mapping of parameter names to values",
                             where=where)
        checks = self._checks
        for key in params:
            if key not in checks:
                raise unknown_name("parameter", key, checks, where=where)
        merged = {**self.defaults, **params}
        missing = [p for p in checks if p not in merged]
        if missing:
            raise InputError("parameter", missing, "a value for every model parameter: "
                             + ", ".join(checks), where=where)
        values: dict[str, np.ndarray] = {}
        for p, check in checks.items():
            arr = check_value(merged[p], check, p, where)
            if arr.ndim > 1:
                raise InputError(p, arr.shape, "a scalar or a 1-D array", where=where)
            values[p] = arr
        try:
            shape = np.broadcast_shapes(*(np.shape(v) for v in values.values()), (1,))
        except ValueError:
            shapes = {k: np.shape(v) for k, v in values.items()}
            raise InputError("parameters", shapes, "arrays of one common length",
                             where=where) from None
        if shape[0] == 0:
            raise InputError("parameters", "an empty batch", "at least one design", where=where)
        out = {k: np.broadcast_to(np.atleast_1d(v), shape).astype(float)
               for k, v in values.items()}
        self.speed_factors(out)  # ratios must agree around every loop
        for pend in self.pendulums:  # a tuning order given by its pivot radius: sqrt(R / r)
            if pend.R is not None:
                order = pend.tuning_order(out)
                bad = order > MAX_ORDER
                if np.any(bad):
                    i = int(np.argmax(bad))
                    raise InputError(pend.R, float(out[pend.R][i]), f"a pivot radius R <= "
                                     f"{MAX_ORDER ** 2:g} r (pendulum {pend.name}: its "
                                     f"tuning order sqrt(R / r) = {order[i]:.4g} with "
                                     f"r = {out[pend.r][i]:.4g} m must be in (0, "
                                     f"{MAX_ORDER:g}])", where=where)
        return out

    def speed_factors(self, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Mean speed of each inertia and of the drive per unit engine speed, (B,) each.

        1 for the engine's inertia, divided by the ratio of each gear stage crossed towards
        the load. Raises :class:`InputError` if two paths to an inertia disagree.
        """
        from tvaopt.model.topology import speed_factors
        return speed_factors(self, p)

    def rotating_inertia(self, params: Mapping[str, Any]) -> np.ndarray:
        """Inertia of the whole network reflected to the engine speed [kg m^2], (B,).

        :math:`\\sum_i J_i s_i^2` over the inertias (speed factors :math:`s_i`) plus, for each
        pendulum set, its mass at the vertex radius, :math:`m R_0^2 s_h^2`: the kinetic energy
        of steady rotation is :math:`\\tfrac12 J\\omega^2`. The difference between two designs
        is the inertia an absorber adds.
        """
        p = self.resolve(params)
        s = self.speed_factors(p)
        total = sum(p[i.J] * s[i.name] ** 2 for i in self.inertias)
        for pend in self.pendulums:
            q = pend.values(p)
            total = total + q["m"] * q["R0"] ** 2 * s[pend.host] ** 2
        return np.asarray(total, dtype=float)

    def linearised(self) -> Drivetrain:
        """The same network with every coupling replaced by its linear part (k, c, ratio)."""
        return replace(self, couplings=tuple(
            c if c.linear and type(c) is Coupling else
            Coupling(c.name, c.a, c.b, c.k, c.c, ratio=c.ratio) for c in self.couplings))

    # ---- assembly ----------------------------------------------------------------------
    def index(self, inertia: str) -> int | None:
        """State index of an inertia or pendulum; ``None`` for the drive."""
        return None if inertia == DRIVE else self._dof_names.index(inertia)

    def assemble(self, params: Mapping[str, Any], omega: Any = None) -> LinearSystem:
        """Batched M, C, K, forcing and output matrices (linear couplings, linearised
        pendulums).

        Parameters
        ----------
        params : mapping
            Parameter values (see :meth:`resolve`).
        omega : array (S,), optional
            Engine speeds [rad/s]; required for speed-dependent networks (pendulums), whose
            rows are then design x speed (row ``b * S + s``), ignored otherwise.

        Raises
        ------
        InputError
            If a coupling is nonlinear (the ``compiled`` and ``ivp`` solvers handle those).
        """
        if not self.is_linear:
            bad = next(c.name for c in self.couplings if not c.linear)
            raise InputError("coupling", bad, "linear couplings only for the exact, steady and "
                             "modal solvers; use solver 'compiled' or 'ivp'",
                             where=f"model {self.name}")
        from tvaopt.model.assembly import assemble
        return assemble(self, self.resolve(params), omega)
