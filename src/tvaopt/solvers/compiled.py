"""The ``compiled`` solver: any network, integrated by a numba-compiled Dormand-Prince 5(4).

One compiled call evaluates a whole batch of designs x speeds, rows spread over the cores
(:func:`tvaopt.solvers._threads.run_rows`; ``numba.set_num_threads`` limits them). Each row
starts at static equilibrium, integrates the nonlinear equations of motion
(:mod:`tvaopt.solvers._compiled_rhs`: couplings with the elements of the kind table, gear
ratios, road load, the full nonlinear pendulums) with the embedded pair, step-size control
and dense output of :class:`scipy.integrate.RK45` (:mod:`tvaopt.solvers._dopri`), and gives
the window mean and standard deviation in continuous time (quadrature states) and the
extrema refined on the dense output (:mod:`tvaopt.solvers._compiled_rows`).

Tolerances: the defaults (:data:`DEFAULT_RTOL`, :data:`DEFAULT_ATOL`) keep std and ptp of
every signal within 1e-6 relative of ``solve_ivp`` DOP853 at rtol 1e-10
(``tests/test_compiled_agreement.py``). A failed row (no static equilibrium, a step-size
collapse, a non-finite state, more than ``max_steps`` steps) raises
:class:`~tvaopt.errors.SimulationError`, or with ``errors="nan"`` gives NaN and a False in
the returned mask. Python-only couplings (:attr:`~tvaopt.model.couplings.Coupling.
python_only`) cannot be compiled: use solver ``ivp``.

Threads: contiguous ranges of a batch's rows run on Python threads (the kernel releases
the GIL; ``numba.set_num_threads`` sets how many), and calls from several Python threads run
at once (see :mod:`tvaopt.solvers._threads`).

Compilation: the kernels are cached on disk by numba (first call in a fresh environment
about a minute, later processes load them in about a second). The cache key covers every
source file whose code the kernels inline (the kind table's torque functions, the pendulum
paths, the right-hand side, the integrator), so editing a kind recompiles. The parts in
:mod:`~tvaopt.solvers._compiled_rhs`, :mod:`~tvaopt.solvers._compiled_rows` and
:mod:`~tvaopt.solvers._dopri` have no disk cache of their own: numba checks a cached
function against its own file only, so a cached part would be loaded stale after an edit of
another file it calls. Every other numba function of tvaopt is cached (no process compiles
what it could load); ``tests/test_kernels.py`` checks both rules.
"""

from __future__ import annotations

import hashlib
import inspect
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
from numba import njit

from tvaopt._validate import check_choice, check_positive
from tvaopt.errors import InputError, SimulationError
from tvaopt.model import pendulums
from tvaopt.model.kinds import KINDS
from tvaopt.model.network import Drivetrain
from tvaopt.scenario import Scenario
from tvaopt.solvers import _compiled_rhs, _compiled_rows, _dopri, _network
from tvaopt.solvers._compiled_rhs import pack
from tvaopt.solvers._compiled_rows import integrate_row, series_row
from tvaopt.solvers._network import encode, signal_codes
from tvaopt.solvers._threads import run_rows

DEFAULT_RTOL = 1e-9
DEFAULT_ATOL = 1e-11
DEFAULT_MAX_STEPS = 1_000_000
MIN_RTOL = 100 * np.finfo(float).eps
ERROR_POLICIES = ("raise", "nan")
POINTS_PER_PERIOD = 16
MESSAGES = {
    _dopri.STATIC_FAILED: "no static equilibrium (Newton on the coupling torques did not "
                          "converge: a part held by no spring carries the mean torque)",
    _dopri.TOO_SMALL_STEP: "Dormand-Prince 5(4) failed: required step size is less than "
                           "spacing between numbers (step-size collapse)",
    _dopri.NOT_FINITE: "the state became non-finite (a torque or a state overflowed, or a "
                       "pendulum left its path)",
    _dopri.TOO_MANY_STEPS: "more than max_steps integration steps",
}


def kernel_sources() -> list[str]:
    """Every source file whose compiled code the kernels inline (numba's own cache checks
    only the file of the function it caches)."""
    files = {inspect.getsourcefile(getattr(k.torque, "py_func", k.torque))
             for k in KINDS.values()}
    files |= {inspect.getsourcefile(m) for m in (pendulums, _compiled_rhs, _compiled_rows,
                                                  _dopri, _network)}
    return sorted(str(f) for f in files)


def _sources_digest() -> str:
    h = hashlib.sha256()
    for name in kernel_sources():
        h.update(Path(name).read_bytes())
    return h.hexdigest()


@cache
def kernels() -> tuple[Any, Any]:
    """The compiled batch and time-series kernels (closures over the sources digest, so
    numba's on-disk cache is keyed on every file they inline)."""
    digest = _sources_digest()

    @njit(cache=True, nogil=True, error_model="numpy")
    def batch(lo, hi, omegas, iv, fvals, sc, t0, t1, dt_grid, extrema, rtol, atol, max_step,
              max_steps, mean, std, vmax, vmin, status):  # pragma: no cover - compiled
        """Rows ``lo`` to ``hi - 1`` (row ``b * S + s``: design ``b`` at speed ``s``) into
        ``mean, std, vmax, vmin`` (R, K) and ``status`` (R,)."""
        assert len(digest) > 0
        S = omegas.size
        for r in range(lo, hi):
            b = r // S
            # private copies: threads never share an array inside the integration
            status[r] = integrate_row(omegas[r - b * S], iv.copy(), fvals[b].copy(), sc.copy(),
                                      t0, t1, dt_grid[r], extrema, rtol, atol, max_step,
                                      max_steps, mean[r], std[r], vmax[r], vmin[r])

    @njit(cache=True, error_model="numpy")
    def series(omega, iv, fvals, sc, t_eval, rtol, atol, max_step, max_steps, out_z,
               out_sig):  # pragma: no cover - compiled
        assert len(digest) > 0
        return series_row(omega, iv, fvals[0].copy(), sc, t_eval, rtol, atol, max_step,
                          max_steps, out_z, out_sig)

    return batch, series


@cache
def probes() -> SimpleNamespace:
    """The right-hand side's and the integrator's parts as entry points for calls from
    Python (tests, benchmarks), cached on disk like :func:`kernels`.

    The parts themselves (``_compiled_rhs.rhs``, ``_dopri.f``, ``_dopri.initial_step``,
    ``_dopri.step``, ``_compiled_rhs._static_residual`` and ``_tangent``) are not cached
    (numba would not see an edit of a file they inline), so a call from Python compiles
    them anew in every process: 5-12 s each, most of the fast suite's compiling. These
    forward to them unchanged (same arguments, same numbers) and load from numba's cache in
    a fraction of a second.

    Returns
    -------
    types.SimpleNamespace
        ``rhs``, ``f``, ``initial_step``, ``step``, ``static_residual``, ``tangent``, with
        the arguments of the functions they forward to.
    """
    digest = _sources_digest()

    @njit(cache=True, error_model="numpy")
    def rhs(t, z, omega, iv, fv, sc, w, dz, d0, sig):  # pragma: no cover - compiled
        assert len(digest) > 0
        _compiled_rhs.rhs(t, z, omega, iv, fv, sc, w, dz, d0, sig)

    @njit(cache=True, error_model="numpy")
    def f(t, z, dz, d0, omega, iv, fv, sc, w, y0, sig, nsys, nq):  # pragma: no cover
        assert len(digest) > 0
        _dopri.f(t, z, dz, d0, omega, iv, fv, sc, w, y0, sig, nsys, nq)

    @njit(cache=True, error_model="numpy")
    def initial_step(t, z, f0, t_bound, max_step, rtol, atol, tmp, f1, omega, iv, fv, sc,
                     w, y0, sig, nsys, nq):  # pragma: no cover - compiled
        assert len(digest) > 0
        return _dopri.initial_step(t, z, f0, t_bound, max_step, rtol, atol, tmp, f1, omega,
                                   iv, fv, sc, w, y0, sig, nsys, nq)

    @njit(cache=True, error_model="numpy")
    def step(t, t_bound, z, K, znew, h_abs, rtol, atol, max_step, omega, iv, fv, sc, w,
             y0, sig, nsys, nq):  # pragma: no cover - compiled
        assert len(digest) > 0
        return _dopri.step(t, t_bound, z, K, znew, h_abs, rtol, atol, max_step, omega, iv,
                           fv, sc, w, y0, sig, nsys, nq)

    @njit(cache=True, error_model="numpy")
    def static_residual(x, omega, iv, fv, sc, w, r):  # pragma: no cover - compiled
        assert len(digest) > 0
        return _compiled_rhs._static_residual(x, omega, iv, fv, sc, w, r)

    @njit(cache=True, error_model="numpy")
    def tangent(x, omega, iv, fv, w):  # pragma: no cover - compiled
        assert len(digest) > 0
        return _compiled_rhs._tangent(x, omega, iv, fv, w)

    return SimpleNamespace(rhs=rhs, f=f, initial_step=initial_step, step=step,
                           static_residual=static_residual, tangent=tangent)


def check_compilable(model: Drivetrain) -> None:
    """Raise :class:`InputError` for a coupling whose torque exists only in Python."""
    for c in model.couplings:
        if c.python_only:
            raise InputError(f"couplings.{c.name}", type(c).__name__,
                             "a coupling made of the kind table's elements for solver "
                             "'compiled' (its torque is Python-only: use solver 'ivp')",
                             where=f"model {model.name}")


def check_options(rtol: Any, atol: Any, max_step: Any, max_steps: Any,
                  errors: str = "raise") -> None:
    """Raise :class:`InputError` for an option the solver cannot use."""
    check_positive(rtol, "rtol")
    if rtol < MIN_RTOL:
        raise InputError("rtol", rtol, f"a relative tolerance >= {MIN_RTOL:.3g} (100 machine "
                         "epsilons: below it the error control cannot be met)")
    check_positive(atol, "atol")
    if isinstance(max_step, bool) or not isinstance(max_step, int | float | np.number) \
            or not max_step > 0:
        raise InputError("max_step", max_step, "a step length > 0 [s] (inf: no limit)")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) \
            or max_steps < 1:
        raise InputError("max_steps", max_steps, "an integer >= 1")
    check_choice(errors, "errors", ERROR_POLICIES)


def _grid_steps(model: Drivetrain, p: Mapping[str, np.ndarray], omega: np.ndarray,
                scenario: Scenario) -> np.ndarray:
    """Sampling step [s] for the extrema of each row (design x speed): at most
    ``1/sample_rate`` and 1/16 of the period of the fastest linearised mode or forcing."""
    lin = model.linearised()
    names = lin.parameter_names
    sys_ = lin.assemble({k: p[k] for k in names}, omega if lin.speed_dependent else None)
    rate = np.max(np.abs(np.linalg.eigvals(sys_.state_matrix())), axis=1)
    B, S = next(iter(p.values())).shape[0], omega.size
    rate = rate.reshape(B, S) if lin.speed_dependent else np.repeat(rate[:, None], S, 1)
    orders = [o.order for o in scenario.engine.orders]
    if scenario.drive.amplitude != 0.0:
        orders.append(scenario.drive.frequency_ratio)
    rate = np.maximum(rate, max(orders) * omega[None, :])
    return np.minimum(1.0 / scenario.sample_rate,
                      2 * np.pi / (POINTS_PER_PERIOD * np.maximum(rate, 1e-300))).ravel()


def _prepared(model: Drivetrain, params: Mapping[str, Any], scenario: Scenario,
              signals: list[str]) -> tuple[dict[str, np.ndarray], Any, Any, Any]:
    check_compilable(model)
    if scenario.response != "transient":
        raise InputError("response", scenario.response, "'transient' for solver 'compiled' "
                         "(for a settled response use t_start > 0, or solver 'steady')")
    p = model.resolve(params)
    codes, idx = signal_codes(model, signals)
    iv, fv, sc = pack(encode(model, p), scenario, codes, idx)
    return p, iv, fv, sc


def statistics(model: Drivetrain, params: Mapping[str, Any], omega: np.ndarray,
               scenario: Scenario, signals: list[str], extrema: bool, *,
               rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
               max_step: float = np.inf, max_steps: int = DEFAULT_MAX_STEPS,
               errors: str = "raise") -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Window mean, std and (if ``extrema``) max, min of ``signals``, each (B, S, K), and
    the mask of designs that succeeded at every speed (B,).

    Parameters
    ----------
    omega : ndarray (S,)
        Engine speeds [rad/s].
    rtol, atol : float
        Tolerances of the error control (module docstring).
    max_step : float
        Longest step [s].
    max_steps : int
        Steps per row before giving up.
    errors : {"raise", "nan"}
        Policy for a failed row.
    """
    check_options(rtol, atol, max_step, max_steps, errors)
    p, iv, fv, sc = _prepared(model, params, scenario, signals)
    B, S, K = next(iter(p.values())).shape[0], omega.size, len(signals)
    dt = _grid_steps(model, p, omega, scenario) if extrema else np.ones(B * S)
    batch, _ = kernels()
    R = B * S
    mean, std = np.full((R, K), np.nan), np.full((R, K), np.nan)
    vmax, vmin = np.full((R, K), np.nan), np.full((R, K), np.nan)
    status = np.zeros(R, dtype=np.int64)
    run_rows(batch, R, np.ascontiguousarray(omega, dtype=float), iv, fv, sc,
             float(scenario.t_start), float(scenario.t_end), np.ascontiguousarray(dt, float),
             bool(extrema), float(rtol), float(atol), float(max_step), int(max_steps), mean,
             std, vmax, vmin, status)
    failed = status != _dopri.OK
    if failed.any() and errors == "raise":
        r = int(np.flatnonzero(failed)[0])
        b, s = divmod(r, S)
        raise SimulationError(f"design {b} at {omega[s] * 60 / (2 * np.pi):.6g} rpm: "
                              f"{MESSAGES[int(status[r])]}")
    out = {"mean": mean, "std": std}
    if extrema:
        out.update(max=vmax, min=vmin)
    out = {k: v.reshape(B, S, K) for k, v in out.items()}
    ok = ~failed.reshape(B, S).any(axis=1)
    for v in out.values():
        v[~ok] = np.nan
    return out, ok


def time_series(model: Drivetrain, params: Mapping[str, Any], omega: float,
                scenario: Scenario, t: np.ndarray, signals: list[str], *,
                rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
                max_step: float = np.inf, max_steps: int = DEFAULT_MAX_STEPS
                ) -> tuple[np.ndarray, np.ndarray]:
    """States (2n, N) relative to the steady rotation and ``signals`` (K, N) at times ``t``
    (one design, one speed)."""
    check_options(rtol, atol, max_step, max_steps)
    _, iv, fv, sc = _prepared(model, params, scenario, signals)
    n = len(model.dof_names)
    t = np.ascontiguousarray(t, dtype=float)
    out_z, out_sig = np.empty((t.size, 2 * n)), np.empty((t.size, len(signals)))
    _, series = kernels()
    status = series(float(omega), iv, fv, sc, t, float(rtol), float(atol), float(max_step),
                    int(max_steps), out_z, out_sig)
    if status != _dopri.OK:
        raise SimulationError(f"at {omega * 60 / (2 * np.pi):.6g} rpm: {MESSAGES[status]}")
    return out_z.T, out_sig.T
