"""Compiled kernel: exact window mean and standard deviation of the transient response.

Every output of the linear drivetrain started at static equilibrium is (see
:mod:`tvaopt.solvers.exact`)

.. math:: s(t) - s_{st} = \\sum_p c_p e^{\\mu_p t}, \\qquad
          \\mu \\in \\{\\pm i\\Omega_h\\} \\cup \\{\\lambda_j\\},

with forcing terms :math:`c = Y_h/2, \\bar Y_h/2` (:math:`Y_h` the output's complex amplitude at
:math:`\\Omega_h`) and modal terms :math:`c_j = (\\mathbf c^T\\mathbf v_j) a_j`,
:math:`\\mathbf a = \\mathbf V^{-1}\\mathbf z_h(0)`. The sum is real (its terms come in conjugate
pairs). Over the window :math:`[t_0, t_0+T]`, with :math:`c'_p = c_p e^{\\mu_p t_0}`,

.. math::

    \\bar s = \\frac1T\\int s = \\sum_p c'_p\\,\\varphi_1(\\mu_p T), \\qquad
    \\overline{s^2} = \\sum_{p,q} c'_p c'_q\\,\\varphi_1((\\mu_p+\\mu_q)T), \\qquad
    \\sigma^2 = \\overline{s^2} - \\bar s^2,

:math:`\\varphi_1(x) = (e^x-1)/x`. The pair weights factor through
:math:`e^{(\\mu_p+\\mu_q)T} = e^{\\mu_p T} e^{\\mu_q T}`, so one ``exp`` per term gives all
:math:`P^2` weights, and they split by what they depend on: eigenvalue-eigenvalue pairs on the
design only (computed once per design, shared by its speeds), forcing-forcing pairs on the
speed only (once per speed when the rows share their speeds), cross pairs on both. Near
:math:`x = 0` the quotient :math:`(e^pe^q - 1)/x` would cancel, so for :math:`|x| <` 1/4
:math:`\\varphi_1` is its Taylor series :math:`\\sum_k x^k/(k+1)!` (14 terms, truncation below
1e-20); outside, the rounding error of the product is at most a few ulp of
:math:`|e^x| \\le 1`, i.e. below 8 ulp relative to :math:`|e^x - 1| \\ge` 0.22.

The terms come in conjugate pairs (:math:`\\pm i\\Omega_h`; :math:`\\lambda_j,
\\bar\\lambda_j`), and so do their weights: :math:`\\varphi_1(\\bar x) =
\\overline{\\varphi_1(x)}`, so each weight of a pair with a conjugate partner is taken as
the conjugate of the partner's (half the eigen-eigen and the cross weights), and a
conjugate mode's coefficient as the conjugate of its partner's (the start is real).

The forcing amplitudes solve :math:`(\\mathbf K - \\Omega^2\\mathbf M + i\\Omega\\mathbf C)
\\mathbf X = \\mathbf F` per design and speed (banded Gaussian elimination with partial
pivoting: a chain's matrices are tridiagonal), as
:func:`tvaopt.solvers._forcing.harmonic_response` does in NumPy;
:meth:`tvaopt.solvers._expsum.ExpSum.window_moments` is the NumPy form of the statistics
(kept as the tests' oracle).

Error estimate (returned per output): the quadratic form sums terms of size up to
:math:`|c_p||c_q|` (:math:`|\\varphi_1| \\le 1` for :math:`\\mathrm{Re}\\,x \\le 0`), and the
modal coefficient of mode j carries a relative error of about :math:`\\epsilon\\kappa_j`,
:math:`\\kappa_j` the mode's condition in the coordinates :math:`[\\mathbf x;
\\dot{\\mathbf x}/\\max|\\lambda|]` (:func:`tvaopt.solvers.exact.mode_condition`; the
caller adds the inverse's residual :math:`\\|\\mathbf V^{-1}\\mathbf V\\mathbf u -
\\mathbf u\\|/\\epsilon`, :func:`tvaopt.solvers.exact.inverse_residual`, or its square
where the modal start is refined, :data:`tvaopt.solvers.exact.REFINE_RESIDUAL`), so the
kernel returns, for the relative error of :math:`\\sigma^2`,

.. math:: \\epsilon \\sum_p |c_p| \\Big(\\sum_p |c_p| + \\sum_j \\kappa_j |c_j|\\Big)
          \\Big/ \\sigma^2 .

Eigenvalues spread over many decades enter through :math:`\\kappa_j`: in those coordinates the
slow modes' rate parts shrink by the spread and their columns approach each other; a mode the
outputs do not see (a rigid-body rotation under a torque signal) does not count. Against a
50-digit evaluation of the same closed form (mpmath): the DMF design of issue 15 (error 1.6e-6)
gets 2.3e-6; its DMF+TMD design fails earlier, its basis being singular in these coordinates
(:data:`tvaopt.solvers.exact.MAX_EIGVEC_CONDITION`). Simpler estimates fared worse:
:math:`\\epsilon\\max_j\\kappa_j(\\sum|c_p|)^2/\\sigma^2` flags the nominal truck driveline
(rigid-body pair at 0 and -4e-3 1/s), and a term :math:`\\epsilon\\kappa\\max|\\lambda|T` for
the eigenvalues' own error flagged 97 of 600 designs drawn within 100x the bounds of Tables 1
and 3, 30 of which were checked: errors below 1.2e-12.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from tvaopt.solvers._qep import bandwidth

SERIES_RADIUS = 0.25
"""Below this :math:`|x|`, :math:`\\varphi_1(x)` is summed as its Taylor series."""
_INV_FACT = np.array([1.0 / np.prod(np.arange(1.0, k + 2.0)) for k in range(14)])
EPS = float(np.finfo(float).eps)


@njit(cache=True)
def _phi1_series(x: complex) -> complex:
    """:math:`\\varphi_1(x) = \\sum_k x^k/(k+1)!`, 14 terms (for :math:`|x| <`
    :data:`SERIES_RADIUS`)."""
    acc = complex(_INV_FACT[13])
    for k in range(12, -1, -1):
        acc = acc * x + _INV_FACT[k]
    return acc


@njit(cache=True)
def phi1_of(x: complex, ex: complex) -> complex:
    """:math:`\\varphi_1(x) = (e^x - 1)/x` given ``ex`` = :math:`e^x` (series near 0)."""
    if x.real * x.real + x.imag * x.imag < SERIES_RADIUS * SERIES_RADIUS:
        return _phi1_series(x)
    return (ex - 1.0) / x


FAST_MODULUS_RANGE = (1e-140, 1e140)
"""Sums of term moduli inside this range are taken from :math:`\\sqrt{x^2 + y^2}` terms
(:func:`term_sizes`); outside it they are summed again with ``abs``."""


@njit(cache=True)
def _moduli_sums(c: np.ndarray, kappa: np.ndarray, first: int, fast: bool
                 ) -> tuple[float, float]:
    """The two sums of :func:`term_sizes`, each modulus as :math:`\\sqrt{x^2 + y^2}`
    (``fast``) or by ``abs``."""
    size = 0.0
    modal = 0.0
    for p in range(c.size):
        r = np.sqrt(c[p].real * c[p].real + c[p].imag * c[p].imag) if fast else abs(c[p])
        size += r
        if p >= first:
            modal += kappa[p - first] * r
    return size, modal


@njit(cache=True)
def term_sizes(c: np.ndarray, kappa: np.ndarray, first: int) -> tuple[float, float]:
    """:math:`\\sum_p |c_p|` and :math:`\\sum_j \\kappa_j |c_{first+j}|`, the two sums of the
    error estimate.

    Numba's ``abs`` of a complex number is ``hypot``, which guards every call against
    overflow and underflow of the squares: it was about 30% of the moments kernel's time for
    ``dmf`` (0.82 against 0.58 us a design-speed on one thread, ``benchmarks/bench_kernels.py``'s
    batch). So each modulus is :math:`\\sqrt{x^2 + y^2}` (within an ulp or two of ``hypot``),
    and only a sum outside :data:`FAST_MODULUS_RANGE` is summed again with ``abs``: a sum
    below 1e140 has no term whose squares overflowed (an overflowed term is infinite), and
    one above 1e-140 does not notice terms below 1e-154, whose squares may underflow."""
    size, modal = _moduli_sums(c, kappa, first, True)
    if FAST_MODULUS_RANGE[0] < size < FAST_MODULUS_RANGE[1]:
        return size, modal
    return _moduli_sums(c, kappa, first, False)


@njit(cache=True)
def _solve(Z: np.ndarray, F: np.ndarray, X: np.ndarray, bw: int) -> None:
    """``X = Z^{-1} F`` by Gaussian elimination with partial pivoting (``Z``, ``F`` overwritten)
    for ``Z`` of bandwidth ``bw`` (:func:`tvaopt.solvers._qep.bandwidth`; ``n - 1``: dense).

    As LINPACK's ``gbfa``/``gbsl``: a row swap moves the entries right of the pivot column,
    so U has upper bandwidth 2 ``bw``; entries of ``Z`` farther than 2 ``bw`` from the
    diagonal are never read. A zero pivot (an undamped resonance) gives non-finite ``X``,
    flagged by the caller.
    """
    n = Z.shape[0]
    for col in range(n):  # pivot: the largest |re| + |im|, as LAPACK's izamax
        last, right = min(n - 1, col + bw), min(n - 1, col + 2 * bw)
        piv, best = col, abs(Z[col, col].real) + abs(Z[col, col].imag)
        for r in range(col + 1, last + 1):
            size = abs(Z[r, col].real) + abs(Z[r, col].imag)
            if size > best:
                piv, best = r, size
        if piv != col:
            for c in range(col, right + 1):
                Z[col, c], Z[piv, c] = Z[piv, c], Z[col, c]
            F[col], F[piv] = F[piv], F[col]
        d = Z[col, col]
        for r in range(col + 1, last + 1):
            if Z[r, col] != 0:
                f = Z[r, col] / d
                for c in range(col + 1, right + 1):
                    Z[r, c] -= f * Z[col, c]
                F[r] -= f * F[col]
    for r in range(n - 1, -1, -1):
        acc = F[r]
        for c in range(r + 1, min(n - 1, r + 2 * bw) + 1):
            acc -= Z[r, c] * X[c]
        X[r] = acc / Z[r, r]


@njit(cache=True)
def conjugate_partners(lam: np.ndarray, part: np.ndarray) -> None:
    """``part[i]`` = the index of :math:`\\bar\\lambda_i` among ``lam`` (``i`` for a real
    eigenvalue), or -1 for all if some eigenvalue has no exact conjugate (then nothing is
    taken from a partner)."""
    m = lam.size
    for i in range(m):
        if lam[i].imag == 0:
            part[i] = i
            continue
        part[i] = -1
        for j in range(m):
            if j != i and lam[j] == np.conj(lam[i]):
                part[i] = j
                break
        if part[i] < 0:
            for k in range(m):
                part[k] = -1
            return


@njit(cache=True)
def pair_weight(mp: complex, mq: complex, ep: complex, eq: complex, T: float,
                scale: float = -1.0) -> complex:
    """:math:`\\varphi_1((\\mu_p+\\mu_q)T)` given ``ep, eq`` = :math:`e^{\\mu_p T}, e^{\\mu_q T}`.

    The product ``ep * eq`` carries the phase rounding of both factors,
    :math:`\\epsilon(|\\mu_p|+|\\mu_q|)T`; where the exponents nearly cancel (a lightly damped
    mode with its conjugate, a forcing close to a resonance) that is large against
    :math:`|x|`, so there :math:`e^x` is taken directly from the sum.
    """
    x = (mp + mq) * T
    x2 = x.real * x.real + x.imag * x.imag  # |x|^2: the branches without a square root
    if x2 < SERIES_RADIUS * SERIES_RADIUS:
        return _phi1_series(x)
    if scale < 0:
        scale = abs(mp) + abs(mq)
    if x2 < (0.5 * scale * T) ** 2:
        return (np.exp(x) - 1.0) / x
    return (ep * eq - 1.0) / x


@njit(cache=True)
def _forcing_weights(w: float, ratios: np.ndarray, t0: float, T: float, mu: np.ndarray,
                     ef: np.ndarray, rot0: np.ndarray, phf: np.ndarray, wff: np.ndarray
                     ) -> None:
    """Exponents, :math:`e^{\\mu T}`, :math:`e^{\\mu t_0}`, mean weights and forcing-forcing
    pair weights of the 2H forcing terms at engine speed ``w`` [rad/s]."""
    H = ratios.size
    for h in range(H):
        om = ratios[h] * w
        mu[h] = 1j * om
        mu[H + h] = -1j * om
    for p in range(2 * H):
        ef[p] = np.exp(mu[p] * T)
        rot0[p] = np.exp(mu[p] * t0)
        phf[p] = phi1_of(mu[p] * T, ef[p])
    for p in range(2 * H):
        for q in range(2 * H):
            wff[p, q] = pair_weight(mu[p], mu[q], ef[p], ef[q], T)


@njit(cache=True)
def _modal_start(vr, vi, part, z0, a):
    """``a = Vinv z0`` (``Vinv = vr + i vi``) for a real ``z0``: a conjugate mode's entry
    (``part``, see :func:`conjugate_partners`) is the conjugate of its partner's."""
    m = z0.size
    for i in range(m):
        if 0 <= part[i] < i:
            a[i] = np.conj(a[part[i]])
            continue
        ar = ai = 0.0
        for j in range(m):
            ar += vr[i, j] * z0[j]
            ai += vi[i, j] * z0[j]
        a[i] = ar + 1j * ai


@njit(cache=True, nogil=True)
def transient_moments(lo, hi, M, C, Kst, eng, dk, dc, ox, ov, odk, odc, oe, omega, ratios,
                      a_eng, a_drv, lam, V, Vinv, cz, kappa, refine, valid, t0, T, mean, std,
                      err, finite):
    """Window mean (oscillating part) and std of K outputs for designs ``lo`` to ``hi - 1``
    of a batch of B designs x S speeds (its ranges run on threads,
    :func:`tvaopt.solvers._threads.run_rows`).

    Shapes: ``M, C, Kst`` (B, n, n); ``eng`` (n,); ``dk, dc`` (B, n); ``ox, ov`` (B, K, n);
    ``odk, odc, oe`` (B, K); ``omega`` (1 or B, S) [rad/s]; ``ratios, a_eng, a_drv`` (H,)
    (harmonic ratio, complex engine and drive amplitudes); ``lam`` (B, 2n), ``V, Vinv``
    (B, 2n, 2n), ``cz`` (B, K, 2n) = output rows times ``V``; ``kappa`` (B, 2n) condition
    of each mode; ``refine`` (B,): designs whose modal start gets one step of iterative
    refinement (an inverse ``Vinv`` that is off, see :func:`tvaopt.solvers.exact.moments`);
    ``valid`` (B,). Writes ``mean, std, err`` (B, S, K) and ``finite``
    (B, S): False where the forcing or the start is not finite (an undamped resonance).
    """
    S, K, F2 = omega.shape[1], ox.shape[1], 2 * ratios.size
    Wb = omega.shape[0]
    # forcing terms, once per speed and call (and per row only when rows have their own
    # speeds)
    muf = np.empty((Wb, S, F2), np.complex128)
    eff = np.empty((Wb, S, F2), np.complex128)
    rotf = np.empty((Wb, S, F2), np.complex128)
    phff = np.empty((Wb, S, F2), np.complex128)
    wff = np.empty((Wb, S, F2, F2), np.complex128)
    for bw in range(Wb):
        for s in range(S):
            _forcing_weights(omega[bw, s], ratios, t0, T, muf[bw, s], eff[bw, s], rotf[bw, s],
                             phff[bw, s], wff[bw, s])
    for b in range(lo, hi):  # scratch arrays are per design
        if valid[b]:
            _design_moments(b, M, C, Kst, eng, dk, dc, ox, ov, odk, odc, oe, omega,
                            ratios, a_eng, a_drv, lam, V, Vinv, cz, kappa, refine, t0, T, muf,
                            eff, rotf, phff, wff, mean, std, err, finite)
        else:
            for s in range(S):
                finite[b, s] = False
                for k in range(K):
                    mean[b, s, k] = np.nan
                    std[b, s, k] = np.nan
                    err[b, s, k] = np.nan


@njit(cache=True)
def _design_moments(b, M, C, Kst, eng, dk, dc, ox, ov, odk, odc, oe, omega, ratios, a_eng,
                    a_drv, lam, V, Vinv, cz, kappa, refine, t0, T, muf, eff, rotf, phff, wff,
                    mean, std, err, finite):
    """Rows of design ``b`` of :func:`transient_moments` (``muf`` ... ``wff``: the forcing
    terms of each speed, see :func:`_forcing_weights`)."""
    n = M.shape[1]
    m, S, H, K = 2 * n, omega.shape[1], ratios.size, ox.shape[1]
    P, F2 = 2 * H + 2 * n, 2 * H
    shared = omega.shape[0] == 1
    W = np.empty((P, P), np.complex128)  # symmetric: only its upper triangle is read
    ph = np.empty(P, np.complex128)
    el = np.empty(m, np.complex128)
    rl = np.empty(m, np.complex128)
    al = np.empty(m)
    vr, vi = np.empty((m, m)), np.empty((m, m))
    Z = np.empty((n, n), np.complex128)
    Fv = np.empty(n, np.complex128)
    X = np.empty(n, np.complex128)
    Y = np.empty((K, H), np.complex128)
    z0 = np.empty(m)
    res = np.empty(m)
    a = np.empty(m, np.complex128)
    da = np.empty(m, np.complex128)
    c = np.empty(P, np.complex128)
    part = np.empty(m, np.int64)
    conjugate_partners(lam[b], part)
    bd = bandwidth(M[b], C[b], Kst[b])
    for i in range(m):
        el[i] = np.exp(lam[b, i] * T)
        rl[i] = np.exp(lam[b, i] * t0)
        ph[F2 + i] = phi1_of(lam[b, i] * T, el[i])
        al[i] = abs(lam[b, i])
        for j in range(m):
            vr[i, j], vi[i, j] = Vinv[b, i, j].real, Vinv[b, i, j].imag
    for i in range(m):  # eigen-eigen pairs: once per design
        for j in range(i, m):
            pi, pj = min(part[i], part[j]), max(part[i], part[j])
            if pi >= 0 and (pi < i or (pi == i and pj < j)):  # the conjugate pair's, done
                W[F2 + i, F2 + j] = np.conj(W[F2 + pi, F2 + pj])
            else:
                W[F2 + i, F2 + j] = pair_weight(lam[b, i], lam[b, j], el[i], el[j], T)
    for s in range(S):
        bw = 0 if shared else b
        w = omega[bw, s]
        for p in range(F2):
            ph[p] = phff[bw, s, p]
            for q in range(F2):
                W[p, q] = wff[bw, s, p, q]
            for i in range(m):  # cross pairs: per design and speed
                if p >= H and part[i] >= 0:  # -i Omega_h: the conjugate of +i Omega_h's
                    W[p, F2 + i] = np.conj(W[p - H, F2 + part[i]])
                else:
                    W[p, F2 + i] = pair_weight(muf[bw, s, p], lam[b, i], eff[bw, s, p], el[i],
                                               T, abs(muf[bw, s, p].imag) + al[i])
        for i in range(m):
            z0[i] = 0.0
        for h in range(H):
            om = ratios[h] * w
            for r in range(n):  # (entries beyond 2 bw of the diagonal are never read)
                for q in range(max(0, r - 2 * bd), min(n, r + 2 * bd + 1)):
                    Z[r, q] = Kst[b, r, q] - om * om * M[b, r, q] + 1j * om * C[b, r, q]
                Fv[r] = a_eng[h] * eng[r] + a_drv[h] * (dk[b, r] + 1j * om * dc[b, r])
            _solve(Z, Fv, X, bd)
            for r in range(n):
                z0[r] -= X[r].real
                z0[n + r] += om * X[r].imag  # -Re(i om X)
            for k in range(K):
                y = a_drv[h] * (odk[b, k] + 1j * om * odc[b, k]) + a_eng[h] * oe[b, k]
                for r in range(n):
                    y += (ox[b, k, r] + 1j * om * ov[b, k, r]) * X[r]
                Y[k, h] = y
        ok = True
        for i in range(m):
            ok = ok and np.isfinite(z0[i])
        finite[b, s] = ok
        _modal_start(vr, vi, part, z0, a)
        if refine[b]:  # one step of iterative refinement: a += Vinv (z0 - V a)
            for r in range(m):
                acc = z0[r]
                for j in range(m):
                    acc -= (V[b, r, j] * a[j]).real
                res[r] = acc
            _modal_start(vr, vi, part, res, da)
            for i in range(m):
                a[i] += da[i]
        for i in range(m):
            a[i] *= rl[i]
        for k in range(K):
            for h in range(H):
                c[h] = 0.5 * Y[k, h] * rotf[bw, s, h]
                c[H + h] = 0.5 * np.conj(Y[k, h]) * rotf[bw, s, H + h]
            for i in range(m):
                c[F2 + i] = cz[b, k, i] * a[i]
            mu1 = 0j
            msq = 0j
            size, modal = term_sizes(c, kappa[b], F2)
            for p in range(P):
                mu1 += c[p] * ph[p]
                acc = 0.5 * c[p] * W[p, p]
                for q in range(p + 1, P):
                    acc += c[q] * W[p, q]
                msq += c[p] * acc
            avg = mu1.real
            var = 2.0 * msq.real - avg * avg
            # var >= 0 mathematically; rounding can give -1e-16 * msq
            var = max(var, 0.0)
            mean[b, s, k] = avg
            std[b, s, k] = np.sqrt(var)
            if var > 0:
                err[b, s, k] = EPS * size * (size + modal) / var
            else:
                err[b, s, k] = 0.0 if size == 0 else np.inf
