"""The equations of motion of any network, compiled with numba (the ``compiled`` solver).

Written from the equations, not from the ``ivp`` solver's Python right-hand side
(:mod:`tvaopt.solvers._rhs`), so that agreement between the two solvers checks both. They
share only the encoding of the network (:class:`~tvaopt.solvers._network.NetArrays`), the
kind table's torque functions (:func:`tvaopt.model.kinds.compiled_dispatch`) and the
pendulum path terms (:func:`tvaopt.model.pendulums.path_terms`).

Coordinates are relative to the steady rotation of each inertia, :math:`\\varphi_i =
s_i\\omega t + x_i`. Coupling :math:`c` between inertias :math:`a` and :math:`b` through a
gear stage of ratio :math:`n` has twist :math:`\\theta_c = x_a/n - x_b` (:math:`x_b =
\\delta\\varphi_v(t)`, the drive's oscillation, for a coupling to the drive) and torque

.. math:: T_c = k\\theta_c + c\\dot\\theta_c + \\sum_e T_e(\\theta_c, \\dot\\theta_c, u_e,
          s_a\\omega),

acting as :math:`-T_c/n` on :math:`a` and :math:`+T_c` on :math:`b`. With the engine torque
:math:`T_e(t) = T_m + \\sum_k a_k\\sin(n_k\\omega t + \\alpha_k)` on the engine's inertia and a
road load :math:`T_m/s_r + c_r\\dot x_r` on inertia :math:`r`, the generalised forces are
:math:`Q_i`, and each host :math:`h` of pendulums :math:`j` (mass :math:`m_j`, length
:math:`r_j`, path terms :math:`A_j, B_j`, host speed :math:`\\dot\\vartheta = s_h\\omega +
\\dot x_h`) obeys, after eliminating :math:`\\ddot\\varphi_j` from the pendulum equations of
:mod:`tvaopt.model.pendulums`,

.. math::

    \\Big(J_h + \\sum_j m_jA_j - \\frac{(m_jB_j)^2}{m_jr_j^2}\\Big)\\ddot x_h = Q_h
    - \\sum_j \\Big[m_j(B_j'\\dot\\varphi_j^2 + A_j'\\dot\\varphi_j\\dot\\vartheta)
    + \\frac{m_jB_j}{m_jr_j^2}F_j\\Big], \\qquad
    \\ddot\\varphi_j = \\frac{F_j - m_jB_j\\ddot x_h}{m_jr_j^2},

with :math:`F_j = \\tfrac12 m_jA_j'\\dot\\vartheta^2 - c_j\\dot\\varphi_j`.

Arrays travel flat (:func:`pack`): ``iv`` (int64: counts, then offsets and index arrays),
``fv`` (float64, one row per design: inertias, speed factors, coupling and element values,
road load, pendulums), ``sc`` (float64: the scenario's loads) and a scratch array ``w`` per
row, addressed through the offsets stored in ``iv``. Flat arrays, not tuples of arrays, keep
the compiled loops free of reference counting (which numba cannot prune around a possible
exception, and which two threads sharing the arrays would contend on).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tvaopt.model.kinds import compiled_dispatch
from tvaopt.model.pendulums import path_terms
from tvaopt.scenario import Scenario
from tvaopt.solvers._network import SIGNAL_CODES, NetArrays

# error_model="numpy" everywhere: a division by zero gives inf/NaN (then a rejected step),
# not an exception. _nrt=False on every function that allocates nothing (the right-hand side,
# the integrator's steps, the dense output): no reference counting of the arrays passed
# down, which numba emits at every call and cannot prune across loops (it doubled the cost
# of a step; atomic counts shared by two threads would contend)
_element_torque = compiled_dispatch()
_path_terms = njit(inline="always", error_model="numpy")(getattr(path_terms, "py_func",
                                                                path_terms))
_TORQUE, _TWIST, _TORQUE_IN = (SIGNAL_CODES[k] for k in ("torque", "twist", "torque_in"))
_ROAD, _VEL, _ACC = (SIGNAL_CODES[k] for k in ("road", "vel", "acc"))

STATIC_OK, STATIC_FAILED = 0, 1

# positions in iv: counts, then offsets of the index arrays (in iv), of the values (in a row
# of fv) and of the scratch arrays (in w)
NI, NPD, NST, ENGINE, ROAD_ON, NC, NE, NSIG, NP = range(9)
I_A, I_B, I_ECPL, I_EKIND, I_ESTATE, I_PHOST, I_PPATH, I_CODES, I_IDX = range(9, 18)
F_J, F_S, F_K, F_C, F_RATIO, F_EP, F_ROADC, F_PM, F_PR, F_PORD, F_PC = range(18, 29)
W_TW, W_RT, W_T, W_Q, W_JEFF, W_ACC, W_DU, W_F, W_SIZE = range(29, 38)
HEADER = 38


def _layout(sizes: list[int], start: int) -> tuple[list[int], int]:
    offsets, at = [], start
    for n in sizes:
        offsets.append(at)
        at += n
    return offsets, at


def pack(net: NetArrays, scenario: Scenario, codes: np.ndarray, idx: np.ndarray
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``iv`` (int64), ``fv`` (B, L) and ``sc`` of a network, its requested signals and a
    scenario (module docstring)."""
    ni, npd, nc, ne = net.n_inertia, net.n_pendulum, net.cpl_a.size, net.el_cpl.size
    width = net.el_p.shape[2]
    ints = [net.cpl_a, net.cpl_b, net.el_cpl, net.el_kind, net.el_state, net.pd_host,
            net.pd_path, codes, idx]
    i_off, _ = _layout([a.size for a in ints], HEADER)
    B = net.J.shape[0]
    floats = [net.J, net.s, net.cpl_k, net.cpl_c, net.cpl_ratio, net.el_p.reshape(B, -1),
              net.road_c.reshape(B, 1), net.pd_m, net.pd_r, net.pd_order, net.pd_c]
    f_off, _ = _layout([a.shape[1] for a in floats], 0)
    w_off, w_size = _layout([nc, nc, nc, ni, ni, ni, max(net.n_states, 1), npd], 0)
    header = [ni, npd, net.n_states, net.engine, net.road_on, nc, ne, codes.size, width,
              *i_off, *f_off, *w_off, w_size]
    iv = np.concatenate([np.array(header, dtype=np.int64)]
                        + [np.asarray(a, dtype=np.int64) for a in ints])
    fv = np.ascontiguousarray(np.concatenate(floats, axis=1), dtype=float)
    eng, drv = scenario.engine, scenario.drive
    orders = [(o.order, o.amplitude, o.phase) for o in eng.orders]
    sc = np.array([eng.mean, drv.amplitude, drv.frequency_ratio, drv.phase, len(orders),
                   *[x for o in orders for x in o]], dtype=float)
    return iv, fv, sc


@njit(cache=False, inline="always", error_model="numpy", _nrt=False)
def loads(t, omega, sc):
    """Engine torque [N m], drive oscillation angle [rad] and rate [rad/s] at ``t`` [s]."""
    Te = sc[0]
    for q in range(int(sc[4])):
        o = 5 + 3 * q
        Te += sc[o + 1] * math.sin(sc[o] * omega * t + sc[o + 2])
    if sc[1] == 0.0:  # no drive oscillation (the paper's case): skip two trigonometric calls
        return Te, 0.0, 0.0
    wg = sc[2] * omega
    arg = wg * t + sc[3]
    return Te, sc[1] * math.sin(arg), sc[1] * wg * math.cos(arg)


@njit(cache=False, inline="always", error_model="numpy", _nrt=False)
def twists(z, v0, dphi, drate, iv, fv, w):
    """Twist [rad] and twist rate [rad/s] of every coupling into ``w``; angles ``z[:n]``,
    rates ``z[v0:v0 + n]`` (``v0 < 0``: at rest)."""
    tw, rt, ratio = iv[W_TW], iv[W_RT], iv[F_RATIO]
    for i in range(iv[NC]):
        n, ia, ib = fv[ratio + i], iv[iv[I_A] + i], iv[iv[I_B] + i]
        va = z[v0 + ia] if v0 >= 0 else 0.0
        if ib < 0:
            xb, vb = dphi, drate
        else:
            xb = z[ib]
            vb = z[v0 + ib] if v0 >= 0 else 0.0
        w[tw + i] = z[ia] / n - xb
        w[rt + i] = va / n - vb


@njit(cache=False, inline="always", error_model="numpy", _nrt=False)
def torques(z, u0, omega, iv, fv, w):
    """Coupling torques [N m] and element state rates into ``w``; element states at
    ``z[u0:]`` (``u0 < 0``: every element unstressed, its state at its twist, the static
    start)."""
    tw, rt, T, du = iv[W_TW], iv[W_RT], iv[W_T], iv[W_DU]
    k, c, s, ep, width = iv[F_K], iv[F_C], iv[F_S], iv[F_EP], iv[NP]
    for i in range(iv[NC]):
        w[T + i] = fv[k + i] * w[tw + i] + fv[c + i] * w[rt + i]
    for j in range(iv[NE]):
        i, si = iv[iv[I_ECPL] + j], iv[iv[I_ESTATE] + j]
        p = fv[ep + j * width:ep + (j + 1) * width]  # a view (no reference count: _nrt=False)
        state = 0.0
        if si >= 0:
            state = w[tw + i] if u0 < 0 else z[u0 + si]
        Tj, d = _element_torque(iv[iv[I_EKIND] + j], p, fv[k + i], fv[c + i], w[tw + i],
                                w[rt + i], state, fv[s + iv[iv[I_A] + i]] * omega)
        w[T + i] += Tj
        if si >= 0:
            w[du + si] = d


@njit(cache=False, inline="always", error_model="numpy", _nrt=False)
def coupling_forces(iv, fv, w):
    """Generalised forces of the coupling torques on the inertias [N m], into ``w``."""
    T, Q, ratio = iv[W_T], iv[W_Q], iv[F_RATIO]
    for i in range(iv[NI]):
        w[Q + i] = 0.0
    for i in range(iv[NC]):
        w[Q + iv[iv[I_A] + i]] -= w[T + i] / fv[ratio + i]
        ib = iv[iv[I_B] + i]
        if ib >= 0:
            w[Q + ib] += w[T + i]


def _rhs(t, z, omega, iv, fv, sc, w, dz, d0, sig):
    """State derivative ``dz[d0:d0 + 2 n_dof + n_states]`` and the requested signals ``sig``
    at engine speed ``omega`` [rad/s] and time ``t`` [s] (module docstring); ``fv`` is the
    row of one design."""
    ni, npd, nst = iv[NI], iv[NPD], iv[NST]
    nd = ni + npd
    Q, Jeff, acc, Fp = iv[W_Q], iv[W_JEFF], iv[W_ACC], iv[W_F]
    Te, dphi, drate = loads(t, omega, sc)
    twists(z, nd, dphi, drate, iv, fv, w)
    torques(z, 2 * nd, omega, iv, fv, w)
    coupling_forces(iv, fv, w)
    w[Q + iv[ENGINE]] += Te
    road, r = 0.0, iv[ROAD_ON]
    if r >= 0:
        road = sc[0] / fv[iv[F_S] + r] + fv[iv[F_ROADC]] * z[nd + r]
        w[Q + r] -= road
    for i in range(ni):
        w[Jeff + i] = fv[iv[F_J] + i]
    for j in range(npd):  # pendulums: eliminate their accelerations (module docstring)
        h = iv[iv[I_PHOST] + j]
        m, r_, order = fv[iv[F_PM] + j], fv[iv[F_PR] + j], fv[iv[F_PORD] + j]
        mr2 = m * r_ * r_
        th_dot = fv[iv[F_S] + h] * omega + z[nd + h]
        phi_dot = z[nd + ni + j]
        A, dA, B, dB = _path_terms(iv[iv[I_PPATH] + j], z[ni + j], r_, order)
        F = 0.5 * m * dA * th_dot * th_dot - fv[iv[F_PC] + j] * phi_dot
        w[Jeff + h] += m * A - (m * B) ** 2 / mr2
        w[Q + h] -= m * (dB * phi_dot * phi_dot + dA * phi_dot * th_dot) + m * B * F / mr2
        w[Fp + j] = F
    for i in range(ni):
        w[acc + i] = w[Q + i] / w[Jeff + i]
    for j in range(npd):
        h = iv[iv[I_PHOST] + j]
        m, r_ = fv[iv[F_PM] + j], fv[iv[F_PR] + j]
        _, _, B, _ = _path_terms(iv[iv[I_PPATH] + j], z[ni + j], r_, fv[iv[F_PORD] + j])
        dz[d0 + nd + ni + j] = (w[Fp + j] - m * B * w[acc + h]) / (m * r_ * r_)
    for i in range(nd):
        dz[d0 + i] = z[nd + i]
    for i in range(ni):
        dz[d0 + nd + i] = w[acc + i]
    for i in range(nst):
        dz[d0 + 2 * nd + i] = w[iv[W_DU] + i]
    for q in range(iv[NSIG]):
        code, i = iv[iv[I_CODES] + q], iv[iv[I_IDX] + q]
        if code == _TORQUE:
            sig[q] = w[iv[W_T] + i]
        elif code == _TWIST:
            sig[q] = w[iv[W_TW] + i]
        elif code == _TORQUE_IN:
            sig[q] = w[iv[W_T] + i] / fv[iv[F_RATIO] + i]
        elif code == _ROAD:
            sig[q] = road
        elif code == _VEL:
            sig[q] = z[nd + i]
        elif code == _ACC:
            sig[q] = w[acc + i]
        else:
            sig[q] = z[ni + i]


rhs = njit(cache=False, error_model="numpy", _nrt=False)(_rhs)
rhs_inline = njit(cache=False, inline="always", error_model="numpy", _nrt=False)(_rhs)
"""The same right-hand side, inlined where it is called (the integrator's stages)."""
_torques_call = njit(cache=False, error_model="numpy", _nrt=False)(torques.py_func)
""":func:`torques`, called (the static solution needs no inlined copies: compile time)."""


@njit(cache=False, error_model="numpy")
def _static_residual(x, omega, iv, fv, sc, w, r):
    """Generalised forces at rest at angles ``x`` (inertias), elements unstressed, into
    ``r``; returns their norm."""
    ni, Q = iv[NI], iv[W_Q]
    twists(x, -1, 0.0, 0.0, iv, fv, w)
    _torques_call(x, -1, omega, iv, fv, w)
    coupling_forces(iv, fv, w)
    w[Q + iv[ENGINE]] += sc[0]
    if iv[ROAD_ON] >= 0:
        w[Q + iv[ROAD_ON]] -= sc[0] / fv[iv[F_S] + iv[ROAD_ON]]
    acc = 0.0
    for i in range(ni):
        r[i] = w[Q + i]
        acc += r[i] * r[i]
    return math.sqrt(acc)


@njit(cache=False, error_model="numpy")
def _tangent(x, omega, iv, fv, w):
    """:math:`\\partial Q/\\partial x` at rest: :math:`-\\sum_c k_{t,c}\\,\\mathbf e_c
    \\mathbf e_c^T` with each coupling's tangent stiffness :math:`k_{t,c} = \\partial T_c/
    \\partial\\theta_c` (central differences of its torque, elements unstressed)."""
    ni, nc, tw, T = iv[NI], iv[NC], iv[W_TW], iv[W_T]
    twists(x, -1, 0.0, 0.0, iv, fv, w)
    base = w[tw:tw + nc].copy()
    kt = np.empty(nc)
    for i in range(nc):
        h = 1e-7 * max(abs(base[i]), 1e-3)
        kt[i] = 0.0
        for sign in (1.0, -1.0):
            w[tw:tw + nc] = base
            w[tw + i] = base[i] + sign * h
            _torques_call(x, -1, omega, iv, fv, w)
            kt[i] += sign * w[T + i] / (2.0 * h)
    jac = np.zeros((ni, ni))
    e = np.zeros(ni)
    for i in range(nc):
        e[:] = 0.0
        e[iv[iv[I_A] + i]] = 1.0 / fv[iv[F_RATIO] + i]
        ib = iv[iv[I_B] + i]
        if ib >= 0:
            e[ib] -= 1.0
        for a in range(ni):
            for b in range(ni):
                jac[a, b] -= kt[i] * e[a] * e[b]
    return jac


@njit(cache=False, error_model="numpy")
def _solve(a, y):
    """A solution of ``a x = y`` by Gaussian elimination with complete pivoting; pivots
    below 1e-12 of the largest entry count as zero and their unknowns are set to 0 (a
    network on a road load keeps its rigid-body mode, so ``a`` is singular; its free angle
    does not change any signal). Overwrites ``a`` and ``y``."""
    n = y.size
    cols = np.arange(n)
    tiny = 1e-12 * max(np.max(np.abs(a)), 1e-300)
    rank = n
    for k in range(n):
        p, q, big = k, k, -1.0
        for i in range(k, n):
            for j in range(k, n):
                if abs(a[i, j]) > big:
                    p, q, big = i, j, abs(a[i, j])
        if big <= tiny:
            rank = k
            break
        for j in range(n):
            a[k, j], a[p, j] = a[p, j], a[k, j]
        y[k], y[p] = y[p], y[k]
        for i in range(n):
            a[i, k], a[i, q] = a[i, q], a[i, k]
        cols[k], cols[q] = cols[q], cols[k]
        for i in range(k + 1, n):
            m = a[i, k] / a[k, k]
            for j in range(k, n):
                a[i, j] -= m * a[k, j]
            y[i] -= m * y[k]
    u = np.zeros(n)
    for k in range(rank - 1, -1, -1):
        acc = y[k]
        for j in range(k + 1, rank):
            acc -= a[k, j] * u[j]
        u[k] = acc / a[k, k]
    x = np.empty(n)
    for k in range(n):
        x[cols[k]] = u[k]
    return x


@njit(cache=False, error_model="numpy")
def static_state(x, omega, iv, fv, sc, w):
    """Static equilibrium under the mean engine torque: damped Newton on the coupling
    torques with every element unstressed. Writes the inertia angles into ``x[:n_inertia]``
    [rad]; returns :data:`STATIC_OK` or :data:`STATIC_FAILED`.

    With a road load the equilibrium is a family :math:`\\mathbf x + \\phi\\mathbf s`
    (:math:`\\mathbf s` the speed factors: a rigid rotation twists no coupling); the one
    returned is the minimum-norm one, :math:`\\mathbf s^T\\mathbf x = 0`, as the ``exact``
    and ``ivp`` solvers' static states are (so the three report the same absolute angles).
    """
    ni = iv[NI]
    r, rt, trial = np.empty(ni), np.empty(ni), np.zeros(x.size)
    x[:ni] = 0.0
    tol = 1e-11 * max(abs(sc[0]), 1.0)
    norm = _static_residual(x, omega, iv, fv, sc, w, r)
    for _ in range(80):
        if norm <= tol:
            break
        step = _solve(_tangent(x, omega, iv, fv, w), -r)
        alpha = 1.0
        while True:
            for i in range(ni):
                trial[i] = x[i] + alpha * step[i]
            n_trial = _static_residual(trial, omega, iv, fv, sc, w, rt)
            if n_trial < (1.0 - 1e-4 * alpha) * norm or alpha < 1e-6:
                break
            alpha *= 0.5
        if not n_trial < norm:
            return STATIC_FAILED
        x[:ni] = trial[:ni]
        r[:] = rt
        norm = n_trial
    if not norm <= tol:  # (a NaN norm fails too)
        return STATIC_FAILED
    if iv[ROAD_ON] >= 0:
        _drop_rigid_rotation(x, iv, fv)
    return STATIC_OK


@njit(cache=False, error_model="numpy", _nrt=False)
def _drop_rigid_rotation(x, iv, fv):
    """Remove from the inertia angles ``x[:n_inertia]`` [rad] their component along the
    speed factors :math:`\\mathbf s`: :math:`\\mathbf x \\leftarrow \\mathbf x -
    (\\mathbf s^T\\mathbf x / \\mathbf s^T\\mathbf s)\\,\\mathbf s`, a rigid rotation, which
    changes no twist."""
    ni, fs = iv[NI], iv[F_S]
    sx, ss = 0.0, 0.0
    for i in range(ni):
        sx += fv[fs + i] * x[i]
        ss += fv[fs + i] * fv[fs + i]
    for i in range(ni):
        x[i] -= sx / ss * fv[fs + i]
