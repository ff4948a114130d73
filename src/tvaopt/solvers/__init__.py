"""Solvers behind one interface, chosen by name.

``"exact"``
    Closed-form LTI response (:mod:`.exact`); vectorised over designs x speeds.
``"compiled"``
    A numba-compiled Dormand-Prince 5(4) (:mod:`.compiled`); any network made of the kind
    table's couplings, a whole batch of designs x speeds in one call.
``"ivp"``
    :func:`scipy.integrate.solve_ivp` (:mod:`.ivp`); any coupling, linear or not (also
    Python-only couplings); the reference for the compiled solver.
``"steady"``
    Periodic steady state by frequency response (:mod:`.steady`).

:func:`evaluate` gives measures for a batch of designs x speeds; :func:`simulate` gives the time
response of one design at one speed; :func:`tvaopt.solvers.modal.modal_analysis` the modes.
A solver never imports a problem or a study.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from tvaopt._validate import check_choice
from tvaopt.errors import InputError, SimulationError, pop_options
from tvaopt.measures import combine, parse_measure
from tvaopt.model.excitation import check_speeds, rpm_to_rad_s
from tvaopt.model.network import Drivetrain
from tvaopt.scenario import Scenario
from tvaopt.solvers import compiled, exact, ivp, steady
from tvaopt.solvers.modal import ModalResult, modal_analysis
from tvaopt.solvers.result import SimulationResult

SOLVERS = ("exact", "compiled", "ivp", "steady")
NONLINEAR_SOLVERS = ("compiled", "ivp")
"""Solvers that integrate nonlinear networks (couplings with elements, full pendulums)."""
IVP_OPTIONS = ("method", "rtol", "atol", "max_step", "errors")
COMPILED_OPTIONS = ("rtol", "atol", "max_step", "max_steps", "errors")
CLOSED_FORM_OPTIONS = ("errors",)

__all__ = ["NONLINEAR_SOLVERS", "SOLVERS", "ModalResult", "SimulationResult", "evaluate",
           "modal_analysis", "simulate"]


def _closed_form(solver: str, scenario: Scenario):
    if solver == "steady" or scenario.response == "steady":
        return steady
    return exact


def assemble_for_speeds(model: Drivetrain, params: Mapping[str, Any], omega: np.ndarray
                        ) -> tuple[Any, np.ndarray]:
    """The linear system of ``params`` for engine speeds ``omega`` (S,) [rad/s], and the
    speeds in the layout the closed-form solvers take: ``(1, S)`` for a network whose matrices
    do not depend on the speed, else ``(B*S, 1)`` (pendulums: one row per design and speed,
    rows b*S + s)."""
    if not model.speed_dependent:
        return model.assemble(params), omega[None, :]
    system = model.assemble(params, omega)
    assert system.omega is not None
    return system, system.omega[:, None]


def _closed_form_statistics(model: Drivetrain, params: Mapping[str, Any], omega: np.ndarray,
                            scenario: Scenario, signals: list[str], extrema: bool, solver: str
                            ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Statistics (B, S, K) and ok (B,) from the exact or steady solver.

    A speed-dependent network (pendulums) is assembled per design and speed: each of its
    B*S rows is solved at its own speed, then reshaped.
    """
    mod = _closed_form(solver, scenario)
    # (bad input is an InputError from model.assemble, which resolves params before numerics)
    # Designs far outside any bounds can overflow (matrices, eigenvectors): such a design
    # gets non-finite numbers, which the mask below turns into a failed design.
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        system, w = assemble_for_speeds(model, params, omega)
        stats, ok = mod.statistics(system, w, scenario, system.signal_rows(signals), extrema)
        if model.speed_dependent:
            B, S = system.batch // omega.size, omega.size
            stats = {k: v.reshape(B, S, -1) for k, v in stats.items()}
            ok = ok.reshape(B, S).all(axis=1)
    for v in stats.values():
        ok = ok & np.all(np.isfinite(v), axis=(1, 2))
    return stats, ok


def evaluate(model: Drivetrain, params: Mapping[str, Any], speeds_rpm: Any,
             measures: Sequence[str], scenario: Scenario | None = None, solver: str = "exact",
             **options: Any) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Measures of a batch of designs at several engine speeds.

    Parameters
    ----------
    model : Drivetrain
        The drivetrain.
    params : mapping
        Parameter values by name, scalars or 1-D arrays of a common length B.
    speeds_rpm : float or array (S,)
        Engine speeds [rpm], > 0.
    measures : sequence of str
        Measure names (:mod:`tvaopt.measures`), e.g. ``["std_Tg", "ptp_twist"]``.
    scenario : Scenario, optional
        Loads, response and window (default :class:`~tvaopt.scenario.Scenario`).
    solver : {"exact", "compiled", "ivp", "steady"}
        ``"exact"`` with ``scenario.response == "steady"`` is the same as ``"steady"``.
    **options
        ``ivp``: method, rtol, atol, max_step, errors; ``compiled``: rtol, atol, max_step,
        max_steps, errors; ``exact``/``steady``: errors.
        ``errors="raise"`` (default) raises :class:`~tvaopt.errors.SimulationError` on a
        numerical failure; ``errors="nan"`` gives NaN for the failed designs instead.

    Returns
    -------
    values : dict of str to ndarray (B, S)
        One array per measure.
    ok : ndarray of bool (B,)
        False where a design failed numerically (only with ``errors="nan"``).
    """
    check_choice(solver, "solver", SOLVERS)
    scenario = Scenario() if scenario is None else scenario
    speeds = check_speeds(speeds_rpm)
    omega = rpm_to_rad_s(speeds)
    if isinstance(measures, str) or not isinstance(measures, Sequence):
        raise InputError("measures", measures, "a list of measure names, e.g. [\"std_Tg\"]")
    parsed = [parse_measure(m, model) for m in measures]
    if not parsed:
        raise InputError("measures", list(measures), "at least one measure name")
    signals = list(dict.fromkeys(m.signal for m in parsed))
    extrema = any(m.needs_extrema for m in parsed)
    opts = dict(options)
    if solver in ("ivp", "compiled"):
        pop_options(opts, IVP_OPTIONS if solver == "ivp" else COMPILED_OPTIONS,
                    where=f"solver {solver}")
        canon = [model.canonical_signal(s) for s in signals]
        mod = ivp if solver == "ivp" else compiled
        stats, ok = mod.statistics(model, params, omega, scenario, canon, extrema, **opts)
    else:
        pop_options(opts, CLOSED_FORM_OPTIONS, where=f"solver {solver}")
        errors = check_choice(opts.get("errors", "raise"), "errors", ("raise", "nan"))
        if solver == "steady" and scenario.response != "steady":
            scenario = scenario.with_(response="steady")
        stats, ok = _closed_form_statistics(model, params, omega, scenario, signals, extrema,
                                            solver)
        if not ok.all():
            if errors == "raise":
                bad = int(np.flatnonzero(~ok)[0])
                raise SimulationError(
                    f"{solver} solver: design {bad} has no accurate closed-form response (no "
                    "static equilibrium, an undamped resonance, damping at critical so that "
                    "the eigenbasis is defective, or eigenvalues so spread that the closed form "
                    "would be off by more than 1e-9); use solver 'compiled' or 'ivp', or "
                    "errors='nan'")
            for v in stats.values():
                v[~ok] = np.nan
    values = {}
    for m in parsed:
        k = signals.index(m.signal)
        values[m.name] = combine(m.stat, {key: v[..., k] for key, v in stats.items()})
    return values, ok


def _output_times(t: Any) -> np.ndarray:
    """``t`` as a float array, or an InputError naming the first thing wrong with it."""
    allowed = "a 1-D increasing array of at least 2 finite times >= 0 [s]"
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise InputError("t", t, allowed) from None
    if t.ndim != 1:
        raise InputError("t", f"an array of shape {t.shape}", allowed)
    if t.size < 2:
        raise InputError("t", t.tolist(), allowed)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(f"t[{bad[0]}]", float(t[bad[0]]), allowed)
    if t[0] < 0:
        raise InputError("t[0]", float(t[0]), allowed)
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise InputError(f"t[{i}]", float(t[i]), f"{allowed}: a time after t[{i - 1}] = "
                         f"{float(t[i - 1])!r}")
    return t


def simulate(model: Drivetrain, params: Mapping[str, Any], speed_rpm: float,
             scenario: Scenario | None = None, solver: str = "exact",
             signals: Sequence[str] | None = None, t: np.ndarray | None = None,
             **options: Any) -> SimulationResult:
    """Time response of one design at one engine speed.

    Parameters
    ----------
    speed_rpm : float
        Engine speed [rpm] (one).
    t : array, optional
        Output times [s]; default the uniform grid of ``scenario.sample_rate`` over
        ``[0, t_end]``.
    signals : sequence of str, optional
        Signals to return (default all of the model's; an empty list: the states alone).
    **options
        ``ivp`` options (method, rtol, atol, max_step); ``compiled`` options (rtol, atol,
        max_step, max_steps).

    Returns
    -------
    SimulationResult
    """
    check_choice(solver, "solver", SOLVERS)
    scenario = Scenario() if scenario is None else scenario
    if np.ndim(speed_rpm) != 0 and np.size(speed_rpm) != 1:
        shown = f"an array of shape {np.shape(speed_rpm)}" if np.ndim(speed_rpm) > 1 \
            else speed_rpm  # one line: a 2-D array's repr spans several
        raise InputError("speed_rpm", shown, "one engine speed [rpm] for simulate() (use "
                         "evaluate() for several)")
    speed = float(check_speeds(speed_rpm, "speed_rpm")[0])
    omega = float(rpm_to_rad_s(speed))
    p = model.resolve(params)
    if next(iter(p.values())).shape[0] != 1:
        raise InputError("params", "a batch", "one design for simulate()")
    if t is None:
        t = scenario.time_grid()
    t = _output_times(t)
    names = list(model.signal_names if signals is None else signals)
    for sig in names:
        model.canonical_signal(sig)
    canon = [model.canonical_signal(sig) for sig in names]
    opts = dict(options)
    if solver in ("ivp", "compiled"):
        known = IVP_OPTIONS if solver == "ivp" else COMPILED_OPTIONS
        pop_options(opts, known[:-1], where=f"solver {solver}")
        mod = ivp if solver == "ivp" else compiled
        z, sig = mod.time_series(model, p, omega, scenario, t, canon, **opts)
    else:
        pop_options(opts, (), where=f"solver {solver}")
        system = model.assemble(p, np.array([omega]))
        z, sig = _closed_form(solver, scenario).time_series(system, omega, scenario, t,
                                                            system.signal_rows(canon))
    n = len(model.dof_names)
    factors = model.speed_factors(p)
    mean_speeds = np.array([float(factors[i][0]) * omega for i in model.inertia_names]
                           + [0.0] * len(model.pendulums))
    return SimulationResult(t=t, x=z[:n], v=z[n:2 * n], signals=dict(zip(names, sig, strict=True)),
                            inertia_names=model.dof_names, mean_speeds=mean_speeds,
                            speed_rpm=speed, solver=solver, info=opts)
