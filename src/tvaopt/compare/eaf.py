"""Empirical attainment functions (EAF) of repeated runs, via moocore.

The EAF of ``n`` runs at a point :math:`z` is the fraction of runs whose front weakly dominates
:math:`z`; the :math:`\\ell`-% attainment surface bounds the region attained by at least
:math:`\\ell` % of the runs. The 50 % (median) surface is the typical outcome of one run. The
EAF difference of two algorithms shows where in objective space one of them attains more often.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import moocore
import numpy as np

from tvaopt.errors import InputError


def stack_fronts(fronts: Sequence[Any], *, where: str = "stack_fronts",
                 max_obj: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Stack the fronts of ``n`` runs: points ``(N, n_obj)`` and set numbers 1..n ``(N,)``.

    Every front must be non-empty (an empty run cannot be represented, and dropping it would
    silently change the attainment levels) and have the same 2 to ``max_obj`` objectives.
    """
    arrays = [np.asarray(F, dtype=float) for F in fronts]
    if not arrays:
        raise InputError("fronts", 0, "at least one front", where=where)
    for i, F in enumerate(arrays):
        if F.ndim != 2 or len(F) == 0 or not 2 <= F.shape[1] <= max_obj \
                or F.shape[1] != arrays[0].shape[1] or not np.all(np.isfinite(F)):
            raise InputError(f"fronts[{i}]", f"array of shape {F.shape}",
                             f"a non-empty finite (k, m) array, m in [2, {max_obj}] "
                             "and the same for all fronts", where=where)
    sets = np.concatenate([np.full(len(F), i + 1.0) for i, F in enumerate(arrays)])
    return np.vstack(arrays), sets


def attainment_surfaces(fronts: Sequence[Any], levels: Sequence[float] = (50.0,)
                        ) -> dict[float, np.ndarray]:
    """The attainment surfaces of the runs at ``levels`` [%] (2 or 3 objectives).

    Returns, per level, the minimal points ``(k, n_obj)`` of the surface, sorted by the first
    objective.
    """
    levels = [float(lv) for lv in levels]
    if not levels or not all(0.0 < lv <= 100.0 for lv in levels):
        raise InputError("levels", levels, "percentages in (0, 100]", where="attainment_surfaces")
    points, sets = stack_fronts(fronts, where="attainment_surfaces")
    data = moocore.eaf(points, sets, percentiles=levels)
    out = {}
    for lv in levels:
        surf = data[np.isclose(data[:, -1], lv), :-1]
        out[lv] = surf[np.lexsort(surf.T[::-1])]
    return out


def median_attainment_surface(fronts: Sequence[Any]) -> np.ndarray:
    """The 50 % attainment surface of the runs, shape ``(k, n_obj)``."""
    return attainment_surfaces(fronts, (50.0,))[50.0]


def eaf_difference(fronts_a: Sequence[Any], fronts_b: Sequence[Any], *,
                   intervals: int | None = None) -> np.ndarray:
    """Regions where the EAFs of two algorithms differ (two objectives only).

    Parameters
    ----------
    fronts_a, fronts_b : sequence of array_like
        Fronts ``(k, 2)`` of the runs of algorithm A and of algorithm B.
    intervals : int or None
        Number of intervals the difference range is cut into (moocore's default: half the
        total number of runs).

    Returns
    -------
    numpy.ndarray
        Rectangles ``(r, 5)``: ``x1, y1, x2, y2, d`` with corners ``(x1, y1)`` and
        ``(x2, y2)`` (``inf`` for unbounded) and ``d`` > 0 where A attains more often than B,
        < 0 where B does, 0 where equally often; ``d`` counts intervals of the difference in
        attainment frequency (with equal run counts and the default ``intervals``: runs).
    """
    pa, sa = stack_fronts(fronts_a, where="eaf_difference", max_obj=2)
    pb, sb = stack_fronts(fronts_b, where="eaf_difference", max_obj=2)
    return np.asarray(moocore.eafdiff(np.column_stack([pa, sa]), np.column_stack([pb, sb]),
                                      intervals=intervals, rectangles=True))
