"""The ``ivp`` solver: numerical integration with :func:`scipy.integrate.solve_ivp`.

The paper integrated Eqs. 18-19 with MATLAB's ode45 at absolute and relative tolerances 1e-5;
the default here is the same (``RK45``, ``rtol = atol = 1e-5``). The equations are integrated
in coordinates relative to the mean drive rotation (:math:`\\varphi = \\omega_v t + x`), which
is the same model without the growing angle that would eat the tolerance.

Window statistics are computed in continuous time, as the ``exact`` solver does: the state
is augmented with :math:`\\int (s - s(0))\\,dt` and :math:`\\int (s - s(0))^2\\,dt` for every
requested signal, so mean and standard deviation are integrated to the solver's tolerance,
not sampled. Extrema are located on the uniform grid and refined on the dense output.

Any coupling works here, linear or not (:meth:`tvaopt.model.Coupling.torque`); linear models
take a matrix fast path. A failed integration raises :class:`~tvaopt.errors.SimulationError`
with the solver's message, or with ``errors="nan"`` gives NaN for that design and speed and a
False in the returned mask.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar, root

from tvaopt._validate import check_choice, check_positive
from tvaopt.errors import SimulationError
from tvaopt.model.network import Drivetrain, LinearSystem
from tvaopt.scenario import Scenario
from tvaopt.solvers._expsum import candidates, grid_step
from tvaopt.solvers._forcing import harmonics, solve_batch
from tvaopt.solvers.exact import eigen

METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
ERROR_POLICIES = ("raise", "nan")


class _Design:
    """Right-hand side, signals and start of one design at one speed."""

    def __init__(self, model: Drivetrain, p: Mapping[str, float], system: LinearSystem | None,
                 b: int, omega: float, scenario: Scenario, signals: list[str]):
        self.model, self.p, self.omega, self.scenario = model, p, omega, scenario
        self.signals = signals
        self.n = len(model.inertias)
        self.engine_idx = model.inertia_names.index(model.engine_on)
        self.J = np.array([p[i.J] for i in model.inertias])
        if system is not None:  # linear fast path
            n = self.n
            Minv = np.diag(1.0 / np.diag(system.M[b]))
            self.A = np.zeros((2 * n, 2 * n))
            self.A[:n, n:] = np.eye(n)
            self.A[n:, :n] = -Minv @ system.K[b]
            self.A[n:, n:] = -Minv @ system.C[b]
            self.Minv = np.diag(Minv)
            self.drive = (system.drive_k[b], system.drive_c[b])
            rows = system.signal_rows(signals)
            self.out = (system.out_x[b, rows], system.out_v[b, rows],
                        system.out_dk[b, rows], system.out_dc[b, rows])
            x0, ok = solve_batch(system.K[b], system.engine * scenario.engine.mean,
                                 least_squares=True)
            if not ok:
                raise SimulationError("no static equilibrium: a part held by no spring "
                                      "carries the mean torque")
        else:
            self.A = None
            x0 = self._static_nonlinear()
        self.z0 = np.concatenate([x0, np.zeros(self.n)])
        self.y0 = self.signal(0.0, self.z0)

    def _drive(self, t: Any) -> tuple[np.ndarray, np.ndarray]:
        return self.scenario.drive.oscillation(t, self.omega)

    def _forces(self, x: np.ndarray, v: np.ndarray, dphi: Any, drate: Any) -> np.ndarray:
        """Coupling torques on each inertia (generic path)."""
        f = np.zeros_like(x)
        for c in self.model.couplings:
            ia, ib = self.model.index(c.a), self.model.index(c.b)
            tw = x[ia] - (dphi if ib is None else x[ib])
            rt = v[ia] - (drate if ib is None else v[ib])
            T = c.torque(self.p, tw, rt)
            f[ia] -= T
            if ib is not None:
                f[ib] += T
        return f

    def _static_nonlinear(self) -> np.ndarray:
        lin = self.model.linearised().assemble({k: self.p[k] for k in
                                                 self.model.linearised().parameter_names})
        guess = np.linalg.solve(lin.K[0], lin.engine * self.scenario.engine.mean)
        tm = np.zeros(self.n)
        tm[self.engine_idx] = self.scenario.engine.mean
        zero = np.zeros(self.n)
        sol = root(lambda x: self._forces(x, zero, 0.0, 0.0) + tm, guess, method="hybr")
        if not sol.success:
            raise SimulationError(f"static equilibrium not found: {sol.message}")
        return sol.x

    def signal(self, t: Any, z: np.ndarray) -> np.ndarray:
        """Requested signals at time(s) ``t`` from states ``z`` (2n, ...)."""
        n = self.n
        dphi, drate = self._drive(t)
        if self.A is not None:
            ox, ov, odk, odc = self.out
            return ox @ z[:n] + ov @ z[n:2 * n] + np.multiply.outer(odk, dphi) \
                + np.multiply.outer(odc, drate)
        return self.model.signal_values(self.p, self.signals, z[:n], z[n:2 * n], dphi, drate)

    def rhs(self, t: float, z: np.ndarray) -> np.ndarray:
        n = self.n
        x, v = z[:n], z[n:2 * n]
        Te = self.scenario.engine.torque(t, self.omega)
        dphi, drate = self._drive(t)
        if self.A is not None:
            dz = self.A @ z[:2 * n]
            dz[n:] += self.Minv * (self.drive[0] * dphi + self.drive[1] * drate)
            dz[n + self.engine_idx] += Te * self.Minv[self.engine_idx]
        else:
            f = self._forces(x, v, dphi, drate)
            f[self.engine_idx] += Te
            dz = np.concatenate([v, f / self.J])
        dev = self.signal(t, z[:2 * n]) - self.y0
        out = np.concatenate([dz, dev, dev**2])
        if not np.all(np.isfinite(out)):
            raise SimulationError(f"the equations of motion gave a non-finite value at t = "
                                  f"{t:.6g} s (a coupling torque or a state overflowed)")
        return out


def _integrate(d: _Design, scenario: Scenario, t_eval: np.ndarray | None, dense: bool,
               method: str, rtol: float, atol: float, max_step: float) -> Any:
    K = len(d.signals)
    z0 = np.concatenate([d.z0, np.zeros(2 * K)])
    sol = solve_ivp(d.rhs, (0.0, scenario.t_end), z0, method=method, rtol=rtol, atol=atol,
                    t_eval=t_eval, dense_output=dense, max_step=max_step)
    if not sol.success:
        raise SimulationError(f"solve_ivp ({method}) failed: {sol.message}")
    return sol


def _extrema(d: _Design, sol: Any, grid: np.ndarray, zg: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """Max and min of each signal: grid search, then bounded refinement on the dense output."""
    n2 = 2 * d.n
    yg = d.signal(grid, zg[:n2])
    h = grid[1] - grid[0]
    t0, t1 = grid[0], grid[-1]
    vmax, vmin = np.empty(len(d.signals)), np.empty(len(d.signals))
    for k in range(len(d.signals)):
        for dest, sign in ((vmax, 1.0), (vmin, -1.0)):
            best = -np.inf
            for i in np.unique(candidates(sign * yg[k])):
                res = minimize_scalar(
                    lambda t, k=k, sign=sign: -sign * float(d.signal(t, sol.sol(t)[:n2])[k]),
                    bounds=(max(grid[i] - h, t0), min(grid[i] + h, t1)), method="bounded",
                    options={"xatol": 1e-12 * max(1.0, t1)})
                best = max(best, sign * yg[k, i], -float(res.fun))
            dest[k] = sign * best
    return vmax, vmin


def statistics(model: Drivetrain, params: Mapping[str, Any], omega: np.ndarray,
               scenario: Scenario, signals: list[str], extrema: bool, *,
               method: str = "RK45", rtol: float = 1e-5, atol: float = 1e-5,
               max_step: float = np.inf, errors: str = "raise"
               ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Window mean, std and (if ``extrema``) max, min of ``signals``; each (B, S, K).

    Parameters
    ----------
    method, rtol, atol, max_step
        Passed to :func:`scipy.integrate.solve_ivp`.
    errors : {"raise", "nan"}
        Policy for a failed integration (see the module docstring).
    """
    check_choice(method, "method", METHODS)
    check_positive(rtol, "rtol")
    check_positive(atol, "atol")
    check_choice(errors, "errors", ERROR_POLICIES)
    if scenario.response != "transient":
        from tvaopt.errors import InputError
        raise InputError("response", scenario.response, "'transient' for solver 'ivp' (for a "
                         "settled response use t_start > 0, or solver 'steady')")
    p_all = model.resolve(params)
    B, S, K = next(iter(p_all.values())).shape[0], omega.size, len(signals)
    system = model.assemble(p_all) if model.is_linear else None
    if extrema:  # the grid must resolve the fastest mode of the (linearised) system
        lin = system if system is not None else model.linearised().assemble(
            {k: p_all[k] for k in model.linearised().parameter_names})
        lam = eigen(lin)[0]
    t0, t1 = scenario.t_start, scenario.t_end
    keys = ["mean", "std"] + (["max", "min"] if extrema else [])
    out = {k: np.full((B, S, K), np.nan) for k in keys}
    ok = np.ones(B, dtype=bool)
    for b in range(B):
        p = {k: float(v[b]) for k, v in p_all.items()}
        for s in range(S):
            try:
                d = _Design(model, p, system, b, float(omega[s]), scenario, signals)
                if extrema:
                    forcing = [1j * h.ratio * omega[s] for h in harmonics(scenario)]
                    dt = grid_step(np.concatenate([lam[b], forcing]), scenario.sample_rate)
                    grid = np.linspace(t0, t1, max(3, int(np.ceil((t1 - t0) / dt)) + 1))
                    sol = _integrate(d, scenario, None, True, method, rtol, atol, max_step)
                    zg = sol.sol(grid)
                    qa, qb = zg[2 * d.n:, 0], zg[2 * d.n:, -1]
                else:
                    sol = _integrate(d, scenario, np.array([t0, t1]), False, method, rtol,
                                     atol, max_step)
                    qa, qb = sol.y[2 * d.n:, 0], sol.y[2 * d.n:, -1]
            except SimulationError as exc:
                if errors == "raise":
                    raise SimulationError(f"design {b} at {omega[s] * 60 / (2 * np.pi):.6g} "
                                          f"rpm: {exc}") from exc
                ok[b] = False
                continue
            T = t1 - t0
            m1 = (qb[:K] - qa[:K]) / T
            m2 = (qb[K:] - qa[K:]) / T
            out["mean"][b, s] = d.y0 + m1
            out["std"][b, s] = np.sqrt(np.maximum(m2 - m1**2, 0.0))
            if extrema:
                out["max"][b, s], out["min"][b, s] = _extrema(d, sol, grid, zg)
    return out, ok


def time_series(model: Drivetrain, params: Mapping[str, Any], omega: float, scenario: Scenario,
                t: np.ndarray, *, method: str = "RK45", rtol: float = 1e-5, atol: float = 1e-5,
                max_step: float = np.inf) -> np.ndarray:
    """States (2n, N) relative to the drive rotation at times ``t`` (one design, one speed)."""
    check_choice(method, "method", METHODS)
    p_all = model.resolve(params)
    p = {k: float(v[0]) for k, v in p_all.items()}
    system = model.assemble(p_all) if model.is_linear else None
    d = _Design(model, p, system, 0, float(omega), scenario, [model.signal_names[0]])
    sol = _integrate(d, scenario.with_(t_start=0.0, t_end=float(t[-1])), np.asarray(t), False,
                     method, rtol, atol, max_step)
    return sol.y[:2 * d.n]
