"""The equations of motion of any network, in Python: the ``ivp`` solver's general path.

For the coupling vector of each coupling (twist :math:`\\theta = x_a/n - x_b`), the coupling
torque :math:`T = k\\theta + c\\dot\\theta + \\sum_e T_e` acts as :math:`-T/n` on ``a`` and
:math:`+T` on ``b``; a road load adds :math:`-(T_m/s_v + c\\dot x_v)`; the engine
:math:`T_e(t)`. Pendulums add their full nonlinear equations (:mod:`tvaopt.model.pendulums`),
eliminated per host:

.. math::

    \\ddot\\varphi = \\frac{F_\\varphi - mB\\,\\ddot\\vartheta}{m r^2}, \\qquad
    \\Big(J_h + mA - \\frac{(mB)^2}{m r^2}\\Big)\\ddot\\vartheta = Q_h
    - m(B'\\dot\\varphi^2 + A'\\dot\\varphi\\dot\\vartheta) - \\frac{mB}{m r^2} F_\\varphi,

with :math:`F_\\varphi = \\tfrac12 m A'\\dot\\vartheta^2 - c\\dot\\varphi` and
:math:`\\dot\\vartheta = s_h\\omega + \\dot x_h` the host's absolute speed. The start is static
equilibrium (Newton's method on the spring torques, friction elements unstressed, pendulums at
their vertex, everything at its steady speed).

This module shares no code with the compiled solver's right-hand side: the two are written
separately and cross-checked by the tests.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from tvaopt.errors import SimulationError
from tvaopt.model.kinds import KIND_IDS, KINDS
from tvaopt.model.network import Drivetrain
from tvaopt.model.pendulums import path_terms
from tvaopt.scenario import Scenario
from tvaopt.solvers._forcing import static_state
from tvaopt.solvers._network import SIGNAL_CODES, NetArrays, signal_codes

_KIND_FUNCS = {KIND_IDS[name]: kind.torque.py_func for name, kind in KINDS.items()}
_PATH_TERMS = path_terms.py_func
_C = SIGNAL_CODES


class NetworkRHS:
    """Right-hand side and signals of one design at one engine speed (see module docstring).

    Parameters
    ----------
    model : Drivetrain
    net : NetArrays
        The network encoded for this one design (B = 1).
    p : mapping
        Resolved parameter values of this design, each (1,).
    omega : float
        Engine speed [rad/s].
    scenario : Scenario
    signals : list of str
        Signals returned by each call.
    """

    def __init__(self, model: Drivetrain, net: NetArrays, p: Mapping[str, np.ndarray],
                 omega: float, scenario: Scenario, signals: list[str]):
        self.net, self.omega, self.scenario = net, omega, scenario
        self.codes, self.idx = signal_codes(model, signals)
        self.p1 = {k: float(v[0]) for k, v in p.items()}
        self.python = {i: model.couplings[i] for i in net.cpl_python}
        self.nd = net.n_dof
        self.n_states = net.n_states
        # the far side of each coupling as an index into [x; drive] (the drive: index nd)
        self._far = np.where(net.cpl_b < 0, self.nd, net.cpl_b)
        self._ext = np.empty(self.nd + 1)
        # generalised forces of the coupling torques: Q = G T (-1/n on a, +1 on b)
        self._G = np.zeros((net.n_inertia, net.cpl_a.size))
        for i in range(net.cpl_a.size):
            self._G[net.cpl_a[i], i] -= 1.0 / net.cpl_ratio[0, i]
            if net.cpl_b[i] >= 0:
                self._G[net.cpl_b[i], i] += 1.0
        x0 = self._static(model, p)
        u0 = np.zeros(net.n_states)
        tw, _ = self._twists(x0, np.zeros(self.nd), 0.0, 0.0)
        for j in range(net.el_cpl.size):  # friction starts unstressed at the static twist
            if net.el_state[j] >= 0:
                u0[net.el_state[j]] = tw[net.el_cpl[j]]
        self.z0 = np.concatenate([x0, np.zeros(self.nd), u0])

    # ---- pieces ---------------------------------------------------------------------------
    def _twists(self, x: np.ndarray, v: np.ndarray, dphi: float, drate: float
                ) -> tuple[np.ndarray, np.ndarray]:
        net, ext, nd = self.net, self._ext, self.nd
        a, n = net.cpl_a, net.cpl_ratio[0]
        ext[:nd], ext[nd] = x, dphi
        xb = ext[self._far]
        ext[:nd], ext[nd] = v, drate
        vb = ext[self._far]
        return x[a] / n - xb, v[a] / n - vb

    def _torques(self, tw: np.ndarray, rt: np.ndarray, u: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Coupling torques (nc,) and element state derivatives (n_states,)."""
        net = self.net
        T = net.cpl_k[0] * tw + net.cpl_c[0] * rt
        for i, cpl in self.python.items():
            T[i] = float(cpl.torque(self.p1, tw[i], rt[i]))
        du = np.zeros(net.n_states)
        for j in range(net.el_cpl.size):
            i, st = net.el_cpl[j], net.el_state[j]
            speed = net.s[0, net.cpl_a[i]] * self.omega
            Tj, d = _KIND_FUNCS[int(net.el_kind[j])](
                net.el_p[0, j], net.cpl_k[0, i], net.cpl_c[0, i], tw[i], rt[i],
                u[st] if st >= 0 else 0.0, speed)
            T[i] += Tj
            if st >= 0:
                du[st] = d
        return T, du

    def _inertia_forces(self, T: np.ndarray) -> np.ndarray:
        """Generalised forces (n_inertia,) of the coupling torques ``T``: :math:`-T/n` on
        each coupling's side ``a``, :math:`+T` on side ``b``."""
        return self._G @ T

    def _static(self, model: Drivetrain, p: Mapping[str, np.ndarray]) -> np.ndarray:
        """Static state of all degrees of freedom (pendulums at their vertex)."""
        net, Tm = self.net, self.scenario.engine.mean
        lin = model.linearised()
        system = lin.assemble({k: p[k] for k in lin.parameter_names},
                              np.array([self.omega]) if model.speed_dependent else None)
        x_lin, ok = static_state(system, Tm)
        if not ok[0]:
            raise SimulationError("no static equilibrium: a part held by no spring carries "
                                  "the mean torque")
        mean_force = system.mean_force[0, :net.n_inertia] * Tm
        ni, zeros = net.n_inertia, np.zeros(self.nd)

        def residual(xi: np.ndarray) -> np.ndarray:
            x = np.concatenate([xi, np.zeros(net.n_pendulum)])
            tw, rt = self._twists(x, zeros, 0.0, 0.0)
            u = np.zeros(net.n_states)
            for j in range(net.el_cpl.size):
                if net.el_state[j] >= 0:
                    u[net.el_state[j]] = tw[net.el_cpl[j]]
            return self._inertia_forces(self._torques(tw, rt, u)[0]) + mean_force

        x = x_lin[0, :ni].copy()
        scale = max(abs(Tm), 1.0)
        for _ in range(60):
            r = residual(x)
            if np.linalg.norm(r) <= 1e-11 * scale:
                return np.concatenate([x, np.zeros(net.n_pendulum)])
            h = 1e-7 * np.maximum(1.0, np.abs(x))
            jac = np.stack([(residual(x + h[i] * np.eye(ni)[i]) - r) / h[i]
                            for i in range(ni)], 1)
            step = np.linalg.lstsq(jac, -r, rcond=None)[0]
            x = x + step
        raise SimulationError("static equilibrium of the nonlinear network not found (Newton "
                              f"did not converge; residual {np.linalg.norm(r):.3g} N m)")

    # ---- the right-hand side -----------------------------------------------------------
    def __call__(self, t: float, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State derivative and the requested signals at time ``t`` [s]."""
        net, nd, ni = self.net, self.nd, self.net.n_inertia
        x, v, u = z[:nd], z[nd:2 * nd], z[2 * nd:2 * nd + net.n_states]
        t = float(t)
        dphi, drate = self.scenario.drive.oscillation_at(t, self.omega)
        Te = self.scenario.engine.torque_at(t, self.omega)
        tw, rt = self._twists(x, v, dphi, drate)
        T, du = self._torques(tw, rt, u)
        Q = self._inertia_forces(T)
        Tm = self.scenario.engine.mean
        road = 0.0
        if net.road_on >= 0:
            r = net.road_on
            road = Tm / net.s[0, r] + net.road_c[0] * v[r]
            Q[r] -= road
        Q[net.engine] += Te
        J = net.J[0].copy()
        F_phi = np.zeros(net.n_pendulum)
        terms = []
        for j in range(net.n_pendulum):
            h = net.pd_host[j]
            m, r_, order = net.pd_m[0, j], net.pd_r[0, j], net.pd_order[0, j]
            th_dot = net.s[0, h] * self.omega + v[h]
            phi, phi_dot = x[ni + j], v[ni + j]
            A, dA, B, dB = _PATH_TERMS(int(net.pd_path[j]), phi, r_, order)
            F_phi[j] = 0.5 * m * dA * th_dot**2 - net.pd_c[0, j] * phi_dot
            mr2 = m * r_ * r_
            J[h] += m * A - (m * B) ** 2 / mr2
            Q[h] -= m * (dB * phi_dot**2 + dA * phi_dot * th_dot) + m * B * F_phi[j] / mr2
            terms.append((h, m * B, mr2))
        acc = Q / J
        phi_acc = np.array([(F_phi[j] - mB * acc[h]) / mr2
                            for j, (h, mB, mr2) in enumerate(terms)])
        dz = np.concatenate([v, acc, phi_acc, du])
        sig = np.empty(self.codes.size)
        for q, (code, i) in enumerate(zip(self.codes, self.idx, strict=True)):
            if code == _C["torque"]:
                sig[q] = T[i]
            elif code == _C["twist"]:
                sig[q] = tw[i]
            elif code == _C["torque_in"]:
                sig[q] = T[i] / net.cpl_ratio[0, i]
            elif code == _C["road"]:
                sig[q] = road
            elif code == _C["vel"]:
                sig[q] = v[i]
            elif code == _C["acc"]:
                sig[q] = acc[i]
            else:
                sig[q] = x[ni + i]
        return dz, sig


def network_signals(rhs: Any, t: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Signals (K, N) of a right-hand side at times ``t`` (N,) from states ``z`` (ns, N)."""
    if not isinstance(rhs, NetworkRHS):  # the linear fast path takes arrays
        return rhs.signals(t, z)
    return np.stack([rhs(float(ti), zi)[1] for ti, zi in zip(t, z.T, strict=True)], 1)
