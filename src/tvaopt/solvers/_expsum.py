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
:math:`\\mu_p + \\mu_q`. Extrema are found on a grid and refined by Newton's method on
:math:`s'(t) = 0` with the analytic derivatives, so peak-to-peak values are continuous-time
values too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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

    def _eval(self, t: np.ndarray, order: int = 0) -> np.ndarray:
        """Value (order 0) or derivative of the oscillating part at per-row times ``t``.

        ``t`` has shape (R, K, M): M candidate times per output.
        """
        mu = np.broadcast_to(self.mu, self.z.shape)[:, :, None, :]
        e = np.exp(mu * t[..., None])
        return np.real(np.sum(self.z[:, :, None, :] * mu**order * e, axis=-1))

    def on_grid(self, t: np.ndarray) -> np.ndarray:
        """Values on a common time grid ``t`` (N,), shape (R, K, N), offset included."""
        R, K, P = self.z.shape
        out = np.empty((R, K, t.size))
        step = max(1, _CHUNK_ELEMENTS // max(1, K * P * t.size))
        mu = np.broadcast_to(self.mu, self.z.shape)
        for lo in range(0, R, step):
            hi = min(R, lo + step)
            e = np.exp(mu[lo:hi, :, :, None] * t)  # (r, K, P, N)
            out[lo:hi] = np.real(np.einsum("rkp,rkpn->rkn", self.z[lo:hi], e))
        return out + self.offset[..., None]

    def extrema(self, t0: float, t1: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Continuous-time maximum and minimum over :math:`[t_0, t_1]`, each (R, K).

        A uniform grid of step at most ``dt`` brackets the local extrema; those whose grid
        value is within :data:`CANDIDATE_MARGIN` of the range from the grid extremum (at most
        :data:`MAX_CANDIDATES`) are refined by Newton's method on :math:`s' = 0`, kept inside
        their grid interval. Refining several candidates matters: with beating or a slowly
        decaying envelope, neighbouring peaks differ by less than the grid's sampling error,
        so the grid alone can rank them wrongly. A result is never below the grid value.
        """
        n = max(3, int(np.ceil((t1 - t0) / dt)) + 1)
        t = np.linspace(t0, t1, n)
        h = t[1] - t[0]
        R, K, P = self.z.shape
        vmax = np.empty((R, K))
        vmin = np.empty((R, K))
        step = max(1, _CHUNK_ELEMENTS // max(1, K * P * n))
        for lo in range(0, R, step):
            hi = min(R, lo + step)
            sub = ExpSum(self.offset[lo:hi], self.z[lo:hi], self.mu[lo:hi])
            grid = sub.on_grid(t) - sub.offset[..., None]
            for sign, dest in ((1.0, vmax), (-1.0, vmin)):
                idx = candidates(sign * grid)
                tt = t[idx]
                lo_t, hi_t = np.maximum(tt - h, t0), np.minimum(tt + h, t1)
                best = np.max(np.take_along_axis(sign * grid, idx, axis=-1), axis=-1)
                for _ in range(8):
                    d1 = sign * sub._eval(tt, 1)
                    d2 = sign * sub._eval(tt, 2)
                    ok = d2 < 0
                    step_t = np.where(ok, -d1 / np.where(ok, d2, -1.0), 0.0)
                    tt = np.clip(tt + step_t, lo_t, hi_t)
                refined = np.max(sign * sub._eval(tt, 0), axis=-1)
                dest[lo:hi] = sign * np.maximum(best, refined) + sub.offset
        return vmax, vmin


CANDIDATE_MARGIN = 0.05
"""Local maxima within this fraction of (max - min) of the grid maximum are refined."""
MAX_CANDIDATES = 32


def candidates(grid: np.ndarray) -> np.ndarray:
    """Indices (..., M) of the grid's local maxima worth refining (see :meth:`ExpSum.extrema`).

    Rows with fewer qualifying maxima repeat their best index, so the shape is fixed.
    """
    g = grid
    left = np.concatenate([np.full((*g.shape[:-1], 1), -np.inf), g[..., :-1]], -1)
    right = np.concatenate([g[..., 1:], np.full((*g.shape[:-1], 1), -np.inf)], -1)
    gmax = g.max(-1, keepdims=True)
    margin = CANDIDATE_MARGIN * (gmax - g.min(-1, keepdims=True))
    keep = (g >= left) & (g >= right) & (g >= gmax - margin)
    score = np.where(keep, g, -np.inf)
    m = min(MAX_CANDIDATES, g.shape[-1])
    idx = np.argpartition(-score, m - 1, axis=-1)[..., :m]
    top = np.argmax(g, axis=-1)[..., None]
    valid = np.isfinite(np.take_along_axis(score, idx, -1))
    return np.where(valid, idx, top)


def grid_step(rates: np.ndarray, sample_rate: float, points_per_period: int = 16) -> float:
    """Grid step [s]: at most ``1/sample_rate`` and ``1/(points_per_period f)`` for the fastest
    rate ``f = |mu|/(2 pi)`` present, so each oscillation is sampled finely enough to bracket
    its extrema."""
    fmax = float(np.max(np.abs(rates))) / (2 * np.pi) if rates.size else 0.0
    dt = 1.0 / sample_rate
    if fmax > 0:
        dt = min(dt, 1.0 / (points_per_period * fmax))
    return dt
