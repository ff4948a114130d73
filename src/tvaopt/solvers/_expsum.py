"""Signals as finite sums of complex exponentials, and their exact window statistics.

A linear drivetrain started from a known state and driven by constant plus harmonic torques
responds, in every signal, as

.. math:: s(t) = s_0 + \\sum_p z_p e^{\\mu_p t},

with :math:`\\mu_p` the forcing frequencies :math:`\\pm i\\Omega_h` and the eigenvalues
:math:`\\lambda_j` of the state matrix. Mean and variance over a window :math:`[t_0, t_1]` then
have a closed form (no time grid), since

.. math:: \\int_{t_0}^{t_1} e^{\\mu t}\\,dt = e^{\\mu t_0}\\, T\\, \\varphi_1(\\mu T),
          \\qquad \\varphi_1(z) = (e^z - 1)/z,

and the square of the sum is the double sum over pairs :math:`(p, q)` with exponent
:math:`\\mu_p + \\mu_q`. This NumPy form is the reference of the compiled kernel
:mod:`tvaopt.solvers._moments` (which the exact solver uses). Extrema are found by the
branch-and-bound search of :mod:`tvaopt.solvers._extrema`, in continuous time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tvaopt.solvers._extrema import extrema_rows
from tvaopt.solvers._threads import run_rows

_CHUNK_ELEMENTS = 4_000_000
"""Elements of the largest temporary complex array (rows x terms x grid points)."""


def phi1(z: np.ndarray) -> np.ndarray:
    """:math:`(e^z - 1)/z`, accurate near 0 (complex ``expm1``)."""
    small = np.abs(z) < 1e-8
    safe = np.where(small, 1.0, z)
    return np.where(small, 1.0 + 0.5 * z, np.expm1(safe) / safe)


@dataclass(frozen=True)
class ExpSum:
    """``s(t) - offset = Re(sum_p z[..., p] * exp(mu[..., p] * t))`` for many rows.

    Attributes
    ----------
    offset : ndarray, shape (R, K)
        Constant part of each of K outputs in R rows (designs x speeds).
    z : ndarray, shape (R, K, P), complex
        Coefficients.
    mu : ndarray, shape (R, 1, P) or (R, K, P), complex
        Exponents [1/s].
    """

    offset: np.ndarray
    z: np.ndarray
    mu: np.ndarray

    def window_moments(self, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact mean and standard deviation over :math:`[t_0, t_1]`, each (R, K)."""
        T = t1 - t0
        mu = self.mu  # (R, 1, P) or (R, K, P): the pair terms are computed once per row
        e1 = np.exp(mu * t0) * phi1(mu * T)  # (1/T) * integral of e^{mu t}
        mean = np.real(np.sum(self.z * e1, axis=-1))
        pair = mu[..., :, None] + mu[..., None, :]
        e2 = np.exp(pair * t0) * phi1(pair * T)  # (R, 1 or K, P, P)
        msq = np.real(np.einsum("rkp,rkq,rkpq->rk", self.z, self.z,
                                np.broadcast_to(e2, (*self.z.shape, self.z.shape[-1]))))
        var = msq - mean**2
        # var >= 0 mathematically; the closed form can come out at -1e-16 * msq by rounding
        var = np.where(var < 0, 0.0, var)
        return self.offset + mean, np.sqrt(var)

    def on_grid(self, t: np.ndarray) -> np.ndarray:
        """Values on a common time grid ``t`` (N,), shape (R, K, N), offset included.

        The exponentials are computed once per row and shared by its K outputs whenever the
        exponents are common (``mu`` of shape (R, 1, P)).
        """
        R, K, P = self.z.shape
        Km = self.mu.shape[1]
        out = np.empty((R, K, t.size))
        step = max(1, _CHUNK_ELEMENTS // max(1, Km * P * t.size))
        for lo in range(0, R, step):
            hi = min(R, lo + step)
            e = np.exp(self.mu[lo:hi, :, :, None] * t)  # (r, Km, P, N)
            e = np.broadcast_to(e, (hi - lo, K, P, t.size))
            out[lo:hi] = np.real(np.einsum("rkp,rkpn->rkn", self.z[lo:hi], e))
        return out + self.offset[..., None]

    def extrema(self, t0: float, t1: float, sample_rate: float, max_dt: float = np.inf,
                active: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Continuous-time maximum and minimum over :math:`[t_0, t_1]`, each (R, K).

        By the compiled branch-and-bound search of :mod:`tvaopt.solvers._extrema`: a grid of
        step at most ``1/sample_rate``, ``max_dt`` and 1/16 of the fastest period, bounds of
        the derivatives on every grid segment, and every segment that could hold a higher
        value refined in continuous time (no cap on the number of candidate peaks; the
        grid step only sets the cost). Rows where ``active`` (R,) is False give NaN.
        """
        R, K, _ = self.z.shape
        act = np.ones(R, dtype=bool) if active is None else np.asarray(active, dtype=bool)
        vmax, vmin = np.empty((R, K)), np.empty((R, K))
        dt = min(1.0 / sample_rate, max_dt)
        # writable C arrays: one compiled specialisation (a read-only view, e.g. of a
        # broadcast, would compile the kernel a second time)
        off = np.require(self.offset, float, ("C", "W"))
        z = np.require(self.z, complex, ("C", "W"))
        mu = np.require(self.mu, complex, ("C", "W"))
        if mu.shape[1] == 1:
            run_rows(extrema_rows, R, off, z, mu[:, 0], act, float(t0), float(t1), dt, vmax,
                     vmin)
            return vmax, vmin
        for k in range(K):  # exponents per output
            hi, lo = np.empty((R, 1)), np.empty((R, 1))
            run_rows(extrema_rows, R, off[:, k:k + 1].copy(), z[:, k:k + 1].copy(),
                     mu[:, k].copy(), act, float(t0), float(t1), dt, hi, lo)
            vmax[:, k], vmin[:, k] = hi[:, 0], lo[:, 0]
        return vmax, vmin


def grid_step(rates: np.ndarray, sample_rate: float, points_per_period: int = 16) -> float:
    """Grid step [s]: at most ``1/sample_rate`` and ``1/(points_per_period f)`` for the fastest
    rate ``f = |mu|/(2 pi)`` present, so each oscillation is sampled finely enough to bracket
    its extrema."""
    fmax = float(np.max(np.abs(rates))) / (2 * np.pi) if rates.size else 0.0
    dt = 1.0 / sample_rate
    if fmax > 0:
        dt = min(dt, 1.0 / (points_per_period * fmax))
    return dt
