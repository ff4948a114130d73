"""Per-design curves for the explorer, computed at export with the problem's own solver.

Each design gets its measure against engine speed (one batched :func:`tvaopt.evaluate` over
designs x speeds) and the time histories of the signals of its objectives at one speed
(:func:`tvaopt.simulate`), stored compactly for the page:

* histories as a min/max envelope of ``columns`` time columns (what a plot of that width
  shows of the full-rate signal), quantised to 16 bits over the signal's own range
  (resolution 1.5e-5 of the range), base64;
* curves against speed as float32, base64.
"""

from __future__ import annotations

import base64
from collections.abc import Sequence
from typing import Any

import numpy as np

from tvaopt.errors import SimulationError
from tvaopt.measures import parse_measure
from tvaopt.model.excitation import rpm_to_rad_s
from tvaopt.solvers import evaluate, simulate

__all__ = ["SWEEP_SPEEDS", "encode_f32", "envelope", "history_signals", "quantise",
           "speed_curves", "time_histories"]

SWEEP_SPEEDS = np.arange(600.0, 2000.0 + 1e-9, 50.0)
"""Engine speeds [rpm] of the per-design curves: 600-2000 rpm (the paper's range)."""


def encode_f32(values: Any) -> str:
    """Little-endian float32, base64 (NaN kept: a failed simulation)."""
    return base64.b64encode(np.asarray(values, dtype="<f4").tobytes()).decode("ascii")


def quantise(values: np.ndarray) -> dict[str, Any]:
    """16-bit quantisation over ``[lo, hi]``: ``{"lo", "hi", "q"}`` with ``q`` base64 int16;
    value = lo + (q + 32767) / 65534 * (hi - lo)."""
    v = np.asarray(values, dtype=float)
    lo, hi = float(np.min(v)), float(np.max(v))
    span = hi - lo if hi > lo else 1.0
    q = np.round((v - lo) / span * 65534.0) - 32767.0
    return {"lo": lo, "hi": hi,
            "q": base64.b64encode(q.astype("<i2").tobytes()).decode("ascii")}


def envelope(y: np.ndarray, columns: int) -> np.ndarray:
    """Min and max of ``y`` in each of at most ``columns`` equal time columns, in the order
    they occur, interleaved: shape (2 * k,) for k columns (the signal itself when it is
    shorter). Column ``i`` covers the samples ``[i p, (i + 1) p)``, ``p = ceil(n / columns)``."""
    y = np.asarray(y, dtype=float)
    if y.size <= 2 * columns:
        return y
    per = -(-y.size // columns)
    columns = -(-y.size // per)  # columns of ``per`` samples (the last one padded)
    pad = np.pad(y, (0, per * columns - y.size), mode="edge").reshape(columns, per)
    i_min, i_max = pad.argmin(axis=1), pad.argmax(axis=1)
    lo, hi = pad.min(axis=1), pad.max(axis=1)
    first_min = i_min <= i_max
    a = np.where(first_min, lo, hi)
    b = np.where(first_min, hi, lo)
    return np.column_stack([a, b]).ravel()


def history_signals(problem: Any) -> list[str]:
    """Signals of the problem's objectives (``std_Tg, std_Tf`` -> ``Tg, Tf``), in order."""
    sig = [parse_measure(m, problem.model).signal for m in problem.objective_measures]
    return list(dict.fromkeys(sig))


def speed_curves(problem: Any, X: np.ndarray, measure: str,
                 speeds: np.ndarray = SWEEP_SPEEDS) -> np.ndarray:
    """``measure`` of every design at every speed, (n, S); NaN where a design fails."""
    vals, _ = evaluate(problem.model, problem.decode(X), speeds, [measure],
                       scenario=problem.spec.scenario, solver=problem.spec.solver,
                       errors="nan", **problem.solver_options)
    return vals[measure]


def _exact_series(problem: Any, params: dict[str, np.ndarray], speed: float,
                  signals: Sequence[str]) -> tuple[np.ndarray, np.ndarray] | None:
    """``signals`` (B, K, N) of every design at once, and ok (B,), when the problem's solver
    is the exact one (what :func:`tvaopt.simulate` gives design by design: the same
    closed form on the same grid); ``None`` for other solvers."""
    from tvaopt.solvers import exact
    scen, model = problem.spec.scenario, problem.model
    if problem.spec.solver != "exact" or scen.response != "transient":
        return None
    omega = float(rpm_to_rad_s(speed))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        system = model.assemble(params, np.array([omega]))
        rows = system.signal_rows([model.canonical_signal(s) for s in signals])
        return exact.signal_series(system, omega, scen, scen.time_grid(), rows)


def time_histories(problem: Any, X: np.ndarray, speed: float, signals: Sequence[str],
                   columns: int) -> list[list[dict[str, Any]] | None]:
    """Envelopes of ``signals`` of each design at ``speed`` [rpm] (None where the solver
    fails), on the default time grid of the problem's scenario.

    With the exact solver all designs are computed in one batch (the explorer of the paper
    run took 3 s design by design); otherwise one :func:`tvaopt.simulate` per design.
    """
    params = problem.decode(X)
    batch = _exact_series(problem, params, speed, signals)
    out: list[list[dict[str, Any]] | None] = []
    for i in range(X.shape[0]):
        if batch is not None:
            y, ok = batch[0][i], bool(batch[1][i])
            if not ok:  # what simulate raises for: a defective eigenbasis
                out.append(None)
                continue
            series = dict(zip(signals, y, strict=True))
        else:
            one = {k: v[i] for k, v in params.items()}
            try:
                series = simulate(problem.model, one, speed, scenario=problem.spec.scenario,
                                  solver=problem.spec.solver, signals=list(signals),
                                  **problem.solver_options).signals
            except SimulationError:  # documented: a design the solver rejects shows no history
                out.append(None)
                continue
        if not all(np.all(np.isfinite(series[s])) for s in signals):
            out.append(None)  # documented like a failure: no history rather than NaN
            continue
        out.append([quantise(envelope(series[s], columns)) for s in signals])
    return out
