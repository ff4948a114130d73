"""Dormand-Prince 5(4) with scipy's step-size control and dense output, compiled with numba.

The pair, its error estimator, the free interpolant of order 4 and the step-size rule are
those of :class:`scipy.integrate.RK45` (Dormand and Prince, J. Comput. Appl. Math. 6(1),
1980, 19-26; Hairer, Norsett and Wanner, Solving ODEs I, Sec. II.4-5): error norm the RMS
of :math:`\\mathrm{err}_i / (a_{tol} + r_{tol}\\max(|y_i|, |y_{new,i}|))`, a step accepted
when it is below 1 and the next one scaled by :math:`\\min(10, 0.9\\,\\mathrm{err}^{-1/5})`
(not above 1 right after a rejection), a rejected one shrunk by
:math:`\\max(0.2, 0.9\\,\\mathrm{err}^{-1/5})`; the first step by scipy's
``select_initial_step``. A step shorter than ten times the spacing of floating-point numbers
at :math:`t` is a step-size collapse (status :data:`TOO_SMALL_STEP`), as in scipy.

The right-hand side is that of :mod:`tvaopt.solvers._compiled_rhs`, extended by the
quadrature states :math:`\\int (y_k - y_k(0))\\,dt` and :math:`\\int (y_k - y_k(0))^2\\,dt`
of every requested signal (mean and standard deviation over the window in continuous time,
to the integrator's tolerance).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tvaopt.solvers._compiled_rhs import NI, NPD, NST, rhs, rhs_inline

OK, STATIC_FAILED, TOO_SMALL_STEP, NOT_FINITE, TOO_MANY_STEPS = 0, 1, 2, 3, 4
"""Status codes of an integration."""

C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
A7 = np.zeros((7, 6))
A7[:6, :5] = A
A7[6] = B
"""The stages as one table: the seventh (first same as last) is the new state, weights
:data:`B`."""
E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
     87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])
"""Dense output: :math:`y(t + \\vartheta h) = y + h\\sum_m Q_m\\vartheta^{m+1}`,
:math:`Q = K^T P`."""
SAFETY, MIN_FACTOR, MAX_FACTOR, EXPONENT = 0.9, 0.2, 10.0, -1.0 / 5.0
ELEMENT_TOLERANCE = 1e-2
"""Element states (a friction slider's position) are held to tolerances this much tighter
than the other states: a slider's position is a memory whose errors never decay, and the
element's stick stiffness turns an error of the stick twist's size into the whole friction
torque. Measured on ``dmf_arc_spring`` at 1900 rpm, rtol 1e-9: error of std(Tg) 1.6e-6
without, 2.8e-8 with (``benchmarks/compiled_accuracy.py`` for the figures at the
defaults)."""


def _make_f(rhs_, inline: str):
    def f(t, z, dz, d0, omega, iv, fv, sc, w, y0, sig, nsys, nq):
        """Right-hand side into ``dz[d0:]``, with the quadrature states of ``nq`` signals
        (their values at the start ``y0``); the arguments after ``d0`` are those of
        :func:`~tvaopt.solvers._compiled_rhs.rhs`. Raises ``IndexError`` where ``dz`` has no
        room from ``d0`` for the ``nsys`` states and the ``2 nq`` quadrature states (numba
        does not check bounds: a write past the end would corrupt memory silently)."""
        if d0 + nsys + 2 * nq > dz.size:
            raise IndexError("the state derivative has no room for the quadrature states")
        rhs_(t, z, omega, iv, fv, sc, w, dz, d0, sig)
        for k in range(nq):
            d = sig[k] - y0[k]
            dz[d0 + nsys + k] = d
            dz[d0 + nsys + nq + k] = d * d

    return njit(cache=False, inline=inline, error_model="numpy", _nrt=False)(f)


f = _make_f(rhs, "never")
f_inline = _make_f(rhs_inline, "always")


@njit(cache=False, error_model="numpy", _nrt=False)
def initial_step(t, z, f0, t_bound, max_step, rtol, atol, tmp, f1, omega, iv, fv, sc, w,
                 y0, sig, nsys, nq):
    """scipy's ``select_initial_step`` for an error estimator of order 4 (``f0 = f(t, z)``;
    ``tmp``, ``f1`` scratch)."""
    n = z.size
    interval = abs(t_bound - t)
    d0 = d1 = 0.0
    for i in range(n):
        scale = atol + abs(z[i]) * rtol
        d0 += (z[i] / scale) ** 2
        d1 += (f0[i] / scale) ** 2
    d0, d1 = math.sqrt(d0 / n), math.sqrt(d1 / n)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        tmp[i] = z[i] + h0 * f0[i]
    f(t + h0, tmp, f1, 0, omega, iv, fv, sc, w, y0, sig, nsys, nq)
    d2 = 0.0
    for i in range(n):
        d2 += ((f1[i] - f0[i]) / (atol + abs(z[i]) * rtol)) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    return min(100.0 * h0, h1, interval, max_step)


@njit(cache=False, error_model="numpy", _nrt=False)
def _stages(t, z, h, K, znew, omega, iv, fv, sc, w, y0, sig, nsys, nq):
    """One Dormand-Prince step of length ``h`` from ``(t, z)`` with stage ``K_0 = f(t, z)``;
    leaves the new state in ``znew`` and ``K_6 = f(t + h, znew)`` (first same as last). ``K``
    is flat, stage ``s`` at ``K[s n:(s + 1) n]`` (no array views in the loop). One call site
    of the right-hand side, inlined."""
    n = z.size
    for s in range(1, 7):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += A7[s, j] * K[j * n + i]
            znew[i] = z[i] + h * acc
        f_inline(t + C[s] * h, znew, K, s * n, omega, iv, fv, sc, w, y0, sig, nsys, nq)


@njit(cache=False, error_model="numpy", _nrt=False)
def step(t, t_bound, z, K, znew, h_abs, rtol, atol, max_step, omega, iv, fv, sc, w,
         y0, sig, nsys, nq):
    """Attempt steps from ``t`` until one is accepted (scipy's ``RK45._step_impl``).

    Returns ``(status, t_new, h_next)``: the new state is ``znew``, ``K`` its stages.
    """
    min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
    if h_abs > max_step:
        h_abs = max_step
    elif h_abs < min_step:
        h_abs = min_step
    rejected = False
    n = z.size
    u_lo = 2 * (iv[NI] + iv[NPD])  # the element states
    u_hi = u_lo + iv[NST]
    while True:
        if not h_abs >= min_step:  # also a NaN step (an overflowed error estimate)
            return TOO_SMALL_STEP, t, h_abs
        t_new = min(t + h_abs, t_bound)
        h = t_new - t
        h_abs = abs(h)
        _stages(t, z, h, K, znew, omega, iv, fv, sc, w, y0, sig, nsys, nq)
        err = 0.0
        for i in range(n):
            e = 0.0
            for j in range(7):
                e += E[j] * K[j * n + i]
            scale = atol + max(abs(z[i]), abs(znew[i])) * rtol
            if u_lo <= i < u_hi:
                scale *= ELEMENT_TOLERANCE
            err += (h * e / scale) ** 2
        err = math.sqrt(err / n)
        if err < 1.0:
            factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** EXPONENT)
            if rejected:
                factor = min(1.0, factor)
            return OK, t_new, h_abs * factor
        # a NaN or infinite error (a trial stage overflowed) shrinks the step the most
        factor = MIN_FACTOR if not err < np.inf else max(MIN_FACTOR, SAFETY * err ** EXPONENT)
        h_abs *= factor
        rejected = True


@njit(cache=False, error_model="numpy", _nrt=False)
def dense_state(t, t_old, h, z_old, Q, out):
    """The interpolated state at ``t`` in the step ``[t_old, t_old + h]``."""
    x = (t - t_old) / h
    x2 = x * x
    for i in range(out.size):
        out[i] = z_old[i] + h * (Q[i, 0] * x + Q[i, 1] * x2 + Q[i, 2] * x2 * x
                                 + Q[i, 3] * x2 * x2)


@njit(cache=False, error_model="numpy", _nrt=False)
def accept(z, znew, K):
    """Move to the accepted state: ``z = znew``, stage 0 = stage 6 (first same as last);
    returns whether the state is finite."""
    n = z.size
    finite = True
    for i in range(n):
        z[i] = znew[i]
        K[i] = K[6 * n + i]
        finite = finite and math.isfinite(z[i])
    return finite


@njit(cache=False, error_model="numpy", _nrt=False)
def keep_step(z, K, n, nsys, j, z_old, Q):
    """Keep the start and the dense coefficients of the step just taken in slot ``j``."""
    for i in range(nsys):
        z_old[j, i] = z[i]
        for m in range(4):
            acc = 0.0
            for s in range(7):
                acc += K[s * n + i] * P[s, m]
            Q[j, i, m] = acc
