"""Assembly of the batched linear system of a network (see :mod:`tvaopt.model.network`).

Each coupling enters through its coupling vector :math:`\\mathbf e = \\partial\\theta/\\partial
\\mathbf x` (:math:`1/n` at its input inertia, -1 at its output inertia), so a gear stage of
ratio :math:`n` adds :math:`k\\,\\mathbf e\\mathbf e^T` to the stiffness matrix: the reflected
stiffness :math:`k/n^2` on the input side. Pendulums enter linearised about their vertex
(:mod:`tvaopt.model.pendulums`). The output matrices give every signal as an affine function
of the state, the drive oscillation, the engine torque and the mean torque.
"""

from __future__ import annotations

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
    out = _outputs(model, p, s, vectors, M, C, K, drive_k, drive_c, engine, mean_force)
    return LinearSystem(M, C, K, engine, mean_force, drive_k, drive_c, *out, omega=w,
                        rigid=model.road is not None)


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


def _outputs(model: Drivetrain, p: dict[str, np.ndarray], s: dict[str, np.ndarray],
             vectors: dict[str, np.ndarray], M: np.ndarray, C: np.ndarray, K: np.ndarray,
             drive_k: np.ndarray, drive_c: np.ndarray, engine: np.ndarray,
             mean_force: np.ndarray) -> tuple[Any, ...]:
    """Signal names and output matrices (see :class:`LinearSystem`)."""
    base = model._base_signals()
    batch, n = M.shape[:2]
    rows = {sig: i for i, sig in enumerate(base)}
    ox = np.zeros((batch, len(base), n))
    ov = np.zeros_like(ox)
    odk, odc, oe, om = (np.zeros((batch, len(base))) for _ in range(4))
    for cpl in model.couplings:
        e, drive = vectors[cpl.name], cpl.b == DRIVE
        ones, zeros = np.ones(batch), np.zeros(batch)
        for sig, kk, cc in ((cpl.name, p[cpl.k], p[cpl.c]), (f"twist_{cpl.name}", ones, zeros)):
            r = rows[sig]
            ox[:, r], ov[:, r] = kk[:, None] * e, cc[:, None] * e
            if drive:
                odk[:, r], odc[:, r] = -kk, -cc
        if cpl.ratio:
            src, r = rows[cpl.name], rows[f"{cpl.name}_in"]
            n_ratio = p[cpl.ratio][:, None]
            ox[:, r], ov[:, r] = ox[:, src] / n_ratio, ov[:, src] / n_ratio
            odk[:, r], odc[:, r] = odk[:, src] / n_ratio[:, 0], odc[:, src] / n_ratio[:, 0]
    if model.road is not None:
        r, v = rows[model.road.name], model.index(model.road.on)
        ov[:, r, v] = p[model.road.c]
        om[:, r] = 1.0 / s[model.road.on]
    Minv = inverse_mass(M)
    ni = len(model.inertia_names)  # the inertias are the first ni states
    vel = [rows[f"vel_{name}"] for name in model.inertia_names]
    acc = [rows[f"acc_{name}"] for name in model.inertia_names]
    ov[:, vel, np.arange(ni)] = 1.0
    Mi = Minv[:, :ni]  # acceleration of each inertia: its row of M^-1 (-K x - C v + f)
    ox[:, acc] = -(Mi @ K)
    ov[:, acc] = -(Mi @ C)
    odk[:, acc] = np.einsum("bij,bj->bi", Mi, drive_k)
    odc[:, acc] = np.einsum("bij,bj->bi", Mi, drive_c)
    oe[:, acc] = Mi @ engine
    om[:, acc] = np.einsum("bij,bj->bi", Mi, mean_force - engine)
    for pend in model.pendulums:
        ox[:, rows[f"phi_{pend.name}"], model.index(pend.name)] = 1.0
    names = base + list(model.aliases)
    alias_rows = [rows[t] for t in model.aliases.values()]
    mats = [ox, ov, odk, odc, oe, om]
    if alias_rows:
        mats = [np.concatenate([m, m[:, alias_rows]], axis=1) for m in mats]
    return (tuple(names), *mats)
