"""The explorer's data: panels -> one JSON-ready dict that the page's script reads.

Layout (all numbers in SI units, speeds in rpm)::

    {"title", "version", "sweep": {"speeds"},
     "panels": [{"key", "title", "problem", "kind", "x", "y", "vars", "parameters",
                 "sweep": {"measure", "label"},
                 "history": {"speed", "note", "t_end", "signals"},
                 "fronts": [{"label", "file", "n_total", "all_x", "all_y", "designs"}]}],
     "designs": [{"id", "panel", "front", "row", "name", "X", "F", "sweep", "hist"}]}

``row`` is the design's row in its front CSV (``None`` for a named design of the problem
file, which is re-scored on the front's problem); ``all_x``/``all_y`` hold every design of the
front (float32, base64) for context, ``designs`` the ids of those with curves.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from tvaopt import __version__
from tvaopt._plot_common import measure_label
from tvaopt.explorer.collect import FrontData, Panel, named_for_front
from tvaopt.explorer.curves import (
    SWEEP_SPEEDS,
    encode_f32,
    history_signals,
    speed_curves,
    time_histories,
)
from tvaopt.explorer.selection import knee_index, spread_indices
from tvaopt.measures import unit_of

__all__ = ["explorer_data"]


def _axis(p: Any, j: int) -> dict[str, Any]:
    name, unit = p.objective_names[j], p.objective_units[j]
    return {"name": name, "unit": unit,
            "label": measure_label(name, unit, style="html", integral=p.spec.kind == "range")}


def _history_speed(front: FrontData, nominal_curve: np.ndarray | None) -> tuple[float, str]:
    """The speed of the time histories: the front's own speed, or for a speed-range front the
    speed where the nominal design's curve peaks (its worst case)."""
    if front.speed is not None:
        return float(front.speed), f"at {front.speed:g} rpm, the front's speed"
    p = front.problem
    if nominal_curve is not None and np.any(np.isfinite(nominal_curve)):
        s = float(SWEEP_SPEEDS[int(np.nanargmax(nominal_curve))])
        return s, f"at {s:g} rpm, where the nominal design's curve peaks"
    s = float(np.median(p.speeds))
    return s, f"at {s:g} rpm, the middle of the speed range"


def _front_designs(front: FrontData, max_designs: int) -> tuple[np.ndarray, list[int | None],
                                                                list[str | None]]:
    """X rows, CSV rows and names of the designs with curves: the spread designs, the knee
    and the problem's named designs for this front."""
    rows = list(spread_indices(front.F, max_designs)) if len(front.F) else []
    if len(front.F) and (k := knee_index(front.F)) not in rows:
        rows.append(k)
    p = front.problem
    named = named_for_front(p.named_designs, front.speed)
    X = np.vstack([front.X[rows]] + [p.design_vector(v)[None] for v in named.values()]) \
        if rows or named else np.empty((0, p.n_var))
    return X, [int(r) for r in rows] + [None] * len(named), [None] * len(rows) + list(named)


def explorer_data(panels: Sequence[Panel], *, max_designs: int = 40, columns: int = 300,
                  title: str = "tvaopt front explorer") -> dict[str, Any]:
    """Everything the page shows, with the curves of each shown design computed now.

    Parameters
    ----------
    panels : sequence of Panel
        From :func:`tvaopt.explorer.collect.panels_of_run` or ``panels_of_study``.
    max_designs : int
        Designs with curves per front, evenly spread along it (plus its knee and the named
        designs); every design of the front is still drawn.
    columns : int
        Time columns of the history envelopes.
    """
    out_panels, designs = [], []
    for panel in panels:
        if not panel.fronts:
            continue
        p0 = panel.fronts[0].problem
        measure = p0.objective_measures[0]  # its curve against speed, per design
        jp = {"key": panel.key, "title": panel.title, "problem": panel.problem_name,
              "kind": p0.spec.kind, "x": _axis(p0, 0), "y": _axis(p0, min(1, p0.n_obj - 1)),
              "objectives": [_axis(p0, j) for j in range(p0.n_obj)],
              "vars": [{"name": n, "unit": u, "lo": float(lo), "hi": float(hi)}
                       for n, u, lo, hi in zip(p0.var_names, p0.var_units, p0.xl, p0.xu,
                                               strict=True)],
              "parameters": {k: float(v) for k, v in p0.spec.parameters.items()},
              "sweep": {"measure": measure,
                        "label": measure_label(measure, unit_of(measure), style="html")},
              "fronts": []}
        signals = history_signals(p0)
        scen = p0.spec.scenario
        jp["history"] = {"t_start": 0.0, "t_end": scen.t_end, "columns": columns,
                         "n_samples": scen.time_grid().size,
                         "signals": [{"name": s, "unit": unit_of(s),
                                      "label": measure_label(s, unit_of(s), style="html")}
                                     for s in signals]}
        nominal = None
        if "nominal" in p0.named_designs:
            nominal = speed_curves(p0, p0.design_vector("nominal")[None], measure)[0]
        for fi, front in enumerate(panel.fronts):
            p = front.problem
            X, rows, names = _front_designs(front, max_designs)
            n_csv = sum(r is not None for r in rows)
            F = np.vstack([front.F[rows[:n_csv]]]
                          + ([p.measure(X[n_csv:], p.objective_names)] if len(X) > n_csv
                             else []))
            speed, note = _history_speed(front, nominal)
            curves = speed_curves(p, X, measure) if len(X) else np.empty((0, 0))
            hists = time_histories(p, X, speed, signals, columns) if len(X) else []
            ids = []
            for i in range(len(X)):
                ids.append(len(designs))
                designs.append({"id": len(designs), "panel": len(out_panels), "front": fi,
                                "row": rows[i], "name": names[i],
                                "X": [float(v) for v in X[i]], "F": [float(v) for v in F[i]],
                                "sweep": encode_f32(curves[i]), "hist": hists[i]})
            jy = min(1, p.n_obj - 1)
            jp["fronts"].append({"label": front.label, "file": front.file,
                                 "n_total": len(front.F), "speed": front.speed,
                                 "history_speed": speed, "history_note": note,
                                 "all_x": encode_f32(front.F[:, 0]),
                                 "all_y": encode_f32(front.F[:, jy]), "designs": ids})
        out_panels.append(jp)
    return {"title": title, "version": __version__, "panels": out_panels, "designs": designs,
            "sweep": {"speeds": [float(s) for s in SWEEP_SPEEDS]}}
