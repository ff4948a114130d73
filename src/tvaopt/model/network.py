"""The generic drivetrain of paper Eq. 2 as a network of inertias and couplings.

A :class:`Drivetrain` is a topology whose numbers are parameter *names*; :meth:`Drivetrain.resolve`
validates a mapping of parameter values (scalars or arrays, one entry per design of a batch)
and :meth:`Drivetrain.assemble` builds the batched linear system

.. math:: \\mathbf M \\ddot{\\mathbf x} + \\mathbf C \\dot{\\mathbf x} + \\mathbf K \\mathbf x =
          \\mathbf b_e T_e(t) + \\mathbf k_d \\delta\\varphi_v(t)
          + \\mathbf c_d \\delta\\dot\\varphi_v(t)

in coordinates relative to the mean rotation of the load drive, :math:`\\varphi = \\omega_v t +
x`. Rigid rotation at :math:`\\omega_v` stores no energy in the couplings, so the ramp of Eq. 22
cancels exactly; what is left is linear time-invariant with constant plus harmonic forcing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from tvaopt._validate import as_finite_array, check_nonnegative, check_positive
from tvaopt.errors import InputError, unknown_name
from tvaopt.model.couplings import DRIVE, Coupling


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
class LinearSystem:
    """Batched matrices of a linear drivetrain, for ``B`` designs with ``n`` inertias.

    Attributes
    ----------
    M, C, K : ndarray, shape (B, n, n)
        Inertia [kg m^2], damping [N m s/rad] and stiffness [N m/rad] matrices.
    engine : ndarray, shape (n,)
        Where the engine torque acts (a unit vector).
    drive_k, drive_c : ndarray, shape (B, n)
        Forcing by the drive oscillation angle [N m/rad] and rate [N m s/rad].
    signals : tuple of str
        Signal names, in the row order of the output matrices.
    out_x, out_v : ndarray, shape (B, n_sig, n)
        Signal = out_x @ x + out_v @ xdot + out_dk * dphi_v + out_dc * dphi_v_dot.
    out_dk, out_dc : ndarray, shape (B, n_sig)
        Feedthrough of the drive oscillation.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    engine: np.ndarray
    drive_k: np.ndarray
    drive_c: np.ndarray
    signals: tuple[str, ...]
    out_x: np.ndarray
    out_v: np.ndarray
    out_dk: np.ndarray
    out_dc: np.ndarray

    @property
    def batch(self) -> int:
        """Number of designs ``B``."""
        return self.M.shape[0]

    @property
    def dof(self) -> int:
        """Number of inertias ``n``."""
        return self.M.shape[1]

    def signal_rows(self, names: list[str] | tuple[str, ...]) -> list[int]:
        """Row indices of the named signals."""
        rows = []
        for name in names:
            if name not in self.signals:
                raise unknown_name("signal", name, self.signals)
            rows.append(self.signals.index(name))
        return rows


def _scatter(mat: np.ndarray, vec: np.ndarray, ia: int, ib: int | None, value: np.ndarray) -> None:
    """Add a two-terminal element of ``value`` (B,) between dofs ``ia`` and ``ib``.

    ``ib is None`` means the other end is the kinematic drive: only the diagonal term goes into
    ``mat`` and the coupling to the drive goes into ``vec``. One function for M, C and K alike.
    """
    mat[:, ia, ia] += value
    if ib is None:
        vec[:, ia] += value
    else:
        mat[:, ib, ib] += value
        mat[:, ia, ib] -= value
        mat[:, ib, ia] -= value


@dataclass(frozen=True)
class Drivetrain:
    """A drivetrain model: inertias, couplings, where the engine acts, and defaults.

    Parameters
    ----------
    name : str
        Model name (e.g. ``"dmf"``).
    inertias : tuple of Inertia
        The bodies, engine side first by convention.
    couplings : tuple of Coupling
        Spring-damper elements; exactly one should end at :data:`~tvaopt.model.couplings.DRIVE`
        (the load, whose torque is the transmission input shaft torque ``Tg``).
    engine_on : str
        Name of the inertia the engine torque acts on.
    defaults : mapping of str to float
        Values of parameters that are not design variables (e.g. the load ``kv``, ``cv``).
    aliases : mapping of str to str
        Extra signal names (e.g. ``"twist": "twist_Tf"`` for the DMF twist
        :math:`\\varphi_p - \\varphi_s`).
    """

    name: str
    inertias: tuple[Inertia, ...]
    couplings: tuple[Coupling, ...]
    engine_on: str
    defaults: Mapping[str, float] = field(default_factory=dict)
    aliases: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        names = [i.name for i in self.inertias]
        if len(set(names)) != len(names) or DRIVE in names:
            raise InputError(f"{self.name}.inertias", names, f"unique names other than {DRIVE!r}")
        if self.engine_on not in names:
            raise unknown_name(f"{self.name}.engine_on", self.engine_on, names)
        for c in self.couplings:
            for end in (c.a, c.b):
                if end not in names and end != DRIVE:
                    raise unknown_name(f"{self.name}.couplings.{c.name}", end, [*names, DRIVE])
        cnames = [c.name for c in self.couplings]
        if len(set(cnames)) != len(cnames):
            raise InputError(f"{self.name}.couplings", cnames, "unique coupling names")
        for alias, target in self.aliases.items():
            if target not in self._base_signals():
                raise unknown_name(f"{self.name}.aliases.{alias}", target, self._base_signals())

    # ---- names -------------------------------------------------------------------------
    @property
    def inertia_names(self) -> list[str]:
        """Names of the bodies, in the order of the state vector."""
        return [i.name for i in self.inertias]

    @property
    def parameter_names(self) -> list[str]:
        """All parameter names the model reads, inertias first."""
        out = [i.J for i in self.inertias]
        for c in self.couplings:
            out += [p for p in c.parameters if p not in out]
        return out

    @property
    def is_linear(self) -> bool:
        """Whether every coupling is linear (then the exact solvers apply)."""
        return all(c.linear for c in self.couplings)

    def _base_signals(self) -> list[str]:
        return [c.name for c in self.couplings] + [f"twist_{c.name}" for c in self.couplings]

    @property
    def signal_names(self) -> list[str]:
        """Coupling torques by coupling name [N m], twists ``twist_<name>`` [rad], aliases."""
        return self._base_signals() + list(self.aliases)

    def canonical_signal(self, name: str) -> str:
        """Resolve an alias to its base signal name (raises on unknown names)."""
        if name in self.aliases:
            return self.aliases[name]
        if name not in self._base_signals():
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
            Unknown or missing names, NaN or inf, a non-positive inertia, a negative stiffness
            or damping.
        """
        known = self.parameter_names
        for key in params:
            if key not in known:
                raise unknown_name("parameter", key, known, where=f"model {self.name}")
        merged = {**self.defaults, **params}
        missing = [p for p in known if p not in merged]
        if missing:
            raise InputError("parameter", missing[0], "a value for every model parameter: "
                             + ", ".join(known), where=f"model {self.name}")
        inertia_params = {i.J for i in self.inertias}
        coupling_kc = {p for c in self.couplings for p in c.nonnegative}
        values: dict[str, np.ndarray] = {}
        for p in known:
            if p in inertia_params:
                arr = check_positive(merged[p], p, where=f"model {self.name}")
            elif p in coupling_kc:
                arr = check_nonnegative(merged[p], p, where=f"model {self.name}")
            else:
                arr = as_finite_array(merged[p], p, where=f"model {self.name}")
            if arr.ndim > 1:
                raise InputError(p, arr.shape, "a scalar or a 1-D array",
                                 where=f"model {self.name}")
            values[p] = arr
        try:
            shape = np.broadcast_shapes(*(np.shape(v) for v in values.values()), (1,))
        except ValueError:
            shapes = {k: np.shape(v) for k, v in values.items()}
            raise InputError("parameters", shapes, "arrays of one common length") from None
        return {k: np.broadcast_to(np.atleast_1d(v), shape).astype(float)
                for k, v in values.items()}

    def linearised(self) -> Drivetrain:
        """The same network with every coupling replaced by its linear part (k, c)."""
        return replace(self, couplings=tuple(
            c if c.linear else Coupling(c.name, c.a, c.b, c.k, c.c) for c in self.couplings))

    def signal_values(self, p: Mapping[str, Any], names: list[str], x: np.ndarray,
                      v: np.ndarray, dphi: np.ndarray, dphi_rate: np.ndarray) -> np.ndarray:
        """Signals of one design from states, for any coupling (linear or not).

        Parameters
        ----------
        p : mapping
            Scalar parameter values of one design.
        names : list of str
            Signal names (aliases allowed).
        x, v : ndarray, shape (n, ...)
            Angles [rad] and rates [rad/s] relative to the drive rotation.
        dphi, dphi_rate : ndarray, shape (...)
            Drive oscillation angle [rad] and rate [rad/s].

        Returns
        -------
        ndarray, shape (len(names), ...)
        """
        out = []
        by_name = {c.name: c for c in self.couplings}
        for name in names:
            base = self.canonical_signal(name)
            cpl = by_name[base.removeprefix("twist_")]
            ia, ib = self.index(cpl.a), self.index(cpl.b)
            tw = x[ia] - (dphi if ib is None else x[ib])
            if base.startswith("twist_"):
                out.append(np.broadcast_to(tw, np.shape(x[0])))
                continue
            rate = v[ia] - (dphi_rate if ib is None else v[ib])
            out.append(cpl.torque(p, tw, rate))
        return np.array(out)

    # ---- assembly ----------------------------------------------------------------------
    def index(self, inertia: str) -> int | None:
        """State index of an inertia; ``None`` for the drive."""
        return None if inertia == DRIVE else self.inertia_names.index(inertia)

    def assemble(self, params: Mapping[str, Any]) -> LinearSystem:
        """Batched M, C, K, forcing and output matrices (the linear couplings only).

        Raises
        ------
        InputError
            If a coupling is nonlinear (only the ``ivp`` solver handles those).
        """
        if not self.is_linear:
            bad = next(c.name for c in self.couplings if not c.linear)
            raise InputError("coupling", bad, "linear couplings only for the exact, steady and "
                             "modal solvers; use solver 'ivp'", where=f"model {self.name}")
        p = self.resolve(params)
        n, batch = len(self.inertias), next(iter(p.values())).shape[0]
        M = np.zeros((batch, n, n))
        C = np.zeros_like(M)
        K = np.zeros_like(M)
        drive_k, drive_c = np.zeros((batch, n)), np.zeros((batch, n))
        for i, inertia in enumerate(self.inertias):
            M[:, i, i] = p[inertia.J]
        for cpl in self.couplings:
            ia, ib = self.index(cpl.a), self.index(cpl.b)
            assert ia is not None
            _scatter(K, drive_k, ia, ib, p[cpl.k])
            _scatter(C, drive_c, ia, ib, p[cpl.c])
        engine = np.zeros(n)
        engine[self.inertia_names.index(self.engine_on)] = 1.0

        base = self._base_signals()
        names = base + list(self.aliases)
        rows = {s: i for i, s in enumerate(base)}
        out_x = np.zeros((batch, len(base), n))
        out_v = np.zeros_like(out_x)
        out_dk = np.zeros((batch, len(base)))
        out_dc = np.zeros_like(out_dk)
        for cpl in self.couplings:
            ia, ib = self.index(cpl.a), self.index(cpl.b)
            for sig, kk, cc in ((cpl.name, p[cpl.k], p[cpl.c]),
                                (f"twist_{cpl.name}", np.ones(batch), np.zeros(batch))):
                r = rows[sig]
                out_x[:, r, ia] += kk
                out_v[:, r, ia] += cc
                if ib is None:
                    out_dk[:, r] -= kk
                    out_dc[:, r] -= cc
                else:
                    out_x[:, r, ib] -= kk
                    out_v[:, r, ib] -= cc
        alias_rows = [rows[t] for t in self.aliases.values()]
        if alias_rows:
            out_x = np.concatenate([out_x, out_x[:, alias_rows]], axis=1)
            out_v = np.concatenate([out_v, out_v[:, alias_rows]], axis=1)
            out_dk = np.concatenate([out_dk, out_dk[:, alias_rows]], axis=1)
            out_dc = np.concatenate([out_dc, out_dc[:, alias_rows]], axis=1)
        return LinearSystem(M, C, K, engine, drive_k, drive_c, tuple(names),
                            out_x, out_v, out_dk, out_dc)
