"""Compiled kernel: continuous-time maximum and minimum of exponential sums over a window.

A signal :math:`f(t) = \\mathrm{Re}\\sum_p z_p e^{\\mu_p t}` (:class:`~tvaopt.solvers._expsum.
ExpSum`, offset aside) is first written with one term per exponent up to conjugation
(:math:`\\mathrm{Re}(z e^{\\bar\\mu t}) = \\mathrm{Re}(\\bar z e^{\\mu t})`, so a conjugate pair
is one term). Its derivatives are bounded on any interval :math:`[a, b]` by

.. math:: |f^{(k)}(t)| \\le M_k(a, b) = \\sum_p |z_p|\\,|\\mu_p|^k
          \\max(e^{\\mathrm{Re}\\,\\mu_p a}, e^{\\mathrm{Re}\\,\\mu_p b}).

**Search.** A uniform grid of step :math:`h` (at most ``1/sample_rate``, ``max_dt`` and 1/16
of the period :math:`2\\pi/|\\mu|` of the fastest term still alive after 1% of the window;
values from one direct ``exp`` per term every 64 points times the powers :math:`e^{\\mu j h}`,
j < 64) is covered by the overlapping segments :math:`[t_{i-1}, t_{i+1}]`. On each, the
parabola :math:`q` through the three grid values interpolates :math:`f` with error at most
:math:`|(t-t_{i-1})(t-t_i)(t-t_{i+1})| M_3/6 \\le h^3 M_3 / (9\\sqrt3)`, so

.. math:: \\max_{[t_{i-1}, t_{i+1}]} f \\le U_i = \\max q + \\frac{h^3}{9\\sqrt 3} M_3 ,

and an interval :math:`[t_i, t_{i+1}]`, lying in segments i and i+1, is bounded by
:math:`\\min(U_i, U_{i+1})`. (Since :math:`\\max q` exceeds the largest of its three values by
at most :math:`|g_{i+1} - g_{i-1}|/4 \\le h M_1/2`, a segment whose values all lie below
:math:`L - h^3 M_3/(9\\sqrt3) - h M_1/2` needs no parabola: one comparison a grid point.)
With :math:`L` the best value found so far (a value of :math:`f` at some time, initially the
grid maximum), every interval whose bound exceeds :math:`L` is searched, in decreasing order of
the bound, by branch and bound: a sub-interval is dropped when :math:`\\max(f(a), f(b)) +
(b-a)^2 M_2/8 \\le L` (linear interpolation error); it is solved when :math:`f` is proved
concave on it (:math:`f''(m) < 0` and :math:`|f''(m)| > M_3 (b-a)/2` at the midpoint
:math:`m`): its maximum is then at an end or at the one root of :math:`f'`, found by a
bracketed Newton iteration (bisection as safeguard); otherwise it is bisected. Intervals
shorter than :math:`10^{-13}(t_1-t_0)` are dropped (their excess over their ends is below
:math:`10^{-26} T^2 M_2/8`).

**Guarantee.** No interval that could hold a value above the returned one is left unsearched,
and none is dropped unless its bound says it cannot beat :math:`L` (by more than 1e-15
:math:`\\sum_p|z_p|`); the returned value is attained by :math:`f`. So, up to rounding (the
grid values carry about 64 ulp of :math:`\\sum_p|z_p|`), the result lies in
:math:`[\\max f - \\delta, \\max f]`, :math:`\\delta` the Newton tolerance (a last step below
1e-7 of its bracket, so the root is known to about 1e-14 of the bracket, where :math:`f' \\approx
0`) plus the bound of the shortest intervals. There is no cap on the number of candidate
peaks, and a peak is never lost to a coarse grid: the grid step only sets the cost.
"""

from __future__ import annotations

import numpy as np
from numba import njit

POINTS_PER_PERIOD = 16
ANCHOR = 64
"""Grid points between direct evaluations of the exponentials (the rotation recurrence's
rounding grows by about one ulp a step)."""
_PARABOLA = 1.0 / (9.0 * np.sqrt(3.0))
_MIN_WIDTH = 1e-13


@njit(cache=True)
def fold_terms(z: np.ndarray, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One term per exponent up to conjugation: ``z`` (K, P), ``mu`` (P,) -> (K, P'), (P',)."""
    K, P = z.shape
    mf = np.empty(P, np.complex128)
    zf = np.zeros((K, P), np.complex128)
    n = 0
    for p in range(P):
        m, conj = mu[p], False
        if m.imag < 0:
            m, conj = np.conj(m), True
        j = 0
        while j < n and mf[j] != m:
            j += 1
        if j == n:
            mf[n] = m
            n += 1
        for k in range(K):
            zf[k, j] += np.conj(z[k, p]) if conj else z[k, p]
    return zf[:, :n].copy(), mf[:n].copy()


@njit(cache=True)
def _coefs(zk: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """:math:`|z_p||\\mu_p|^k` for k = 0..3 (rows), and :math:`\\mathrm{Re}\\,\\mu_p` (row 4)."""
    c = np.empty((5, mu.size))
    for p in range(mu.size):
        r = abs(mu[p])
        c[0, p] = abs(zk[p])
        c[1, p] = c[0, p] * r
        c[2, p] = c[1, p] * r
        c[3, p] = c[2, p] * r
        c[4, p] = mu[p].real
    return c


@njit(cache=True)
def _bound(c: np.ndarray, order: int, a: float, b: float) -> float:
    """:math:`M_k(a, b)`: a bound of :math:`|f^{(k)}|` on :math:`[a, b]` (``c`` from
    :func:`_coefs`)."""
    acc = 0.0
    for p in range(c.shape[1]):
        r = c[4, p]
        acc += c[order, p] * np.exp(r * (b if r > 0 else a))
    return acc


@njit(cache=True)
def _derivs(zk: np.ndarray, mu: np.ndarray, t: float) -> tuple[float, float, float]:
    """:math:`f(t), f'(t), f''(t)`."""
    f0 = f1 = f2 = 0.0
    for p in range(mu.size):
        e = zk[p] * np.exp(mu[p] * t)
        f0 += e.real
        e = e * mu[p]
        f1 += e.real
        f2 += (e * mu[p]).real
    return f0, f1, f2


@njit(cache=True)
def _newton(zk: np.ndarray, mu: np.ndarray, sign: float, a: float, b: float, t: float,
            T: float) -> float:
    """Root of the decreasing :math:`f'` in ``[a, b]`` (it changes sign there), from ``t``;
    returns :math:`f` there (``sign`` * signal)."""
    for _ in range(60):
        _, f1, f2 = _derivs(zk, mu, t)
        f1, f2 = sign * f1, sign * f2
        if f1 > 0:
            a = t
        else:
            b = t
        step = -f1 / f2 if f2 < 0 else 0.0
        tn = t + step
        if not (a < tn < b):  # Newton left the bracket: bisect
            tn = 0.5 * (a + b)
        # quadratic convergence: after a step below 1e-7 of the bracket the error in t is
        # ~1e-14 of it, far below what changes f (f' ~ 0 there)
        if abs(tn - t) <= 1e-7 * (b - a) or b - a <= 1e-15 * T:
            t = tn
            break
        t = tn
    return sign * _derivs(zk, mu, t)[0]


_STACK = 256


@njit(cache=True)
def _refine(zk, mu, cf, sign, a, b, fa, fb, best, tol, T, st):
    """Branch and bound on ``[a, b]``: the largest value of ``sign * f`` there, or ``best``
    (``cf``: :func:`_coefs`; ``st``: scratch stack (_STACK, 4))."""
    st[0, 0], st[0, 1], st[0, 2], st[0, 3] = a, b, fa, fb
    n = 1
    while n > 0:
        n -= 1
        a, b, fa, fb = st[n, 0], st[n, 1], st[n, 2], st[n, 3]
        w = b - a
        if max(fa, fb) + w * w * 0.125 * _bound(cf, 2, a, b) <= best + tol:
            continue
        if w <= _MIN_WIDTH * T:
            continue
        m = 0.5 * (a + b)
        fm, d1m, d2m = _derivs(zk, mu, m)
        fm, d1m, d2m = sign * fm, sign * d1m, sign * d2m
        best = max(best, fm)
        if d2m < 0 and -d2m > 0.5 * w * _bound(cf, 3, a, b):  # concave on [a, b]
            # f' decreases: its root is on the side where f'(m) points
            lo, hi = (m, b) if d1m > 0 else (a, m)
            d1 = sign * _derivs(zk, mu, hi if d1m > 0 else lo)[1]
            if (d1m > 0 and d1 < 0) or (d1m <= 0 and d1 > 0):
                best = max(best, _newton(zk, mu, sign, lo, hi, m, T))
            continue  # otherwise the maximum is at an end, already counted
        if n + 2 > _STACK:  # cannot happen: depth <= log2(h / (1e-13 T)) < 64
            raise RuntimeError("extrema: branch-and-bound stack overflow")
        st[n, 0], st[n, 1], st[n, 2], st[n, 3] = a, m, fa, fm
        st[n + 1, 0], st[n + 1, 1], st[n + 1, 2], st[n + 1, 3] = m, b, fm, fb
        n += 2
    return best


@njit(cache=True)
def _grid(zf, mu, t0, h, N, g, gmax, gmin):
    """Values on the grid ``t0 + i h``: per block of ANCHOR points, one direct ``exp`` per term
    at the block's start times the powers :math:`e^{\\mu j h}`, j < ANCHOR (computed once per
    row by the rotation :math:`e^{\\mu (j+1) h} = e^{\\mu j h} e^{\\mu h}`)."""
    K, P = zf.shape
    pr, pi = np.empty((P, ANCHOR)), np.empty((P, ANCHOR))
    for p in range(P):
        rho = np.exp(mu[p] * h)
        w = 1.0 + 0j
        for j in range(ANCHOR):
            pr[p, j], pi[p, j] = w.real, w.imag
            w *= rho
    gmax[:] = -np.inf
    gmin[:] = np.inf
    for start in range(0, N, ANCHOR):
        n = min(ANCHOR, N - start)
        for k in range(K):
            out = g[k, start:start + n]
            out[:] = 0.0
            for p in range(P):
                c = zf[k, p] * np.exp(mu[p] * (t0 + start * h))
                cr, ci = c.real, c.imag
                for j in range(n):
                    out[j] += cr * pr[p, j] - ci * pi[p, j]
            hi, lo = gmax[k], gmin[k]
            for j in range(n):
                hi = max(hi, out[j])
                lo = min(lo, out[j])
            gmax[k], gmin[k] = hi, lo


@njit(cache=True)
def _search(zk, mu, sign, gk, best, t0, h, N, T, near):
    """Maximum of ``sign * f`` given its grid values ``gk`` (N,) and their largest ``best``
    (``near``: scratch (N,) of ints)."""
    cf = _coefs(zk, mu)
    tol = 1e-15 * np.sum(cf[0])
    # U[i]: bound on segment [t_{i-1}, t_{i+1}] (-inf: cannot reach best). The parabola's
    # vertex exceeds the largest of its three values by at most |g2 - g0| / 4 <= h M_1 / 2, so
    # a segment whose values all lie below best - slack - h M_1 / 2 (the window's largest)
    # cannot reach best: one comparison a point leaves the few points worth a look
    h3 = _PARABOLA * h ** 3
    wide = h3 * _bound(cf, 3, t0, t0 + T) + 0.5 * h * _bound(cf, 1, t0, t0 + T)
    thr = best + tol - wide
    nn = 0
    if sign > 0:
        for i in range(N):
            if gk[i] >= thr:
                near[nn] = i
                nn += 1
    else:
        for i in range(N):
            if -gk[i] >= thr:
                near[nn] = i
                nn += 1
    U = np.full(N + 1, -np.inf)
    slack = np.full((N + ANCHOR - 1) // ANCHOR, -1.0)
    for jj in range(nn):
        j = near[jj]
        for i in range(max(j - 1, 1), min(j + 2, N - 1)):
            if U[i] != -np.inf:
                continue
            blk = i // ANCHOR
            if slack[blk] < 0:
                slack[blk] = h3 * _bound(cf, 3, t0 + max(blk * ANCHOR - 1, 0) * h,
                                         t0 + min(blk * ANCHOR + ANCHOR + 1, N - 1) * h)
            g0, g1, g2 = sign * gk[i - 1], sign * gk[i], sign * gk[i + 1]
            top = max(max(g0, g1), g2)
            c2 = g0 - 2.0 * g1 + g2
            if c2 < 0:
                x = -(g2 - g0) / (2.0 * c2)  # vertex, in units of h from t_i
                if -1.0 < x < 1.0:
                    top = max(top, g1 - (g2 - g0) ** 2 / (8.0 * c2))
            U[i] = top + slack[blk]
    # interval [t_i, t_{i+1}] lies in segments i and i + 1: its bound is the smaller; only
    # intervals with a segment holding a point near best (i in j-2..j+1) can have both.
    # Capacity: at most 3 nn segments have a bound (j-1..j+1 of each near point); a candidate
    # interval needs both its segments bounded (one, at either end of the window), so there
    # are at most 3 nn + 1 <= 4 nn of them, listed in increasing order without repeats
    cand = np.empty(4 * nn, np.int64)
    V = np.empty(4 * nn)
    nc = 0
    for jj in range(nn):
        j = near[jj]
        for i in range(max(j - 2, 0), min(j + 2, N - 2) + 1):
            if nc > 0 and cand[nc - 1] >= i:
                continue
            v = np.inf
            if i >= 1:
                v = min(v, U[i])
            if i + 1 <= N - 2:
                v = min(v, U[i + 1])
            if v > best + tol:
                cand[nc] = i
                V[nc] = v
                nc += 1
    if nc == 0:
        return best
    cand, V = cand[:nc], V[:nc]
    order = np.argsort(-V)
    st = np.empty((_STACK, 4))
    for j in range(nc):
        i = cand[order[j]]
        if V[order[j]] <= best + tol:
            break
        best = _refine(zk, mu, cf, sign, t0 + i * h, t0 + (i + 1) * h, sign * gk[i],
                       sign * gk[i + 1], best, tol, T, st)
    return best


@njit(cache=True)
def _step(mu, T, dt_max):
    rate = 0.0
    for p in range(mu.size):
        if mu[p].real * T * 0.01 > -50.0:  # still alive after 1% of the window
            rate = max(rate, abs(mu[p]))
    h = dt_max
    if rate > 0:
        h = min(h, 2.0 * np.pi / (POINTS_PER_PERIOD * rate))
    return h


@njit(cache=True, nogil=True)
def extrema_rows(lo, hi, offset, z, mu, active, t0, t1, dt_max, vmax, vmin):
    """Max and min over ``[t0, t1]`` of ``offset + Re(z @ exp(mu t))`` per output, for rows
    ``lo`` to ``hi - 1``.

    ``offset`` (R, K); ``z`` (R, K, P); ``mu`` (R, P), shared by the row's K outputs;
    ``active`` (R,) (inactive rows give NaN); writes ``vmax, vmin`` (R, K). A batch's row
    ranges run on threads (:func:`tvaopt.solvers._threads.run_rows`).
    """
    K = z.shape[1]
    for r in range(lo, hi):
        if active[r]:
            _row_extrema(offset[r], z[r], mu[r], t0, t1, dt_max, vmax[r], vmin[r])
        else:
            for k in range(K):
                vmax[r, k] = np.nan
                vmin[r, k] = np.nan


@njit(cache=True)
def _row_extrema(offset, z, mu, t0, t1, dt_max, vmax, vmin):
    """One row of :func:`extrema_rows`: ``offset`` (K,), ``z`` (K, P), ``mu`` (P,); writes
    ``vmax, vmin`` (K,)."""
    K = z.shape[0]
    T = t1 - t0
    zf, mf = fold_terms(z, mu)
    N = max(3, int(np.ceil(T / _step(mf, T, dt_max))) + 1)
    h = T / (N - 1)
    g = np.empty((K, N))
    gmax, gmin = np.empty(K), np.empty(K)
    _grid(zf, mf, t0, h, N, g, gmax, gmin)
    near = np.empty(N, np.int64)
    for k in range(K):
        vmax[k] = offset[k] + _search(zf[k], mf, 1.0, g[k], gmax[k], t0, h, N, T, near)
        vmin[k] = offset[k] - _search(zf[k], mf, -1.0, g[k], -gmin[k], t0, h, N, T, near)
