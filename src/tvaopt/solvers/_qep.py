"""Compiled kernels for symmetric networks: the eigenvalues, refined from the undamped modes,
and the eigenvectors and their inverse from the eigenvalues.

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

The eigenvalues themselves (:func:`refined_eigenvalues`) start from the undamped modes
:math:`\\mathbf K\\boldsymbol\\phi_j = \\omega_j^2\\mathbf M\\boldsymbol\\phi_j` (a symmetric
eigenproblem of n, against LAPACK's nonsymmetric one of 2n for the state matrix) with the
modal damping :math:`c_j = \\boldsymbol\\phi_j^T\\mathbf C\\boldsymbol\\phi_j`, and are
refined one by one by Rayleigh functional iteration in the banded factorisation above. Two
starts that meet on one complex pair (close modes coupled by the damping) leave one pair
missing, which :func:`_hidden_pair` recovers from the traces of the state matrix. A start
that does not converge, or starts that meet otherwise (heavy non-proportional damping,
repeated eigenvalues, a second pair found twice), send their design to LAPACK's eigenvalues.
"""

from __future__ import annotations

import numpy as np
from numba import njit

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
def _factor(lam: complex, M: np.ndarray, C: np.ndarray, K: np.ndarray, bw: int,
            Q: np.ndarray, piv: np.ndarray) -> None:
    """LU factors of :math:`\\lambda^2 M + \\lambda C + K` (bandwidth ``bw``, see
    :func:`bandwidth`) into ``Q`` and ``piv``.

    Banded Gaussian elimination with partial pivoting (as LINPACK's ``gbfa``: a row swap
    moves the rows' entries right of the pivot column, so U has upper bandwidth 2 ``bw`` and
    the multipliers of step ``k`` stay in column ``k``); a dense network has ``bw = n - 1``.
    A pivot that vanishes is replaced by :math:`\\epsilon\\|\\mathbf Q\\|_1`.
    """
    n = M.shape[0]
    l2 = lam * lam
    norm = 0.0
    for c in range(n):  # U's band with its fill-in above, L's below (nothing else is read)
        col = 0.0
        for r in range(max(0, c - 2 * bw), min(n, c + bw + 1)):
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


@njit(cache=True)
def _solve(Q: np.ndarray, piv: np.ndarray, bw: int, x: np.ndarray) -> None:
    """``x`` <- :math:`\\mathbf Q^{-1}` ``x`` from the factors of :func:`_factor` (as
    LINPACK's ``gbsl``)."""
    n = Q.shape[0]
    for k in range(n):  # L y = P x, swaps and multipliers step by step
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


@njit(cache=True)
def _null_vector(lam: complex, M: np.ndarray, C: np.ndarray, K: np.ndarray, bw: int,
                 Q: np.ndarray, piv: np.ndarray, x: np.ndarray) -> None:
    """Null vector ``x`` (largest entry 1 in |re| + |im|) of :math:`\\lambda^2 M + \\lambda C
    + K` (bandwidth ``bw``) by inverse iteration: two solves (:func:`_factor`,
    :func:`_solve`) from a vector of ones (``Q``, ``piv``: scratch)."""
    n = M.shape[0]
    _factor(lam, M, C, K, bw, Q, piv)
    for r in range(n):
        x[r] = 1.0
    for _ in range(2):
        _solve(Q, piv, bw, x)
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


@njit(cache=True, nogil=True)
def symmetric_modes(lo: int, hi: int, lam: np.ndarray, M: np.ndarray, C: np.ndarray,
                    K: np.ndarray, V: np.ndarray, Vinv: np.ndarray, back: np.ndarray) -> None:
    """For designs ``lo`` to ``hi - 1`` (a batch's ranges run on threads,
    :func:`tvaopt.solvers._threads.run_rows`): eigenvectors ``V`` (B, 2n, 2n; columns of
    unit 2-norm) and their inverse ``Vinv`` from
    the eigenvalues ``lam`` (B, 2n; conjugate pairs adjacent) of symmetric networks ``M, C,
    K`` (B, n, n): see the module docstring. A mode whose normalisation vanishes (a defective
    eigenvalue) gets a non-finite row of ``Vinv``. ``back`` (B,): each design's largest
    backward error of a pair, :math:`\\|\\mathbf Q(\\lambda)\\mathbf x\\|_\\infty /
    (\\|\\mathbf Q(\\lambda)\\|_\\infty \\|\\mathbf x\\|_\\infty)` (rounding: about 1e-16;
    NaN if not finite).
    """
    _, m = lam.shape
    n = m // 2
    for b in range(lo, hi):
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


MAX_REFINE_STEPS = 30
"""Most steps of :func:`_refine` for one eigenvalue; a start that has not converged by then
sends its design to LAPACK's eigenvalues."""
REFINE_TOL = 1e-7
""":func:`_refine` has converged when a step moves the eigenvalue by at most this times
:math:`|\\lambda|`, plus :data:`REFINE_FLOOR`. The iteration converges at least
quadratically near a simple eigenvalue, so after a step that small the error is of the order
of its square, 1e-14 (relative); each pair's backward error is checked afterwards in any case
(:data:`tvaopt.solvers.exact.MAX_BACKWARD_ERROR`), and ``tests/test_qep.py`` checks the
eigenvalues against LAPACK's to 1e-12 of the largest."""
REFINE_FLOOR = 1e-13
"""The absolute part of the convergence test, times :math:`\\lambda_s` (the largest start's
modulus, the network's frequency scale): for an eigenvalue near 0, whose steps end in rounding
noise; small against the relative part for every eigenvalue above 1e-6 :math:`\\lambda_s`."""
REAL_TOL = 1e-10
"""A complex start that converges to an imaginary part of at most this times
:math:`|\\lambda| + \\lambda_s` has found a real eigenvalue (an overdamped mode: the other
real one is refined from the other root of the Rayleigh functional at its vector)."""
RIGID_RATIO = 1e-10
"""A design whose smallest undamped :math:`\\omega^2` is at most this times its largest has a
rigid-body mode (a driveline on a road load: an eigenvalue 0 and a slow one beside it) and
takes LAPACK's eigenvalues: near 0 the Rayleigh functional's :math:`\\mathbf x^T\\mathbf
K\\mathbf x` cancels to about :math:`\\epsilon\\|\\mathbf K\\|`, which left the truck
driveline's slow eigenvalue (-4e-3 1/s) off by 2e-9 (5e-7 relative) and its basis's probe
residual at up to 4.8e-8 against 1.8e-9 with LAPACK's eigenvalues (100 designs of
``benchmarks/bench_symmetric_path.py``, measured before this rule): past
:data:`tvaopt.solvers.exact.MAX_PROBE_RESIDUAL`, i.e. the full decomposition for 60 of them."""
ZETA_MAX = 2.0
"""A design with a mode whose modal damping ratio :math:`c_j / (2\\omega_j)` exceeds this
takes LAPACK's eigenvalues without an attempt: the undamped modes are poor starts under heavy,
non-proportional damping (of 100 chains of 16 damped up to 500 N m s/rad, 95% have such a
mode and every refinement of theirs failed, ``benchmarks/bench_symmetric_path.py``'s
heavily damped case; none of the benchmark's chains of 8 and 16, damped up to 50, has)."""
MIN_GAP = 1e-8
"""Two eigenvalues of one design closer than this times :math:`|\\lambda| + \\lambda_s`
are taken as one found twice (or a repeated pair): the design takes LAPACK's eigenvalues."""

_CONVERGED, _FAILED, _LEFT_REAL_AXIS = 0, 1, 2


@njit(cache=True)
def _roots(a: complex, b: complex, c: complex) -> tuple[complex, complex]:
    """The roots of :math:`a\\lambda^2 + b\\lambda + c = 0` without cancellation
    (:math:`q = -(b \\pm \\sqrt{b^2 - 4ac})/2` with the sign that adds magnitudes, roots
    :math:`q/a` and :math:`c/q`)."""
    sq = np.sqrt(b * b - 4.0 * a * c)
    if (np.conj(b) * sq).real < 0:
        sq = -sq
    q = -0.5 * (b + sq)
    if q == 0:
        return 0j, 0j
    return q / a, c / q


@njit(cache=True)
def _refine(lam: complex, x: np.ndarray, M: np.ndarray, C: np.ndarray, K: np.ndarray,
            bw: int, scale: float, real: bool, Q: np.ndarray, piv: np.ndarray,
            y: np.ndarray) -> tuple[complex, complex, int]:
    """An eigenvalue of :math:`\\mathbf Q(\\lambda) = \\lambda^2\\mathbf M + \\lambda\\mathbf C
    + \\mathbf K` near ``lam``, from the start vector ``x`` (overwritten), by Rayleigh
    functional iteration (nonlinear inverse iteration with the Rayleigh functional of a
    symmetric problem; cubic convergence near a simple eigenvalue):

    .. math:: \\mathbf x \\leftarrow \\mathbf Q(\\lambda)^{-1}\\mathbf Q'(\\lambda)\\mathbf x,
              \\qquad \\lambda \\leftarrow \\text{the root nearest } \\lambda \\text{ of }
              \\mathbf x^T\\mathbf Q(\\lambda)\\mathbf x = 0

    (:math:`\\mathbf Q' = 2\\lambda\\mathbf M + \\mathbf C`; the transpose, not the conjugate
    transpose: for symmetric matrices the left null vector is the right one).

    Returns the eigenvalue, the functional's other root at the last vector (for a real pair
    of a proportionally damped mode, the other eigenvalue) and ``_CONVERGED``
    (:data:`REFINE_TOL`, :data:`REFINE_FLOOR`, with ``scale`` the :math:`\\lambda_s` there),
    ``_FAILED`` (not within
    :data:`MAX_REFINE_STEPS`, or a non-finite step), or, for a ``real`` start (real
    arithmetic), ``_LEFT_REAL_AXIS`` with the functional's complex root of positive
    imaginary part when its roots are no longer real.
    """
    n = M.shape[0]
    for _ in range(MAX_REFINE_STEPS):
        _factor(lam, M, C, K, bw, Q, piv)
        for r in range(n):
            acc = 0j
            for c in range(max(0, r - bw), min(n, r + bw + 1)):
                acc += (2.0 * lam * M[r, c] + C[r, c]) * x[c]
            y[r] = acc
        _solve(Q, piv, bw, y)
        big = 0.0
        for r in range(n):
            big = max(big, abs(y[r].real) + abs(y[r].imag))
        if not big > 0 or not np.isfinite(big):
            return lam, lam, _FAILED
        for r in range(n):
            x[r] = y[r] / big
        a = b = c0 = 0j
        for r in range(n):
            for c in range(max(0, r - bw), min(n, r + bw + 1)):
                xx = x[r] * x[c]
                a += M[r, c] * xx
                b += C[r, c] * xx
                c0 += K[r, c] * xx
        if real and (b * b - 4.0 * a * c0).real < 0:
            r1, r2 = _roots(complex(a.real, 0.0), complex(b.real, 0.0), complex(c0.real, 0.0))
            return (r1 if r1.imag > 0 else r2), lam, _LEFT_REAL_AXIS
        r1, r2 = _roots(a, b, c0)
        if abs(r1 - lam) <= abs(r2 - lam):
            new, other = r1, r2
        else:
            new, other = r2, r1
        if real:
            new, other = complex(new.real, 0.0), complex(other.real, 0.0)
        step = abs(new - lam)
        lam = new
        if not np.isfinite(step):
            return lam, other, _FAILED
        if step <= REFINE_TOL * abs(lam) + REFINE_FLOOR * scale:
            return lam, other, _CONVERGED
    return lam, lam, _FAILED


@njit(cache=True)
def _apart(lam: np.ndarray, m: int, x: complex, scale: float) -> bool:
    """Whether ``x`` is more than :data:`MIN_GAP` (:math:`|x| + \\lambda_s`) from each of
    ``lam[:m]`` (squared moduli: ``hypot`` for every pair would cost a fifth of the rest)."""
    gap = MIN_GAP * (np.sqrt(x.real ** 2 + x.imag ** 2) + scale)
    for k in range(m):
        d = x - lam[k]
        if d.real ** 2 + d.imag ** 2 <= gap * gap:
            return False
    return True


@njit(cache=True)
def _missing_pair(b: int, C: np.ndarray, w2: np.ndarray, X0: np.ndarray, cm: np.ndarray,
                  lam: np.ndarray, bw: int) -> tuple[float, float]:
    """:math:`\\mathrm{Re}\\,\\lambda` and :math:`\\mathrm{Im}^2\\lambda` of the pair missing
    from design ``b``'s ``lam[b, :2n - 2]``, from the trace identities of :func:`_hidden_pair`
    (:math:`\\mathrm{Im}^2 \\le 0`: what is missing is not a complex pair)."""
    n = w2.shape[1]
    s1 = 0.0  # what is left of tr A
    s2 = 0.0  # what is left of tr A^2
    for k in range(n):
        s1 -= cm[b, k]
        s2 -= 2.0 * w2[b, k]
    for i in range(2 * n - 2):  # conjugate pairs and real eigenvalues: the sums are real
        s1 -= lam[b, i].real
        s2 -= (lam[b, i] * lam[b, i]).real
    CX = np.zeros((n, n))
    for r in range(n):
        for c in range(max(0, r - bw), min(n, r + bw + 1)):
            for q in range(n):
                CX[r, q] += C[b, r, c] * X0[b, c, q]
    for p in range(n):
        for q in range(n):
            acc = 0.0
            for r in range(n):
                acc += X0[b, r, p] * CX[r, q]
            s2 += acc * acc
    re = 0.5 * s1
    return re, re * re - 0.5 * s2


@njit(cache=True)
def _hidden_pair(b: int, j: int, M: np.ndarray, C: np.ndarray, K: np.ndarray, w2: np.ndarray,
                 X0: np.ndarray, cm: np.ndarray, lam: np.ndarray, bw: int, scale: float,
                 Q: np.ndarray, piv: np.ndarray, x: np.ndarray, y: np.ndarray) -> bool:
    """The one complex pair missing from design ``b``'s ``lam[b, :2n - 2]`` (mode ``j``'s
    start found an eigenvalue found before), from two trace identities of the state matrix
    :math:`\\mathbf A` (Eq. 2), refined by :func:`_refine` from mode ``j``'s shape; stored in
    ``lam[b, 2n - 2:]``. False if that fails: the design takes LAPACK's eigenvalues.

    With the mass-normalised undamped modes :math:`\\boldsymbol\\Phi` (``X0``,
    :math:`\\boldsymbol\\Phi^T\\mathbf M\\boldsymbol\\Phi = \\mathbf I`, so
    :math:`\\mathbf M^{-1} = \\boldsymbol\\Phi\\boldsymbol\\Phi^T`), the modal damping
    matrix :math:`\\mathbf C_m = \\boldsymbol\\Phi^T\\mathbf C\\boldsymbol\\Phi` and
    :math:`\\omega_k^2` (``w2``):

    .. math::

        \\sum_i \\lambda_i = \\mathrm{tr}\\,\\mathbf A = -\\mathrm{tr}(\\mathbf M^{-1}
        \\mathbf C) = -\\sum_k c_k, \\qquad
        \\sum_i \\lambda_i^2 = \\mathrm{tr}\\,\\mathbf A^2 = \\mathrm{tr}(\\mathbf M^{-1}
        \\mathbf C)^2 - 2\\,\\mathrm{tr}(\\mathbf M^{-1}\\mathbf K) = \\|\\mathbf C_m\\|_F^2
        - 2\\sum_k \\omega_k^2

    (:math:`\\mathbf A^2 = [[-\\mathbf M^{-1}\\mathbf K, -\\mathbf M^{-1}\\mathbf C],
    [\\ldots, (\\mathbf M^{-1}\\mathbf C)^2 - \\mathbf M^{-1}\\mathbf K]]`). What the
    2n - 2 found eigenvalues leave of the two sums is :math:`2\\,\\mathrm{Re}\\,\\lambda`
    and :math:`2(\\mathrm{Re}^2\\lambda - \\mathrm{Im}^2\\lambda)` of the missing pair.
    The sums cancel to about :math:`\\epsilon \\sum_i |\\lambda_i|^2`. In the 9 designs of
    100 of ``benchmarks/bench_kernels.py``'s chain of 16 where a pair is found twice (two
    close undamped modes coupled by the damping, both of whose starts converge to one of the
    pair), the start came within 4e-15 of the missing eigenvalue (relative; LAPACK's as the
    reference), and the refined pair within 3e-15. A pair found twice because it is repeated
    is found a third time here, and flagged.
    """
    n = w2.shape[1]
    m = 2 * n - 2
    re, im2 = _missing_pair(b, C, w2, X0, cm, lam, bw)
    if not im2 > 0:
        return False  # no complex pair missing (or rounding): LAPACK's
    for r in range(n):
        x[r] = X0[b, r, j]
    l1, _, code = _refine(complex(re, np.sqrt(im2)), x, M[b], C[b], K[b], bw, scale, False,
                          Q, piv, y)
    if (code != _CONVERGED or abs(l1.imag) <= REAL_TOL * (abs(l1) + scale)
            or not _apart(lam[b], m, l1, scale)
            or 2.0 * abs(l1.imag) <= MIN_GAP * (abs(l1) + scale)):
        return False
    if l1.imag < 0:
        l1 = np.conj(l1)
    lam[b, m] = l1
    lam[b, m + 1] = np.conj(l1)
    return True


@njit(cache=True, nogil=True)
def refined_eigenvalues(lo: int, hi: int, M: np.ndarray, C: np.ndarray, K: np.ndarray,
                        w2: np.ndarray, X0: np.ndarray, cm: np.ndarray, lam: np.ndarray,
                        good: np.ndarray) -> None:
    """For designs ``lo`` to ``hi - 1`` (a batch's ranges run on threads,
    :func:`tvaopt.solvers._threads.run_rows`): the 2n eigenvalues ``lam`` (B, 2n) of
    symmetric networks ``M, C, K`` (B, n, n), each
    refined by :func:`_refine` from a mode of the undamped problem, in LAPACK's layout
    (a complex pair as :math:`\\lambda, \\bar\\lambda` with :math:`\\mathrm{Im}\\,\\lambda >
    0` first, a real eigenvalue with imaginary part 0).

    Mode ``j`` (undamped :math:`\\omega_j^2` = ``w2[b, j]``, shape ``X0[b, :, j]``, modal
    damping :math:`c_j` = ``cm[b, j]``) starts from the roots of :math:`\\lambda^2 + c_j
    \\lambda + \\omega_j^2 = 0` (the damped mode if the damping were proportional) and gives
    two eigenvalues: a complex pair (refined once, the conjugate taken), or two real ones
    (each refined, the second from the other root of the first one's Rayleigh functional; a
    complex start that lands on the real axis, :data:`REAL_TOL`, is such a pair; a real start
    that leaves it continues as a complex pair). A complex pair found a second time (by a
    later start) leaves one pair missing, which :func:`_hidden_pair` recovers from the traces
    of the state matrix once the other modes are in. ``good[b]`` is False for a design with a
    rigid-body mode (:data:`RIGID_RATIO`) or a heavily damped one (:data:`ZETA_MAX`), where a
    start did not converge, where two eigenvalues came out within :data:`MIN_GAP` of each
    other in any other way (a repeated eigenvalue, or a second pair found twice), or where the
    recovery failed: those designs need LAPACK's eigenvalues.
    """
    _, n = w2.shape
    for b in range(lo, hi):
        Q = np.empty((n, n), np.complex128)
        piv = np.empty(n, np.int64)
        x = np.empty(n, np.complex128)
        y = np.empty(n, np.complex128)
        bw = bandwidth(M[b], C[b], K[b])
        scale = 0.0
        wmin, wmax = np.inf, 0.0
        heavy = False
        for j in range(n):  # the largest start's modulus
            cj = abs(cm[b, j])
            scale = max(scale, 0.5 * cj + np.sqrt(0.25 * cj * cj + max(w2[b, j], 0.0)))
            wmin, wmax = min(wmin, w2[b, j]), max(wmax, w2[b, j])
            heavy = heavy or cj > 2.0 * ZETA_MAX * np.sqrt(max(w2[b, j], 0.0))
        good[b] = (np.isfinite(scale) and scale > 0 and wmin > RIGID_RATIO * wmax
                   and not heavy)
        m = 0
        twice = -1  # the mode whose start found an eigenvalue found before (a hidden pair)
        for j in range(n):
            if not good[b]:
                break
            cj = cm[b, j]
            disc = cj * cj - 4.0 * max(w2[b, j], 0.0)
            if disc < 0:
                start = (-cj + 1j * np.sqrt(-disc)) / 2.0
                real = False
            else:
                start = complex((-cj + np.sqrt(disc)) / 2.0, 0.0)
                real = True
            for r in range(n):
                x[r] = X0[b, r, j]
            l1, other, code = _refine(start, x, M[b], C[b], K[b], bw, scale, real, Q, piv, y)
            if code == _LEFT_REAL_AXIS:  # an underdamped pair after all
                l1, other, code = _refine(l1, x, M[b], C[b], K[b], bw, scale, False, Q, piv,
                                          y)
                real = False
            if code != _CONVERGED:
                good[b] = False
                break
            if not real and abs(l1.imag) <= REAL_TOL * (abs(l1) + scale):
                l1 = complex(l1.real, 0.0)  # an overdamped pair: two real eigenvalues
                real = True
            if not real and twice < 0 and not _apart(lam[b], m, l1, scale):
                twice = j  # found before: the pair it hides is recovered once all are in
                continue
            if not _apart(lam[b], m, l1, scale) or (
                    not real and 2.0 * abs(l1.imag) <= MIN_GAP * (abs(l1) + scale)):
                good[b] = False  # found before (stop at once), or a pair nearly repeated
                break
            if not real:
                if l1.imag < 0:
                    l1 = np.conj(l1)
                lam[b, m] = l1
                lam[b, m + 1] = np.conj(l1)
                m += 2
                continue
            lam[b, m] = l1
            m += 1
            for r in range(n):
                x[r] = X0[b, r, j]
            l2, _, code = _refine(complex(other.real, 0.0), x, M[b], C[b], K[b], bw, scale,
                                  True, Q, piv, y)
            if code != _CONVERGED or not _apart(lam[b], m, l2, scale):
                good[b] = False
                break
            lam[b, m] = l2
            m += 1
        if good[b] and twice >= 0:
            good[b] = _hidden_pair(b, twice, M, C, K, w2, X0, cm, lam, bw, scale, Q, piv, x, y)
