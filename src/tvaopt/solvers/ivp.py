"""The ``ivp`` solver: numerical integration with :func:`scipy.integrate.solve_ivp`.

The paper integrated Eqs. 18-19 with MATLAB's ode45 at absolute and relative tolerances 1e-5;
the default here is the same (``RK45``, ``rtol = atol = 1e-5``). At that tolerance the measures
are off by up to a few 1e-3 relative; ``method="DOP853", rtol=1e-10, atol=1e-12`` is the
reference the other solvers are tested against. The equations are integrated in coordinates
relative to the steady rotation of each inertia (:math:`\\varphi_i = s_i\\omega t + x_i`),
the same model without the growing angle that would eat the tolerance.

Window statistics are computed in continuous time, as the ``exact`` solver does: the state
is augmented with :math:`\\int (s - s(0))\\,dt` and :math:`\\int (s - s(0))^2\\,dt` for every
requested signal, so mean and standard deviation are integrated to the solver's tolerance,
not sampled. Extrema are located on a uniform grid and refined on the dense output.

Any network runs here: linear networks take a matrix fast path; otherwise the equations of
motion are assembled from the couplings (:mod:`tvaopt.solvers._rhs`), with the nonlinear
elements of the kind table, Python-only couplings and the full nonlinear pendulum equations.
A failed integration raises :class:`~tvaopt.errors.SimulationError` with the solver's
message, or with ``errors="nan"`` gives NaN for that design and speed and a False in the
returned mask.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from tvaopt._validate import check_choice, check_positive
from tvaopt.errors import InputError, SimulationError
from tvaopt.model.network import Drivetrain, LinearSystem
from tvaopt.scenario import Scenario
from tvaopt.solvers._expsum import grid_step
from tvaopt.solvers._forcing import harmonics, static_state
from tvaopt.solvers._network import encode
from tvaopt.solvers._rhs import NetworkRHS, network_signals
from tvaopt.solvers.exact import eigen

METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
ERROR_POLICIES = ("raise", "nan")


class _LinearRHS:
    """Right-hand side and signals of one design of a linear network (matrix fast path)."""

    def __init__(self, system: LinearSystem, b: int, rows: list[int], omega: float,
                 scenario: Scenario, x_static: np.ndarray):
        n = system.dof
        self.n, self.omega, self.scenario = n, omega, scenario
        Minv = np.linalg.inv(system.M[b])
        Tm = scenario.engine.mean
        ox, ov, odk, odc, oe, om = system.outputs(rows)
        self.out = (ox[b], ov[b], odk[b], odc[b], oe[b], om[b] * Tm)
        self.z0 = np.concatenate([x_static, np.zeros(n)])
        self.n_states = 0
        # One matrix for a scalar time (every integrator step): [dz; sig] = W [z; u; 1],
        # u = (drive angle, drive rate, engine torque) [rad, rad/s, N m]; dz = (v, M^-1 (-K x
        # - C v + drive_k dphi + drive_c drate + engine Te + (mean_force - engine) Tm)) (Eq. 2)
        K = len(rows)
        self.W = np.zeros((2 * n + K, 2 * n + 4))
        self.W[:n, n:2 * n] = np.eye(n)
        self.W[n:2 * n, :n] = -Minv @ system.K[b]
        self.W[n:2 * n, n:2 * n] = -Minv @ system.C[b]
        self.W[n:2 * n, 2 * n:] = np.column_stack([
            Minv @ system.drive_k[b], Minv @ system.drive_c[b], Minv @ system.engine,
            Minv @ (system.mean_force[b] - system.engine) * Tm])
        ox, ov, odk, odc, oe, om = self.out
        self.W[2 * n:, :2 * n] = np.hstack([ox, ov])
        self.W[2 * n:, 2 * n:] = np.column_stack([odk, odc, oe, om])
        self.u = np.ones(2 * n + 4)

    def __call__(self, t: float, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State derivative (2n,) and the requested signals (K,) at one time ``t`` [s]
        (the integrator's call)."""
        n = self.n
        u = self.u
        u[:2 * n] = z[:2 * n]
        t = float(t)
        u[2 * n:2 * n + 2] = self.scenario.drive.oscillation_at(t, self.omega)
        u[2 * n + 2] = self.scenario.engine.torque_at(t, self.omega)
        out = self.W @ u
        return out[:2 * n], out[2 * n:]

    def signals(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The requested signals (K, N) at times ``t`` (N,) [s] from states ``z`` (2n, N)."""
        n = self.n
        dphi, drate = self.scenario.drive.oscillation(t, self.omega)
        Te = self.scenario.engine.torque(t, self.omega)
        ox, ov, odk, odc, oe, om = self.out
        return (ox @ z[:n] + ov @ z[n:2 * n] + np.multiply.outer(odk, dphi)
                + np.multiply.outer(odc, drate) + np.multiply.outer(oe, Te) + om[:, None])


class _Linear:
    """The linear fast path for a batch: matrices and static states, built once."""

    def __init__(self, model: Drivetrain, p_all: Mapping[str, np.ndarray], scenario: Scenario):
        self.system = model.assemble(p_all)
        self.x_static, self.ok = static_state(self.system, scenario.engine.mean)


def _design_rhs(model: Drivetrain, p_all: Mapping[str, np.ndarray], linear: _Linear | None,
                b: int, omega: float, scenario: Scenario, signals: list[str]) -> Any:
    if linear is not None:
        if not linear.ok[b]:
            raise SimulationError("no static equilibrium: a part held by no spring carries "
                                  "the mean torque")
        system = linear.system
        return _LinearRHS(system, b, system.signal_rows(signals), omega, scenario,
                          linear.x_static[b])
    p = {k: v[b:b + 1] for k, v in p_all.items()}
    return NetworkRHS(model, encode(model, p), p, omega, scenario, signals)


def _integrate(rhs: Any, t_end: float, t_eval: np.ndarray | None, dense: bool, n_sig: int,
               method: str, rtol: float, atol: float, max_step: float) -> Any:
    ns = rhs.z0.size
    y0 = rhs(0.0, rhs.z0)[1]

    def f(t: float, z: np.ndarray) -> np.ndarray:
        dz, sig = rhs(t, z[:ns])
        dev = sig - y0
        return np.concatenate([dz, dev, dev**2]) if n_sig else dz

    z0 = np.concatenate([rhs.z0, np.zeros(2 * n_sig)])
    # A trial stage of a too-long step may overflow: the non-finite derivative makes the
    # integrator reject that step and shorten it; a real blow-up ends in a step-size failure,
    # reported below. (The integrator calls f inside this context.)
    with np.errstate(over="ignore", invalid="ignore"):
        sol = solve_ivp(f, (0.0, t_end), z0, method=method, rtol=rtol, atol=atol,
                        t_eval=t_eval, dense_output=dense, max_step=max_step)
    if not sol.success:
        raise SimulationError(f"solve_ivp ({method}) failed: {sol.message}")
    if not np.all(np.isfinite(sol.y)):
        raise SimulationError(f"solve_ivp ({method}) gave a non-finite state (a torque or a "
                              "state overflowed, or a pendulum left its path)")
    return sol, y0


PEAK_MARGIN = 0.05
"""Every local maximum of the grid within this fraction of (max - min) of the grid maximum is
refined: with 16 grid points per period of the fastest term, a sinusoid's grid maximum is
within 2% of its amplitude of the true one, so no peak outside the margin can be the largest."""


def _peaks(g: np.ndarray) -> np.ndarray:
    """Indices of the grid's local maxima within :data:`PEAK_MARGIN` of its maximum (all of
    them: no cap that could drop the true peak of a beating signal)."""
    left = np.concatenate([[-np.inf], g[:-1]])
    right = np.concatenate([g[1:], [-np.inf]])
    gmax = g.max()
    return np.flatnonzero((g >= left) & (g >= right)
                          & (g >= gmax - PEAK_MARGIN * (gmax - g.min())))


def _extrema(rhs: Any, sol: Any, grid: np.ndarray, k_sig: int) -> tuple[np.ndarray, np.ndarray]:
    """Max and min of each signal: grid search, then bounded refinement on the dense output."""
    ns = rhs.z0.size
    yg = network_signals(rhs, grid, sol.sol(grid)[:ns])
    h = grid[1] - grid[0]
    t0, t1 = grid[0], grid[-1]
    vmax, vmin = np.empty(k_sig), np.empty(k_sig)
    for k in range(k_sig):
        for dest, sign in ((vmax, 1.0), (vmin, -1.0)):
            best = -np.inf
            for i in _peaks(sign * yg[k]):
                res = minimize_scalar(
                    lambda t, k=k, sign=sign: -sign * float(rhs(t, sol.sol(t)[:ns])[1][k]),
                    bounds=(max(grid[i] - h, t0), min(grid[i] + h, t1)), method="bounded",
                    options={"xatol": 1e-12 * max(1.0, t1)})
                best = max(best, sign * yg[k, i], -float(res.fun))
            dest[k] = sign * best
    return vmax, vmin


def _check_options(method: str, rtol: Any, atol: Any, errors: str = "raise") -> None:
    check_choice(method, "method", METHODS)
    check_positive(rtol, "rtol")
    check_positive(atol, "atol")
    check_choice(errors, "errors", ERROR_POLICIES)


def statistics(model: Drivetrain, params: Mapping[str, Any], omega: np.ndarray,
               scenario: Scenario, signals: list[str], extrema: bool, *,
               method: str = "RK45", rtol: float = 1e-5, atol: float = 1e-5,
               max_step: float = np.inf, errors: str = "raise"
               ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Window mean, std and (if ``extrema``) max, min of ``signals``; each (B, S, K).

    Parameters
    ----------
    omega : ndarray (S,)
        Engine speeds [rad/s].
    method, rtol, atol, max_step
        Passed to :func:`scipy.integrate.solve_ivp`.
    errors : {"raise", "nan"}
        Policy for a failed integration (see the module docstring).
    """
    _check_options(method, rtol, atol, errors)
    if scenario.response != "transient":
        raise InputError("response", scenario.response, "'transient' for solver 'ivp' (for a "
                         "settled response use t_start > 0, or solver 'steady')")
    p_all = model.resolve(params)
    B, S, K = next(iter(p_all.values())).shape[0], omega.size, len(signals)
    linear = _Linear(model, p_all, scenario) if model.is_linear and not model.pendulums \
        else None
    lam = None
    if extrema:  # the grid must resolve the fastest mode of the (linearised) system
        lin = model.linearised()
        lin_sys = linear.system if linear is not None else lin.assemble(
            {k: p_all[k] for k in lin.parameter_names}, omega if model.speed_dependent else None)
        lam = eigen(lin_sys)[0].reshape(B, -1)
    t0, t1 = scenario.t_start, scenario.t_end
    keys = ["mean", "std"] + (["max", "min"] if extrema else [])
    out = {k: np.full((B, S, K), np.nan) for k in keys}
    ok = np.ones(B, dtype=bool)
    for b in range(B):
        for s in range(S):
            try:
                rhs = _design_rhs(model, p_all, linear, b, float(omega[s]), scenario, signals)
                if extrema:
                    assert lam is not None
                    forcing = [1j * h.ratio * omega[s] for h in harmonics(scenario)]
                    dt = grid_step(np.concatenate([lam[b], forcing]), scenario.sample_rate)
                    grid = np.linspace(t0, t1, max(3, int(np.ceil((t1 - t0) / dt)) + 1))
                    sol, y0 = _integrate(rhs, t1, None, True, K, method, rtol, atol, max_step)
                    q = sol.sol(np.array([t0, t1]))[rhs.z0.size:]
                    qa, qb = q[:, 0], q[:, 1]
                else:
                    sol, y0 = _integrate(rhs, t1, np.array([t0, t1]), False, K, method, rtol,
                                         atol, max_step)
                    qa, qb = sol.y[rhs.z0.size:, 0], sol.y[rhs.z0.size:, -1]
            except SimulationError as exc:
                if errors == "raise":
                    raise SimulationError(f"design {b} at {omega[s] * 60 / (2 * np.pi):.6g} "
                                          f"rpm: {exc}") from exc
                ok[b] = False
                continue
            T = t1 - t0
            m1 = (qb[:K] - qa[:K]) / T
            m2 = (qb[K:] - qa[K:]) / T
            out["mean"][b, s] = y0 + m1
            out["std"][b, s] = np.sqrt(np.maximum(m2 - m1**2, 0.0))
            if extrema:
                out["max"][b, s], out["min"][b, s] = _extrema(rhs, sol, grid, K)
    return out, ok


def time_series(model: Drivetrain, params: Mapping[str, Any], omega: float, scenario: Scenario,
                t: np.ndarray, signals: list[str], *, method: str = "RK45", rtol: float = 1e-5,
                atol: float = 1e-5, max_step: float = np.inf
                ) -> tuple[np.ndarray, np.ndarray]:
    """States (2n, N) relative to the steady rotation and ``signals`` (K, N) at times ``t``
    (one design, one speed)."""
    _check_options(method, rtol, atol)
    p_all = model.resolve(params)
    linear = _Linear(model, p_all, scenario) if model.is_linear and not model.pendulums \
        else None
    rhs = _design_rhs(model, p_all, linear, 0, float(omega), scenario, signals)
    sol, _ = _integrate(rhs, float(t[-1]), np.asarray(t), False, 0, method, rtol, atol, max_step)
    ns = rhs.z0.size
    n = (ns - rhs.n_states) // 2
    return sol.y[:2 * n], network_signals(rhs, sol.t, sol.y[:ns])
