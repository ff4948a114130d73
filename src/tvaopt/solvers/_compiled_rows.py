"""One design at one speed, compiled: the start, the integration, window statistics and
extrema (``compiled`` solver; the integrator is :mod:`tvaopt.solvers._dopri`).

Start: static equilibrium under the mean torque (every element unstressed, friction sliders
at their static twist, pendulums at their vertex), every inertia at its steady speed.

Extrema: every accepted step in the window is sampled on its dense output at a spacing of at
most ``dt_grid`` (16 points per period of the fastest linearised mode or forcing, as the
other solvers' grids), each sample of every signal joins one stream, and a local maximum of
that stream within :data:`MARGIN` of the running range of the running maximum is refined by
golden-section search on the dense output over its two neighbouring samples (which span at
most the current and the previous step, whose interpolants are kept). The result is never
below a sample. Minima alike.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tvaopt.solvers._compiled_rhs import (
    I_ECPL,
    I_ESTATE,
    NE,
    NI,
    NPD,
    NST,
    STATIC_OK,
    W_SIZE,
    W_TW,
    rhs,
    static_state,
    twists,
)
from tvaopt.solvers._dopri import (
    NOT_FINITE,
    OK,
    STATIC_FAILED,
    TOO_MANY_STEPS,
    accept,
    dense_state,
    f,
    initial_step,
    keep_step,
    step,
)

MARGIN = 0.05
r"""A local maximum of the samples is refined if it lies within this fraction of the running
range (max - min) of the running maximum, scaled by the square of its distance to its
neighbours relative to ``dt_grid``: a sinusoid no faster than 16 samples a period of
``dt_grid`` peaks at most :math:`0.039 (\delta/dt)^2` of its range above a sample a distance
:math:`\delta` from the peak, so no larger maximum is skipped, and the small steps of a
contact do not each trigger a search."""
GOLDEN_XTOL = 1e-6
"""Golden-section search ends when its bracket is this fraction of ``dt_grid`` (an error in
the peak value of order 1e-12 of the oscillation's range), or a few floating-point spacings
of the time; at most :data:`GOLDEN_MAX_ITER` iterations."""
GOLDEN_MAX_ITER = 100
_GR = (math.sqrt(5.0) - 1.0) / 2.0


@njit(cache=False, error_model="numpy")
def start(z, omega, iv, fv, sc, w):
    """Initial state ``z[:2 n_dof + n_states]`` (the rest of ``z`` zero); returns a
    status."""
    nd = iv[NI] + iv[NPD]
    z[:] = 0.0
    if static_state(z, omega, iv, fv, sc, w) != STATIC_OK:
        return STATIC_FAILED
    twists(z, -1, 0.0, 0.0, iv, fv, w)
    for j in range(iv[NE]):  # friction starts unstressed at the static twist
        si = iv[iv[I_ESTATE] + j]
        if si >= 0:
            z[2 * nd + si] = w[iv[W_TW] + iv[iv[I_ECPL] + j]]
    return OK


@njit(cache=False, error_model="numpy", _nrt=False)
def _signal_at(t, k, cur, t_old, h, z_old, Q, zi, dz, sig, omega, iv, fv, sc, w):
    """Signal ``k`` at ``t`` on the dense output of step ``cur`` or, before it, ``1 - cur``."""
    j = cur if t >= t_old[cur] else 1 - cur
    dense_state(t, t_old[j], h[j], z_old[j], Q[j], zi)
    rhs(t, zi, omega, iv, fv, sc, w, dz, 0, sig)
    return sig[k]


@njit(cache=False, error_model="numpy", _nrt=False)
def _golden(a, c, xtol, k, sign, cur, t_old, h, z_old, Q, zi, dz, sig, omega, iv, fv, sc, w):
    """Maximum of ``sign * signal_k`` on ``[a, c]`` by golden-section search (to ``xtol``)."""
    tol = max(xtol, 8.0 * (np.nextafter(c, np.inf) - c))
    x1 = c - _GR * (c - a)
    x2 = a + _GR * (c - a)
    f1 = sign * _signal_at(x1, k, cur, t_old, h, z_old, Q, zi, dz, sig, omega, iv, fv, sc, w)
    f2 = sign * _signal_at(x2, k, cur, t_old, h, z_old, Q, zi, dz, sig, omega, iv, fv, sc, w)
    n = 0
    while c - a > tol and n < GOLDEN_MAX_ITER:
        n += 1
        if f1 > f2:
            c, x2, f2 = x2, x1, f1
            x1 = c - _GR * (c - a)
            f1 = sign * _signal_at(x1, k, cur, t_old, h, z_old, Q, zi, dz, sig, omega, iv, fv,
                                   sc, w)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + _GR * (c - a)
            f2 = sign * _signal_at(x2, k, cur, t_old, h, z_old, Q, zi, dz, sig, omega, iv, fv,
                                   sc, w)
    return max(f1, f2)


@njit(cache=False, error_model="numpy", _nrt=False)
def _sample(ts, dt_grid, k_sig, ys, streams, rng, t_s, n_samples, cur, t_old, hs, z_old, Q, zb,
            dz, sig, omega, iv, fv, sc, w):
    """Add the sample ``ys`` (signals at ``ts``) to the streams; refine the local extrema it
    completes (module docstring). ``streams[0/1]``: the last two samples of max(+y) and of
    max(-y); ``rng[0]``, ``rng[1]``: running max and min; ``t_s``: times of the last two."""
    a = t_s[0] if n_samples >= 2 else t_s[1]
    delta = max(ts - t_s[1], t_s[1] - a) / dt_grid
    scale = MARGIN * min(1.0, delta * delta)
    for k in range(k_sig):
        y = ys[k]
        rng[0, k] = max(rng[0, k], y)
        rng[1, k] = min(rng[1, k], y)
        margin = scale * (rng[0, k] - rng[1, k])
        for d in range(2):
            sign = 1.0 if d == 0 else -1.0
            gpp, gp = streams[d, 0, k], streams[d, 1, k]
            run = rng[0, k] if d == 0 else -rng[1, k]
            if n_samples >= 1 and gp >= gpp and gp >= sign * y and gp >= run - margin:
                best = _golden(a, ts, GOLDEN_XTOL * dt_grid, k, sign, cur, t_old, hs, z_old,
                               Q, zb, dz, sig, omega, iv, fv, sc, w)
                if d == 0:
                    rng[0, k] = max(rng[0, k], best)
                else:
                    rng[1, k] = min(rng[1, k], -best)
            streams[d, 0, k], streams[d, 1, k] = gp, sign * y
    t_s[0], t_s[1] = t_s[1], ts


@njit(cache=False, error_model="numpy")
def integrate_row(omega, iv, fv, sc, t0, t1, dt_grid, extrema, rtol, atol, max_step,
                  max_steps, mean, std, vmax, vmin):
    """Window mean, std and (if ``extrema``) max and min of the requested signals at engine
    speed ``omega`` [rad/s] over ``[t0, t1]`` [s] (``fv``: one design's row); returns a
    status."""
    nd = iv[NI] + iv[NPD]
    nsys = 2 * nd + iv[NST]
    nsig = mean.size
    ns = nsys + 2 * nsig
    w = np.empty(iv[W_SIZE])
    z = np.zeros(ns)
    if start(z, omega, iv, fv, sc, w) != OK:
        return STATIC_FAILED
    sig, ys, y0, dz = np.empty(nsig), np.empty(nsig), np.empty(nsig), np.empty(ns)
    rhs(0.0, z, omega, iv, fv, sc, w, dz, 0, y0)
    K, znew, tmp = np.empty(7 * ns), np.empty(ns), np.empty(ns)
    f(0.0, z, K, 0, omega, iv, fv, sc, w, y0, sig, nsys, nsig)
    h_abs = initial_step(0.0, z, K[:ns].copy(), t1, max_step, rtol, atol, tmp, znew, omega, iv,
                         fv, sc, w, y0, sig, nsys, nsig)
    # extrema: dense output of the current and the previous step, a sample stream per signal
    t_old, hs = np.zeros(2), np.ones(2)
    z_old, Q = np.zeros((2, nsys)), np.zeros((2, nsys, 4))
    zi, zb = np.empty(nsys), np.empty(nsys)
    streams = np.full((2, 2, nsig), -np.inf)
    rng = np.empty((2, nsig))
    rng[0], rng[1] = -np.inf, np.inf
    t_s = np.array([t0, t0])
    # (cur a run-time int64: the literal 0 would type _golden's call after the loop with
    # Literal[int](0) and compile it a second time)
    n_samples, cur, n_steps, t = 0, np.int64(0), 0, 0.0
    q0 = np.zeros(2 * nsig)
    for segment in range(2):
        t_bound = t0 if segment == 0 else t1
        if segment == 1:
            q0[:] = z[nsys:]
        while t < t_bound:
            n_steps += 1
            if n_steps > max_steps:
                return TOO_MANY_STEPS
            status, t_new, h_abs = step(t, t_bound, z, K, znew, h_abs, rtol, atol,
                                        max_step, omega, iv, fv, sc, w, y0, sig, nsys, nsig)
            if status != OK:
                return status
            if segment == 1 and extrema:
                cur = 1 - cur
                t_old[cur], hs[cur] = t, t_new - t
                keep_step(z, K, ns, nsys, cur, z_old, Q)
                n_sub = max(1, math.ceil((t_new - t) / dt_grid))
                for j in range(1 if n_samples > 0 else 0, n_sub + 1):
                    ts = t_new if j == n_sub else t + (t_new - t) * j / n_sub
                    if j == n_sub:
                        zi[:] = znew[:nsys]
                    else:
                        dense_state(ts, t_old[cur], hs[cur], z_old[cur], Q[cur], zi)
                    rhs(ts, zi, omega, iv, fv, sc, w, dz, 0, ys)
                    _sample(ts, dt_grid, nsig, ys, streams, rng, t_s, n_samples, cur, t_old, hs,
                            z_old, Q, zb, dz, sig, omega, iv, fv, sc, w)
                    n_samples += 1
            t = t_new
            if not accept(z, znew, K):
                return NOT_FINITE
    T = t1 - t0
    for k in range(nsig):
        m1 = (z[nsys + k] - q0[k]) / T
        m2 = (z[nsys + nsig + k] - q0[nsig + k]) / T
        mean[k] = y0[k] + m1
        std[k] = math.sqrt(max(m2 - m1 * m1, 0.0))
    if extrema:
        for k in range(nsig):  # the window's last sample, against its left neighbour
            for d in range(2):
                sign = 1.0 if d == 0 else -1.0
                if n_samples >= 2 and streams[d, 1, k] >= streams[d, 0, k]:
                    best = _golden(t_s[0], t_s[1], GOLDEN_XTOL * dt_grid, k, sign, cur, t_old,
                                   hs, z_old, Q, zb, dz, sig, omega, iv, fv, sc, w)
                    if d == 0:
                        rng[0, k] = max(rng[0, k], best)
                    else:
                        rng[1, k] = min(rng[1, k], -best)
            vmax[k], vmin[k] = rng[0, k], rng[1, k]
    return OK


@njit(cache=False, error_model="numpy")
def series_row(omega, iv, fv, sc, t_eval, rtol, atol, max_step, max_steps, out_z, out_sig):
    """States ``out_z`` (N, 2 n_dof) and signals ``out_sig`` (N, K) at the increasing times
    ``t_eval`` (N,) [s] >= 0, from the dense output; returns a status."""
    nd = iv[NI] + iv[NPD]
    nsys = 2 * nd + iv[NST]
    w = np.empty(iv[W_SIZE])
    z = np.zeros(nsys)
    if start(z, omega, iv, fv, sc, w) != OK:
        return STATIC_FAILED
    sig, dz = np.empty(max(out_sig.shape[1], 1)), np.empty(nsys)
    K, znew, tmp, zi = np.empty(7 * nsys), np.empty(nsys), np.empty(nsys), np.empty(nsys)
    z_old, Q = np.empty((1, nsys)), np.empty((1, nsys, 4))
    t_end = t_eval[-1]
    nq = min(out_sig.shape[1], 0)  # no quadrature states; a run-time 0 shares the compiled
    # integrator with integrate_row (a literal 0 would compile it again, for that literal)
    f(0.0, z, K, 0, omega, iv, fv, sc, w, sig, sig, nsys, nq)
    h_abs = initial_step(0.0, z, K[:nsys].copy(), t_end, max_step, rtol, atol, tmp, znew, omega, iv,
                         fv, sc, w, sig, sig, nsys, nq)
    t, n_steps, i = 0.0, 0, 0
    while i < t_eval.size and t_eval[i] <= 0.0:
        rhs(0.0, z, omega, iv, fv, sc, w, dz, 0, out_sig[i])
        out_z[i] = z[:2 * nd]
        i += 1
    while t < t_end:
        n_steps += 1
        if n_steps > max_steps:
            return TOO_MANY_STEPS
        status, t_new, h_abs = step(t, t_end, z, K, znew, h_abs, rtol, atol, max_step,
                                    omega, iv, fv, sc, w, sig, sig, nsys, nq)
        if status != OK:
            return status
        keep_step(z, K, nsys, nsys, 0, z_old, Q)
        while i < t_eval.size and t_eval[i] <= t_new:
            dense_state(t_eval[i], t, t_new - t, z_old[0], Q[0], zi)
            rhs(t_eval[i], zi, omega, iv, fv, sc, w, dz, 0, out_sig[i])
            out_z[i] = zi[:2 * nd]
            i += 1
        t = t_new
        if not accept(z, znew, K):
            return NOT_FINITE
    return OK
