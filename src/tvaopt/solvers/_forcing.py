"""Harmonic content of the loads, shared by the exact, steady and ivp solvers."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from tvaopt.model.network import LinearSystem
from tvaopt.scenario import Scenario


@dataclass(frozen=True)
class Harmonic:
    """One forcing frequency :math:`\\Omega = r\\omega`, as complex amplitudes.

    ``engine`` multiplies the engine direction: :math:`a\\sin(\\Omega t+\\alpha) =
    \\mathrm{Re}(-i a e^{i\\alpha} e^{i\\Omega t})`; ``drive`` is the complex amplitude of the drive
    oscillation angle :math:`\\delta\\varphi_v` [rad].
    """

    ratio: float
    engine: complex
    drive: complex


def harmonics(scenario: Scenario) -> list[Harmonic]:
    """The forcing harmonics, equal frequencies merged (so the steady variance is a plain sum)."""
    by_ratio: dict[float, list[complex]] = {}
    for o in scenario.engine.orders:
        amp = by_ratio.setdefault(float(o.order), [0j, 0j])
        amp[0] += -1j * o.amplitude * np.exp(1j * o.phase)
    d = scenario.drive
    if d.amplitude != 0.0:
        amp = by_ratio.setdefault(float(d.frequency_ratio), [0j, 0j])
        amp[1] += -1j * d.amplitude * np.exp(1j * d.phase)
    return [Harmonic(r, a[0], a[1]) for r, a in sorted(by_ratio.items())]


def common_period_ratio(ratios: list[float]) -> float:
    """The largest :math:`g` such that every ratio is an integer multiple of it.

    The response to all harmonics is periodic with period :math:`2\\pi/(g\\omega)`. Ratios are
    read as fractions with denominators up to 1000 (engine orders are multiples of 1/2).
    """
    fr = [Fraction(r).limit_denominator(1000) for r in ratios]
    num = 0
    den = 1
    for f in fr:
        den = den * f.denominator // np.gcd(den, f.denominator)
    for f in fr:
        num = int(np.gcd(num, f.numerator * (den // f.denominator)))
    return num / den


@dataclass(frozen=True)
class Outputs:
    """Linear outputs ``y = ox @ x + ov @ xdot + odk dphi_v + odc dphi_v_dot + oe T_e + om T_m``.

    Shapes: ``ox``, ``ov`` (B, K, n); ``odk``, ``odc``, ``oe``, ``om`` (B, K).
    """

    ox: np.ndarray
    ov: np.ndarray
    odk: np.ndarray
    odc: np.ndarray
    oe: np.ndarray
    om: np.ndarray

    @classmethod
    def signals(cls, system: LinearSystem, rows: list[int]) -> Outputs:
        """The named signals of ``system`` at ``rows``."""
        return cls(*system.outputs(rows))

    @classmethod
    def states(cls, system: LinearSystem) -> Outputs:
        """The state vector itself: angles then rates (relative to the steady rotation)."""
        B, n = system.batch, system.dof
        eye, zero = np.broadcast_to(np.eye(n), (B, n, n)), np.zeros((B, n, n))
        z = np.zeros((B, 2 * n))
        return cls(np.concatenate([eye, zero], 1), np.concatenate([zero, eye], 1), z, z, z, z)

    def offset(self, x_static: np.ndarray, mean_torque: float) -> np.ndarray:
        """The outputs at the static state under the mean torque, (B, K)."""
        return (np.einsum("bkn,bn->bk", self.ox, x_static)
                + (self.oe + self.om) * mean_torque)


def harmonic_response(system: LinearSystem, omega: np.ndarray, h: Harmonic, out: Outputs
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steady complex amplitudes for one harmonic at engine speeds ``omega`` [rad/s].

    Solves :math:`(\\mathbf K - \\Omega^2\\mathbf M + i\\Omega\\mathbf C)\\mathbf X = \\mathbf F`.

    Parameters
    ----------
    omega : ndarray (1, S) or (B, S)
        Engine speeds: the same S speeds for every row, or one set per row (speed-dependent
        systems are assembled per design and speed, so each row has its own speed).

    Returns
    -------
    Omega : ndarray (1 or B, S)
        Forcing frequency [rad/s].
    X : ndarray (B, S, n), complex
        State amplitudes [rad].
    Y : ndarray (B, S, K), complex
        Output amplitudes (including the drive and engine feedthrough).
    """
    Om = h.ratio * omega
    iw = 1j * Om[..., None]
    iw2 = iw[..., None]
    Z = system.K[:, None] + iw2 * system.C[:, None] + iw2**2 * system.M[:, None]
    F = (h.engine * system.engine[None, None, :]
         + h.drive * (system.drive_k[:, None, :] + iw * system.drive_c[:, None, :]))
    X, _ = solve_batch(Z, F)  # singular only at an undamped resonance: NaN, caught by callers
    Y = (np.einsum("bkn,bsn->bsk", out.ox, X) + iw * np.einsum("bkn,bsn->bsk", out.ov, X)
         + h.drive * (out.odk[:, None, :] + iw * out.odc[:, None, :])
         + h.engine * out.oe[:, None, :])
    return Om, X, Y


def solve_batch(A: np.ndarray, b: np.ndarray, *, least_squares: bool = False
                ) -> tuple[np.ndarray, np.ndarray]:
    """Solve ``A x = b`` for a batch (..., n, n) x (..., n); flag the singular entries.

    Returns ``(x, ok)`` with ``ok`` of shape ``A.shape[:-2]``. A singular ``A`` gives NaN and
    ``ok = False``, unless ``least_squares`` and ``b`` lies in its range (then the
    minimum-norm solution: e.g. a TMD with no spring has a static equilibrium at any angle).
    """
    try:
        return np.linalg.solve(A, b[..., None])[..., 0], np.ones(A.shape[:-2], dtype=bool)
    except np.linalg.LinAlgError:
        pass
    flatA = A.reshape(-1, *A.shape[-2:])
    flatb = np.broadcast_to(b, (*A.shape[:-1],)).reshape(flatA.shape[0], -1)
    x = np.full(flatb.shape, np.nan, dtype=np.result_type(A, b))
    ok = np.zeros(flatA.shape[0], dtype=bool)
    for i in range(flatA.shape[0]):
        try:
            x[i] = np.linalg.solve(flatA[i], flatb[i])
            ok[i] = True
        except np.linalg.LinAlgError:
            if least_squares:
                xi = np.linalg.lstsq(flatA[i], flatb[i], rcond=None)[0]
                if np.linalg.norm(flatA[i] @ xi - flatb[i]) <= 1e-9 * np.linalg.norm(flatb[i]):
                    x[i], ok[i] = xi, True
    return x.reshape(*A.shape[:-1]), ok.reshape(A.shape[:-2])


def static_state(system: LinearSystem, mean_torque: float) -> tuple[np.ndarray, np.ndarray]:
    """Static twist under the mean engine torque, :math:`\\mathbf K^{-1}\\mathbf f T_m`
    (:attr:`~tvaopt.model.network.LinearSystem.mean_force`: the engine and, with a road load,
    its constant reaction; then :math:`\\mathbf K` is singular, the right-hand side lies in
    its range and the minimum-norm solution fixes the free rigid-body angle).

    Returns the states (B, n) and a mask (B,): False where no static equilibrium exists
    (a part held by no spring carries the mean torque, so it accelerates).
    """
    rhs = system.mean_force * mean_torque
    if not system.rigid:
        return solve_batch(system.K, rhs, least_squares=True)
    # K is singular by construction (rounding may hide it from solve): minimum-norm solution
    scale = np.max(np.abs(system.K), axis=(1, 2), keepdims=True)
    x = np.einsum("bij,bj->bi", np.linalg.pinv(system.K / scale, rcond=1e-12), rhs) / scale[:, 0]
    resid = np.linalg.norm(np.einsum("bij,bj->bi", system.K, x) - rhs, axis=1)
    return x, resid <= 1e-9 * np.maximum(np.linalg.norm(rhs, axis=1), 1e-300)
