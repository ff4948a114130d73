"""Figures of a comparison study: convergence curves, attainment surfaces, EAF differences.

Every function builds and returns a new :class:`matplotlib.figure.Figure` (no pyplot, no global
state, no rcParams changes); save it with ``fig.savefig(path)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from tvaopt.compare.eaf import attainment_surfaces, eaf_difference, median_attainment_surface
from tvaopt.compare.indicators import on_grid
from tvaopt.compare.statistics import quantile
from tvaopt.errors import InputError

Trace = tuple[np.ndarray, np.ndarray]


def plot_convergence(traces: Mapping[str, Sequence[Trace]], *, ylabel: str = "hypervolume",
                     title: str | None = None, log_x: bool = False) -> Figure:
    """Indicator against evaluations: median line and interquartile band per algorithm.

    Parameters
    ----------
    traces : mapping of str to sequence of (n_eval, values)
        Per algorithm, one trace per run (e.g. :meth:`ScoreTable.traces`).
    ylabel, title : str
    log_x : bool
        Logarithmic evaluation axis.

    Returns
    -------
    matplotlib.figure.Figure
        One line (``label`` = algorithm) and one band per algorithm. The runs are compared
        on the union of their checkpoints, drawn as steps (a run's front is held between its
        checkpoints), and only where every run has a value.
    """
    if not traces or any(len(runs) == 0 for runs in traces.values()):
        raise InputError("traces", {k: len(v) for k, v in traces.items()},
                         "at least one run per algorithm", where="plot_convergence")
    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for i, (alg, runs) in enumerate(traces.items()):
        grid = np.unique(np.concatenate([np.asarray(n) for n, _ in runs]))
        vals = np.vstack([on_grid(n, v, grid) for n, v in runs])
        ok = ~np.isnan(vals).any(axis=0)
        grid, vals = grid[ok], vals[:, ok]
        q1, med, q3 = (np.array([quantile(col, q) for col in vals.T]) for q in (0.25, 0.5, 0.75))
        color = f"C{i % 10}"
        ax.plot(grid, med, color=color, label=f"{alg} (n={len(runs)})", drawstyle="steps-post")
        ax.fill_between(grid, q1, q3, color=color, alpha=0.25, step="post", linewidth=0)
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel("evaluations")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.legend(loc="best")
    return fig


def _limits(points: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    allp = np.vstack(points)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * np.where(hi > lo, hi - lo, 1.0)
    return lo - pad, hi + pad


def _staircase(surface: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Boundary of the region weakly dominated by ``surface`` (sorted by f1), to ``hi``."""
    s = surface[np.argsort(surface[:, 0])]
    x = np.concatenate([[s[0, 0]], s[:, 0], [hi[0]]])
    y = np.concatenate([[hi[1]], s[:, 1], [s[-1, 1]]])
    return x, y


def plot_attainment(fronts: Mapping[str, Sequence[Any]], *, levels: Sequence[float] = (50.0,),
                    reference: Any = None, labels: tuple[str, str] = ("$f_1$", "$f_2$"),
                    title: str | None = None) -> Figure:
    """Attainment surfaces (default: the median) of each algorithm, two objectives.

    Parameters
    ----------
    fronts : mapping of str to sequence of array_like
        Per algorithm, the final fronts ``(k, 2)`` of its runs.
    levels : sequence of float
        Attainment levels [%]; 50 is drawn solid, the others dashed.
    reference : array_like, optional
        A reference front ``(k, 2)`` drawn as grey dots.
    labels, title : str

    Returns
    -------
    matplotlib.figure.Figure
        One step line per algorithm and level, labelled ``"<algorithm> <level>%"``.
    """
    surfaces = {alg: attainment_surfaces(fr, levels) for alg, fr in fronts.items()}
    everything = [s for per in surfaces.values() for s in per.values()]
    if reference is not None:
        everything.append(np.asarray(reference, dtype=float))
    lo, hi = _limits(everything)
    fig = Figure(figsize=(5.6, 4.6), layout="constrained")
    ax = fig.add_subplot()
    if reference is not None:
        ref = np.asarray(reference, dtype=float)
        ax.plot(ref[:, 0], ref[:, 1], ".", color="0.6", markersize=3, label="reference front")
    for i, (alg, per) in enumerate(surfaces.items()):
        for lv, surf in per.items():
            x, y = _staircase(surf, hi)
            ax.plot(x, y, drawstyle="steps-post", color=f"C{i % 10}",
                    linestyle="-" if lv == 50.0 else "--", label=f"{alg} {lv:g}%")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    if title:
        ax.set_title(title)
    ax.legend(loc="best")
    return fig


def plot_eaf_difference(fronts_a: Sequence[Any], fronts_b: Sequence[Any], *,
                        names: tuple[str, str] = ("A", "B"), intervals: int | None = None,
                        labels: tuple[str, str] = ("$f_1$", "$f_2$")) -> Figure:
    """Where A attains more often than B (left) and B more often than A (right).

    Shaded rectangles from :func:`~tvaopt.compare.eaf.eaf_difference`, darker for a larger
    difference in attainment frequency; both panels also show the median attainment surfaces
    of A (solid) and B (dashed).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes, each with one :class:`~matplotlib.collections.PatchCollection` and two lines.
    """
    rects = eaf_difference(fronts_a, fronts_b, intervals=intervals).reshape(-1, 5)
    med_a, med_b = median_attainment_surface(fronts_a), median_attainment_surface(fronts_b)
    lo, hi = _limits([np.vstack([np.asarray(F, dtype=float) for F in fronts_a]),
                      np.vstack([np.asarray(F, dtype=float) for F in fronts_b])])
    top = max([1.0, *np.abs(rects[:, 4])])
    fig = Figure(figsize=(10, 4.4), layout="constrained")
    axes = fig.subplots(1, 2, sharex=True, sharey=True)
    for ax, sign, name in ((axes[0], 1.0, names[0]), (axes[1], -1.0, names[1])):
        sel = rects[sign * rects[:, 4] > 0]
        x1, x2 = np.clip(sel[:, 0], lo[0], hi[0]), np.clip(sel[:, 2], lo[0], hi[0])
        y1, y2 = np.clip(sel[:, 1], lo[1], hi[1]), np.clip(sel[:, 3], lo[1], hi[1])
        patches = [Rectangle((min(a, b), min(c, d)), abs(b - a), abs(d - c))
                   for a, b, c, d in zip(x1, x2, y1, y2, strict=True)]
        coll = PatchCollection(patches, cmap="Greys", norm=Normalize(0.0, top),
                               edgecolor="none")
        coll.set_array(np.abs(sel[:, 4]))
        ax.add_collection(coll)
        for surf, style, who in ((med_a, "-", names[0]), (med_b, "--", names[1])):
            x, y = _staircase(surf, hi)
            ax.plot(x, y, drawstyle="steps-post", color="k", linestyle=style,
                    label=f"{who} median")
        ax.set_title(f"{name} attains more often")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_xlabel(labels[0])
    axes[0].set_ylabel(labels[1])
    axes[0].legend(loc="upper right")
    fig.colorbar(coll, ax=axes, label="difference in attainment (intervals)")
    return fig
