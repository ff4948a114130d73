"""Assembly of the batched linear system of a network (see :mod:`tvaopt.model.network`).

Each coupling enters through its coupling vector :math:`\\mathbf e = \\partial\\theta/\\partial
\\mathbf x` (:math:`1/n` at its input inertia, -1 at its output inertia), so a gear stage of
ratio :math:`n` adds :math:`k\\,\\mathbf e\\mathbf e^T` to the stiffness matrix: the reflected
stiffness :math:`k/n^2` on the input side. Pendulums enter linearised about their vertex
(:mod:`tvaopt.model.pendulums`). The output matrices give every signal as an affine function
of the state, the drive oscillation, the engine torque and the mean torque.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from tvaopt.errors import InputError
from tvaopt.model.couplings import DRIVE

if TYPE_CHECKING:
    from tvaopt.model.network import Drivetrain, LinearSystem


def inverse_mass(M: np.ndarray) -> np.ndarray:
    """Inverse (B, n, n) of the mass matrices ``M`` (B, n, n): the reciprocal diagonal where
    every ``M`` is diagonal (networks without pendulums; the same numbers as LU's inverse),
    else ``np.linalg.inv``."""
    n = M.shape[-1]
    diag = np.diagonal(M, axis1=-2, axis2=-1)
    if np.count_nonzero(M) > np.count_nonzero(diag):
        return np.linalg.inv(M)
    with np.errstate(divide="ignore"):
        return np.eye(n) * (1.0 / diag)[..., None, :]


def _rows(model: Drivetrain, p: dict[str, np.ndarray], omega: Any
          ) -> tuple[dict[str, np.ndarray], np.ndarray | None]:
    """Parameters per row, and each row's engine speed for speed-dependent networks."""
    if not model.speed_dependent:
        return p, None
    if omega is None:
        raise InputError("omega", None, "the engine speeds [rad/s]: the linear system of a "
                         "network with pendulums depends on the speed", where=f"model {model.name}")
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    batch = next(iter(p.values())).shape[0]
    return ({k: np.repeat(v, w.size) for k, v in p.items()}, np.tile(w, batch))


def assemble(model: Drivetrain, params: dict[str, np.ndarray], omega: Any = None
             ) -> LinearSystem:
    """The :class:`~tvaopt.model.network.LinearSystem` of ``model`` for resolved ``params``
    (and, for speed-dependent networks, the engine speeds ``omega`` [rad/s])."""
    from tvaopt.model.network import LinearSystem
    from tvaopt.model.topology import speed_factors
    p, w = _rows(model, params, omega)
    n, batch = len(model.dof_names), next(iter(p.values())).shape[0]
    s = speed_factors(model, p)
    M = np.zeros((batch, n, n))
    C, K = np.zeros_like(M), np.zeros_like(M)
    drive_k, drive_c = np.zeros((batch, n)), np.zeros((batch, n))
    for i, inertia in enumerate(model.inertias):
        M[:, i, i] = p[inertia.J]
    vectors = {}
    for cpl in model.couplings:
        e, ends = _coupling_vector(model, cpl, p, batch)
        vectors[cpl.name] = e
        _scatter(K, drive_k, e, p[cpl.k], cpl.b == DRIVE, ends)
        _scatter(C, drive_c, e, p[cpl.c], cpl.b == DRIVE, ends)
    engine = np.zeros(n)
    engine[model.index(model.engine_on)] = 1.0
    mean_force = np.broadcast_to(engine, (batch, n)).copy()
    if model.road is not None:
        v = model.index(model.road.on)
        C[:, v, v] += p[model.road.c]
        mean_force[:, v] -= 1.0 / s[model.road.on]
    for pend in model.pendulums:
        h, j = model.index(pend.host), model.index(pend.name)
        q = pend.values(p)
        M[:, h, h] += q["m"] * q["R0"] ** 2
        M[:, h, j] += q["m"] * q["r"] * q["R0"]
        M[:, j, h] += q["m"] * q["r"] * q["R0"]
        M[:, j, j] += q["m"] * q["r"] ** 2
        C[:, j, j] += q["c"]
        assert w is not None
        K[:, j, j] += q["m"] * (q["r"] * q["order"] * s[pend.host] * w) ** 2
    names, rows_of = _outputs(model, p, s, vectors, M, C, K, drive_k, drive_c, engine,
                              mean_force)
    return LinearSystem(M, C, K, engine, mean_force, drive_k, drive_c, names, rows_of,
                        omega=w, rigid=model.road is not None)


def _coupling_vector(model: Drivetrain, cpl: Any, p: dict[str, np.ndarray], batch: int
                     ) -> tuple[np.ndarray, list[int]]:
    """:math:`\\partial\\theta/\\partial\\mathbf x` of a coupling, (B, n): :math:`1/n` at its
    input inertia ``a``, -1 at its output inertia ``b`` (nothing for the drive); and the
    columns where it can be non-zero."""
    e = np.zeros((batch, len(model.dof_names)))
    ia, ib = model.index(cpl.a), model.index(cpl.b)
    e[:, ia] = 1.0 / p[cpl.ratio] if cpl.ratio else 1.0
    if ib is None:
        return e, [ia]
    e[:, ib] -= 1.0
    return e, sorted({ia, ib})


def _scatter(mat: np.ndarray, vec: np.ndarray, e: np.ndarray, value: np.ndarray,
             to_drive: bool, nonzero: list[int]) -> None:
    """Add a two-terminal element of ``value`` (B,) with coupling vector ``e`` (B, n).

    :math:`\\mathbf K \\mathrel{+}= k\\,\\mathbf e\\mathbf e^T`; an element ending at the drive
    also forces the network through ``vec`` (:math:`+k\\,\\mathbf e\\,\\delta\\varphi_v`).
    One function for M, C and K alike. Only the entries of ``nonzero`` (the columns where
    ``e`` can be non-zero: the coupling's one or two inertias) are touched; the others would
    add exact zeros.
    """
    for i in nonzero:
        for j in nonzero:
            mat[:, i, j] += value * e[:, i] * e[:, j]
    if to_drive:
        vec += value[:, None] * e


OutputMatrices = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""``out_x, out_v`` (B, K, n) and ``out_dk, out_dc, out_e, out_m`` (B, K) of K signals (see
:class:`~tvaopt.model.network.LinearSystem`)."""


def _outputs(model: Drivetrain, p: dict[str, np.ndarray], s: dict[str, np.ndarray],
             vectors: dict[str, np.ndarray], M: np.ndarray, C: np.ndarray, K: np.ndarray,
             drive_k: np.ndarray, drive_c: np.ndarray, engine: np.ndarray,
             mean_force: np.ndarray) -> tuple[tuple[str, ...], Callable[[list[int]],
                                                                     OutputMatrices]]:
    """Signal names, and the function that gives the output matrices of signal rows.

    The matrices are built for the rows asked for only (each set of rows once, then kept):
    a solver reads one to three signals of the several per coupling and inertia, and
    building all of them was most of the assembly's time for a chain of 16 inertias.
    """
    base = model._base_signals()
    names = tuple(base + list(model.aliases))
    index = {sig: i for i, sig in enumerate(base)}
    # each base row: how to build it; an alias row is its target's
    recipe: dict[int, tuple[str, Any]] = {}
    for cpl in model.couplings:
        recipe[index[cpl.name]] = ("torque", cpl)
        recipe[index[f"twist_{cpl.name}"]] = ("twist", cpl)
        if cpl.ratio:
            recipe[index[f"{cpl.name}_in"]] = ("input", cpl)
    if model.road is not None:
        recipe[index[model.road.name]] = ("road", model.road)
    ni = len(model.inertia_names)  # the inertias are the first ni states
    for i, name in enumerate(model.inertia_names):
        recipe[index[f"vel_{name}"]] = ("vel", i)
        recipe[index[f"acc_{name}"]] = ("acc", i)
    for pend in model.pendulums:
        recipe[index[f"phi_{pend.name}"]] = ("phi", model.index(pend.name))
    target = [index[t] for t in model.aliases.values()]
    batch, n = M.shape[:2]
    made: dict[tuple[int, ...], OutputMatrices] = {}

    @functools.cache
    def accelerations() -> tuple[np.ndarray, ...]:
        """Every inertia's acceleration rows (once): its row of M^-1 (-K x - C v + f)."""
        Mi = inverse_mass(M)[:, :ni]
        return (-(Mi @ K), -(Mi @ C), np.einsum("bij,bj->bi", Mi, drive_k),
                np.einsum("bij,bj->bi", Mi, drive_c), Mi @ engine,
                np.einsum("bij,bj->bi", Mi, mean_force - engine))

    def coupling(cpl: Any, torque: bool) -> tuple[np.ndarray, ...]:
        """Torque (``k e``, ``c e``) or twist (``e``, 0) rows of a coupling."""
        e = vectors[cpl.name]
        kk, cc = (p[cpl.k], p[cpl.c]) if torque else (np.ones(batch), np.zeros(batch))
        if cpl.b == DRIVE:
            return kk[:, None] * e, cc[:, None] * e, -kk, -cc
        return kk[:, None] * e, cc[:, None] * e, np.zeros(batch), np.zeros(batch)

    def rows_of(rows: list[int]) -> OutputMatrices:
        key = tuple(rows)
        if key in made:
            return made[key]
        k_out = len(rows)
        ox = np.zeros((batch, k_out, n))
        ov = np.zeros_like(ox)
        odk, odc, oe, om = (np.zeros((batch, k_out)) for _ in range(4))
        for j, r in enumerate(rows):
            kind, what = recipe[r if r < len(base) else target[r - len(base)]]
            if kind in ("torque", "twist"):
                ox[:, j], ov[:, j], odk[:, j], odc[:, j] = coupling(what, kind == "torque")
            elif kind == "input":  # the input side of a gear stage: the torque over n
                x, v, dk, dc = coupling(what, True)
                n_ratio = p[what.ratio][:, None]
                ox[:, j], ov[:, j] = x / n_ratio, v / n_ratio
                odk[:, j], odc[:, j] = dk / n_ratio[:, 0], dc / n_ratio[:, 0]
            elif kind == "road":
                ov[:, j, model.index(what.on)] = p[what.c]
                om[:, j] = 1.0 / s[what.on]
            elif kind == "vel":
                ov[:, j, what] = 1.0
            elif kind == "acc":
                ax, av, adk, adc, ae, am = accelerations()
                ox[:, j], ov[:, j] = ax[:, what], av[:, what]
                odk[:, j], odc[:, j], oe[:, j], om[:, j] = (adk[:, what], adc[:, what],
                                                            ae[:, what], am[:, what])
            else:  # a pendulum's angle
                ox[:, j, what] = 1.0
        made[key] = (ox, ov, odk, odc, oe, om)
        return made[key]

    return names, rows_of
