"""Compiled kernel: eigenvectors and their inverse for symmetric networks, from the eigenvalues.

For a network with symmetric :math:`\\mathbf M, \\mathbf C, \\mathbf K` (every network of
inertias, springs and dampers is: its matrices are the Hessians of a kinetic energy, a
dissipation function and a potential), the state matrix :math:`\\mathbf A = [[0, \\mathbf I],
[-\\mathbf M^{-1}\\mathbf K, -\\mathbf M^{-1}\\mathbf C]]` (Eq. 2) has, for each eigenvalue
:math:`\\lambda` and null vector :math:`\\mathbf x` of :math:`\\mathbf Q(\\lambda) =
\\lambda^2\\mathbf M + \\lambda\\mathbf C + \\mathbf K`,

.. math::

    \\mathbf v = \\begin{bmatrix}\\mathbf x \\\\ \\lambda\\mathbf x\\end{bmatrix}, \\qquad
    \\mathbf w = \\begin{bmatrix}(\\lambda\\mathbf M + \\mathbf C)\\mathbf x \\\\
    \\mathbf M\\mathbf x\\end{bmatrix}, \\qquad
    \\mathbf w^T\\mathbf v = \\mathbf x^T(2\\lambda\\mathbf M + \\mathbf C)\\mathbf x,

with :math:`\\mathbf A\\mathbf v = \\lambda\\mathbf v` and :math:`\\mathbf w^T\\mathbf A =
\\lambda\\mathbf w^T` (check: :math:`\\mathbf w^T\\mathbf A = [-\\mathbf x^T\\mathbf K,\\;
\\mathbf x^T(\\lambda\\mathbf M + \\mathbf C) - \\mathbf x^T\\mathbf C] = \\lambda[(\\lambda
\\mathbf M + \\mathbf C)\\mathbf x; \\mathbf M\\mathbf x]^T` since :math:`\\mathbf x^T\\mathbf
Q(\\lambda) = 0` by symmetry). Left and right eigenvectors of distinct eigenvalues are
orthogonal, so the rows :math:`\\mathbf w_j^T/\\mathbf w_j^T\\mathbf v_j` are the inverse of
the basis :math:`[\\mathbf v_j]`: O(n^2) a mode instead of a 2n x 2n inversion.

The null vector is found by inverse iteration (Wilkinson; as LAPACK's ``zlaein``): banded
Gaussian elimination of :math:`\\mathbf Q(\\lambda)` with partial pivoting, a pivot that
vanishes replaced by :math:`\\epsilon\\|\\mathbf Q\\|_1` (moduli as :math:`|re| + |im|`),
two solves from a vector of ones. With
:math:`\\lambda` from a backward-stable eigenvalue solver, :math:`\\mathbf Q(\\lambda)` is
singular to working precision and the first solve already amplifies the null direction by
about :math:`1/\\epsilon`. A conjugate pair gets the conjugate vectors. A repeated eigenvalue
(three identical tuned masses on one inertia: their two relative motions share one) would
get one vector twice, and the formula's rows would not be the inverse; nearly repeated ones
lose accuracy as :math:`\\epsilon\\|\\mathbf A\\|/\\text{gap}`. So
:func:`tvaopt.solvers.exact.eigen` probes :math:`\\mathbf V^{-1}\\mathbf V = \\mathbf I` on
one vector (:func:`tvaopt.solvers.exact.inverse_residual`) and takes the full
eigen-decomposition (LAPACK, and the inverse) for a design that fails the probe or whose
basis is ill-conditioned; a nearly repeated pair's smaller residual is removed from the
modal start by one step of iterative refinement
(:data:`tvaopt.solvers.exact.REFINE_RESIDUAL`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from tvaopt.solvers import _threads  # noqa: F401  (fork-safe threading layer first)

EPS = float(np.finfo(float).eps)


@njit(cache=True)
def bandwidth(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> int:
    """Largest :math:`|r - c|` of a non-zero entry of ``M``, ``C`` or ``K`` (n, n)."""
    n = M.shape[0]
    bw = 0
    for r in range(n):
        for c in range(n):
            if abs(r - c) > bw and (M[r, c] != 0 or C[r, c] != 0 or K[r, c] != 0):
                bw = abs(r - c)
    return bw


@njit(cache=True)
def _null_vector(lam: complex, M: np.ndarray, C: np.ndarray, K: np.ndarray, bw: int,
                 Q: np.ndarray, piv: np.ndarray, x: np.ndarray) -> None:
    """Null vector ``x`` (largest entry 1 in |re| + |im|) of :math:`\\lambda^2 M + \\lambda C
    + K` (bandwidth ``bw``, see :func:`bandwidth`) by inverse iteration (``Q``, ``piv``:
    scratch).

    Banded Gaussian elimination with partial pivoting (as LINPACK's ``gbfa``: a row swap
    moves the rows' entries right of the pivot column, so U has upper bandwidth 2 ``bw`` and
    the multipliers of step ``k`` stay in column ``k``); a dense network has ``bw = n - 1``.
    """
    n = M.shape[0]
    l2 = lam * lam
    norm = 0.0
    for c in range(n):  # (entries beyond 2 bw of the diagonal are never read)
        col = 0.0
        for r in range(max(0, c - 2 * bw), min(n, c + 2 * bw + 1)):
            if abs(r - c) <= bw:
                q = l2 * M[r, c] + lam * C[r, c] + K[r, c]
                col += abs(q.real) + abs(q.imag)  # (no hypot: it would dominate the cost)
            else:
                q = 0j
            Q[r, c] = q
        norm = max(norm, col)
    tiny = EPS * norm if norm > 0 else EPS
    for k in range(n):
        last = min(n - 1, k + bw)  # rows below k that can be non-zero in column k
        right = min(n - 1, k + 2 * bw)  # columns of U's band in row k
        p, best = k, abs(Q[k, k].real) + abs(Q[k, k].imag)
        for r in range(k + 1, last + 1):  # largest |re| + |im|, as izamax
            size = abs(Q[r, k].real) + abs(Q[r, k].imag)
            if size > best:
                p, best = r, size
        piv[k] = p
        if p != k:
            for c in range(k, right + 1):
                Q[k, c], Q[p, c] = Q[p, c], Q[k, c]
        if best < tiny:
            Q[k, k] = tiny
        d = Q[k, k]
        for r in range(k + 1, last + 1):
            if Q[r, k] != 0:
                f = Q[r, k] / d
                Q[r, k] = f
                for c in range(k + 1, right + 1):
                    Q[r, c] -= f * Q[k, c]
    for r in range(n):
        x[r] = 1.0
    for _ in range(2):
        for k in range(n):  # L y = P x, swaps and multipliers step by step (as gbsl)
            p = piv[k]
            if p != k:
                x[k], x[p] = x[p], x[k]
            for r in range(k + 1, min(n - 1, k + bw) + 1):
                x[r] -= Q[r, k] * x[k]
        for r in range(n - 1, -1, -1):  # U x = y
            acc = x[r]
            for c in range(r + 1, min(n - 1, r + 2 * bw) + 1):
                acc -= Q[r, c] * x[c]
            x[r] = acc / Q[r, r]
        big = 0.0
        for r in range(n):
            big = max(big, abs(x[r].real) + abs(x[r].imag))
        if not big > 0 or not np.isfinite(big):
            return
        for r in range(n):
            x[r] /= big


@njit(cache=True)
def _backward_error(lam: complex, M: np.ndarray, C: np.ndarray, K: np.ndarray, bw: int,
                    x: np.ndarray) -> float:
    """:math:`\\|\\mathbf Q(\\lambda)\\mathbf x\\|_\\infty / (\\|\\mathbf Q(\\lambda)\\|_\\infty
    \\|\\mathbf x\\|_\\infty)` of one pair (moduli as :math:`|re| + |im|`; NaN if not
    finite)."""
    n = M.shape[0]
    l2 = lam * lam
    res = norm = big = 0.0
    for r in range(n):
        acc = 0j
        row = 0.0
        for c in range(max(0, r - bw), min(n, r + bw + 1)):
            q = l2 * M[r, c] + lam * C[r, c] + K[r, c]
            acc += q * x[c]
            row += abs(q.real) + abs(q.imag)
        res = max(res, abs(acc.real) + abs(acc.imag))
        norm = max(norm, row)
        big = max(big, abs(x[r].real) + abs(x[r].imag))
    out = res / (norm * big)
    return out if np.isfinite(out) else np.nan


@njit(cache=True, parallel=True)
def symmetric_modes(lam: np.ndarray, M: np.ndarray, C: np.ndarray, K: np.ndarray,
                    V: np.ndarray, Vinv: np.ndarray, back: np.ndarray) -> None:
    """Eigenvectors ``V`` (B, 2n, 2n; columns of unit 2-norm) and their inverse ``Vinv`` from
    the eigenvalues ``lam`` (B, 2n; conjugate pairs adjacent) of symmetric networks ``M, C,
    K`` (B, n, n): see the module docstring. A mode whose normalisation vanishes (a defective
    eigenvalue) gets a non-finite row of ``Vinv``. ``back`` (B,): each design's largest
    backward error of a pair, :math:`\\|\\mathbf Q(\\lambda)\\mathbf x\\|_\\infty /
    (\\|\\mathbf Q(\\lambda)\\|_\\infty \\|\\mathbf x\\|_\\infty)` (rounding: about 1e-16;
    NaN if not finite).
    """
    B, m = lam.shape
    n = m // 2
    for b in prange(B):
        Q = np.empty((n, n), np.complex128)
        piv = np.empty(n, np.int64)
        x = np.empty(n, np.complex128)
        bw = bandwidth(M[b], C[b], K[b])
        back[b] = 0.0
        for j in range(m):
            lj = lam[b, j]
            if j > 0 and lj.imag < 0 and lam[b, j - 1] == np.conj(lj):
                for i in range(m):
                    V[b, i, j] = np.conj(V[b, i, j - 1])
                    Vinv[b, j, i] = np.conj(Vinv[b, j - 1, i])
                continue
            _null_vector(lj, M[b], C[b], K[b], bw, Q, piv, x)
            back[b] = max(back[b], _backward_error(lj, M[b], C[b], K[b], bw, x))
            s = 0.0
            scale = 1.0 + abs(lj) ** 2
            for r in range(n):
                s += scale * (x[r].real ** 2 + x[r].imag ** 2)
            s = 1.0 / np.sqrt(s)
            for r in range(n):
                x[r] *= s
            norm = 0j
            for r in range(n):
                mx = 0j
                cx = 0j
                for c in range(max(0, r - bw), min(n, r + bw + 1)):
                    mx += M[b, r, c] * x[c]
                    cx += C[b, r, c] * x[c]
                V[b, r, j] = x[r]
                V[b, n + r, j] = lj * x[r]
                Vinv[b, j, r] = lj * mx + cx
                Vinv[b, j, n + r] = mx
                norm += x[r] * (2.0 * lj * mx + cx)
            for i in range(m):
                Vinv[b, j, i] /= norm

