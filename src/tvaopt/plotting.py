"""Figures in the manner of the paper, from plain arrays.

Each function builds a :class:`matplotlib.figure.Figure` directly (no pyplot state, no change
to rcParams or the backend), draws what it is given and returns the figure; nothing here runs
a solver or reads a file. :func:`save_figure` writes a PNG atomically through :mod:`tvaopt.io`.

Curves are passed as ``{label: values}`` dicts; the label is shown in the legend (non-string
labels such as speeds in rpm are formatted with :class:`str`). Line styles follow the paper:
Pareto fronts as markers joined by thin lines, comparison fronts dotted (Fig. 12), reference
time histories dashed (Fig. 8).
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import matplotlib
import numpy as np
from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.layout_engine import PlaceHolderLayoutEngine
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from tvaopt import _plot_common as _pc
from tvaopt.errors import InputError, unknown_name
from tvaopt.io import atomic_path

__all__ = [
    "Crossing",
    "campbell",
    "campbell_crossings",
    "measure_vs_speed",
    "pareto_fronts",
    "save_figure",
    "time_histories",
]

SPEED_LABEL = "Engine speed $n_e$ [rpm]"
PNG_COMPRESS_LEVEL = 1
"""zlib level of the PNG files :func:`save_figure` writes (0-9; PIL's default is 6): level 1
encodes faster for slightly larger files (``benchmarks/png_encoding.py`` measures both on the
paper run's figures)."""
_ORDER_STYLES: tuple[Any, ...] = ("--", "-.", ":", (0, (3, 1, 1, 1, 1, 1)))


# --------------------------------------------------------------------------- Pareto fronts


def _front(values: Any, label: Any, where: str) -> np.ndarray:
    try:
        F = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"front {label!r}", values, "an (n, 2) array of numbers",
                         where=where) from None
    if F.ndim != 2 or F.shape[1] != 2:
        raise InputError(f"front {label!r} shape", F.shape, "(n, 2): one row per design",
                         where=where)
    return F[np.argsort(F[:, 0], kind="stable")]


def pareto_fronts(
    fronts: Mapping[Any, Any],
    xlabel: str,
    ylabel: str,
    title: str | None = None,
    highlight: tuple[float, float, float, float] | None = None,
    *,
    compare: Mapping[Any, Any] | None = None,
    compare_label: str | None = None,
    marker: str = "o",
    legend_title: str | None = None,
    main_label: str | None = None,
    figsize: tuple[float, float] = _pc.FIGSIZE,
) -> Figure:
    """Several Pareto fronts overlaid (paper Figs. 7, 12 and 18).

    Parameters
    ----------
    fronts : dict of label -> array, shape (n, 2)
        Objective values per design; column 0 on the x axis (e.g. std(Tg) [N m]), column 1 on
        the y axis (e.g. std(Tf) [N m]). One line with markers per front, points joined in
        order of x.
    xlabel, ylabel : str
        Axis labels, with units.
    title : str, optional
    highlight : (x0, x1, y0, y1), optional
        A region drawn as a dashed rectangle, as the paper's "rectangular area" of Fig. 7.
    compare : dict of label -> array, shape (n, 2), optional
        Fronts drawn dotted for comparison (Fig. 12: DMF+TMD fronts against the DMF's). A
        label also in ``fronts`` gets the same colour and no legend entry of its own: colour
        stands for the label (speed), a second legend for the style (``main_label`` solid,
        ``compare_label`` dotted); both legends sit outside the axes, covering no data.
    compare_label : str, optional
        Names the comparison fronts, e.g. ``"DMF"``; appended to the legend entries of
        comparison labels not in ``fronts``.
    main_label : str, optional
        Names the main fronts in the style legend, e.g. ``"DMF+TMD"``.
    marker : str
        Marker of the main fronts (the paper's Fig. 12 uses stars, ``"*"``).
    legend_title : str, optional
        e.g. ``"$n_e$ [rpm]"``.
    figsize : (float, float)
        Figure size [in].

    Returns
    -------
    matplotlib.figure.Figure
        One axes; ``len(fronts) + len(compare)`` lines (markers on about 30 points of each),
        plus one patch for ``highlight``.
    """
    where = "pareto_fronts"
    if not isinstance(fronts, Mapping) or not fronts:
        raise InputError("fronts", fronts, "a non-empty dict {label: (n, 2) array}",
                         where=where)
    fig, ax = _pc.new_axes(figsize, title)
    labels = list(fronts)
    for i, (label, values) in enumerate(fronts.items()):
        F = _front(values, label, where)
        ax.plot(F[:, 0], F[:, 1], marker=marker, linestyle="-", linewidth=1.0, markersize=5,
                markevery=_markevery(len(F)), color=_pc.color(i), label=str(label))
    extra = 0
    for label, values in (compare or {}).items():
        F = _front(values, label, where)
        if label in labels:  # same label (speed), same colour: the style tells them apart
            color, text = _pc.color(labels.index(label)), f"_{label}"
        else:
            color = _pc.color(len(labels) + extra)
            extra += 1
            text = f"{label}, {compare_label}" if compare_label else str(label)
        ax.plot(F[:, 0], F[:, 1], marker=".", linestyle=":", linewidth=1.2, markersize=3,
                markevery=_markevery(len(F)), color=color, label=text)
    if highlight is not None:
        try:
            x0, x1, y0, y1 = (float(v) for v in highlight)
        except (TypeError, ValueError):
            raise InputError("highlight", highlight, "(x0, x1, y0, y1)", where=where) from None
        if not (x0 < x1 and y0 < y1):
            raise InputError("highlight", highlight, "x0 < x1 and y0 < y1", where=where)
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, linestyle="--",
                               edgecolor="k", linewidth=1.0))
    if not compare:
        _pc.finish(ax, xlabel, ylabel, legend_title)
        return fig
    main = main_label or "this study"
    _pc.finish(ax, xlabel, ylabel, legend_title, styles=[
        Line2D([], [], color="0.25", marker=marker, linestyle="-", label=main),
        Line2D([], [], color="0.25", marker=".", linestyle=":", label=compare_label or "compared")])
    return fig


def _markevery(n: int) -> int:
    """Markers on about 30 points of a front, so a dense front stays a readable line."""
    return max(1, n // 30)


# --------------------------------------------------------------------------- curves


def measure_vs_speed(
    speeds_rpm: Any,
    curves: Mapping[Any, Any],
    ylabel: str,
    *,
    xlabel: str = SPEED_LABEL,
    title: str | None = None,
    styles: Mapping[Any, Mapping[str, Any]] | None = None,
    legend_title: str | None = None,
    figsize: tuple[float, float] = _pc.FIGSIZE,
) -> Figure:
    """A measure against engine speed, one curve per design (paper Figs. 14 and 16).

    Parameters
    ----------
    speeds_rpm : array, shape (n,)
        Engine speeds [rpm].
    curves : dict of label -> array, shape (n,)
        e.g. ``{"nominal": std_Tg, "optimised 800 rpm": ...}`` with std(Tg) [N m].
    ylabel : str
        Label with unit, e.g. ``"std($T_g$) [N m]"``.
    xlabel, title, legend_title : str, optional
    styles : dict of label -> dict, optional
        Keyword arguments for ``Axes.plot`` per label, e.g. ``{"nominal": {"color": "k"}}``.
    figsize : (float, float)
        Figure size [in].

    Returns
    -------
    matplotlib.figure.Figure
        One axes with one line per curve.
    """
    where = "measure_vs_speed"
    speeds = _pc.vector(speeds_rpm, "speeds_rpm", where)
    data = _pc.curves(curves, speeds.shape[0], where)
    return _pc.curve_figure(
        speeds, data, _pc.styles(styles, data, where), lambda _: {"linewidth": 1.5},
        xlabel=xlabel, ylabel=ylabel, title=title, legend_title=legend_title, figsize=figsize)


def time_histories(
    t: Any,
    curves: Mapping[Any, Any],
    ylabel: str,
    *,
    xlabel: str = "Time $t$ [s]",
    dashed: Iterable[Any] = (),
    styles: Mapping[Any, Mapping[str, Any]] | None = None,
    title: str | None = None,
    legend_title: str | None = None,
    figsize: tuple[float, float] = _pc.FIGSIZE,
) -> Figure:
    """Torque time histories on a common time grid (paper Figs. 3, 8 and 13).

    Parameters
    ----------
    t : array, shape (n,)
        Time [s].
    curves : dict of label -> array, shape (n,)
        e.g. torques Tg(t) [N m].
    ylabel : str
        Label with unit, e.g. ``"$T_g$ [N m]"``.
    dashed : iterable of labels
        Curves drawn dashed (the paper's nominal designs in Fig. 8); the rest solid.
    styles : dict of label -> dict, optional
        Keyword arguments for ``Axes.plot`` per label; they override ``dashed`` and the
        default colour (give a nominal and an optimised curve the same colour this way).
    xlabel, title, legend_title : str, optional
    figsize : (float, float)
        Figure size [in].

    Returns
    -------
    matplotlib.figure.Figure
        One axes with one line per curve.
    """
    where = "time_histories"
    time = _pc.vector(t, "t", where)
    data = _pc.curves(curves, time.shape[0], where)
    dashed = list(dashed)
    for label in dashed:
        if label not in data:
            raise unknown_name("dashed label", label, map(str, data), where=where)
    return _pc.curve_figure(
        time, data, _pc.styles(styles, data, where),
        lambda label: {"linewidth": 1.2, "linestyle": "--" if label in dashed else "-"},
        xlabel=xlabel, ylabel=ylabel, title=title, legend_title=legend_title, figsize=figsize)


# --------------------------------------------------------------------------- Campbell


class Crossing(NamedTuple):
    """A natural frequency meeting an engine-order line."""

    order: float
    mode: int  # column of natural_freqs_hz, from 0
    speed_rpm: float
    freq_hz: float


def campbell_crossings(
    speeds_rpm: Any,
    natural_freqs_hz: Any,
    orders: Sequence[float] = (1.5, 3.0, 4.5, 6.0),
) -> list[Crossing]:
    """Where engine-order lines cross the natural frequencies, within the speed range.

    The order line is

    .. math:: f = \\frac{o \\, n_e}{60}

    with ``f`` [Hz], engine speed ``n_e`` [rpm] and order ``o``; the natural frequencies are
    interpolated linearly between the given speeds (exact for speed-independent ones).

    Parameters
    ----------
    speeds_rpm : array, shape (n_speeds,)
        Increasing engine speeds [rpm].
    natural_freqs_hz : array, shape (n_speeds, n_modes) or (n_modes,)
        Natural frequencies [Hz] at each speed, or the same at all speeds.
    orders : sequence of float
        Engine orders.

    Returns
    -------
    list of Crossing
        Sorted by order, mode, speed.
    """
    speeds, freqs, order_arr = _pc.campbell_inputs(speeds_rpm, natural_freqs_hz, orders,
                                                "campbell_crossings")
    found: list[Crossing] = []
    for order in order_arr:
        d = freqs - order * speeds[:, None] / 60.0  # (n_speeds, n_modes)
        for mode in range(freqs.shape[1]):
            dm = d[:, mode]
            at = np.flatnonzero(dm == 0.0)
            i = np.flatnonzero(dm[:-1] * dm[1:] < 0.0)
            s = dm[i] / (dm[i] - dm[i + 1])
            n_cross = np.r_[speeds[at], speeds[i] + s * (speeds[i + 1] - speeds[i])]
            found.extend(Crossing(float(order), mode, float(n), float(order * n / 60.0))
                         for n in np.sort(n_cross))
    return found


def campbell(
    speeds_rpm: Any,
    natural_freqs_hz: Any,
    orders: Sequence[float] = (1.5, 3.0, 4.5, 6.0),
    *,
    mode_labels: Sequence[str] | None = None,
    mark_crossings: bool = True,
    xlabel: str = SPEED_LABEL,
    ylabel: str = "Frequency $f$ [Hz]",
    title: str | None = None,
    figsize: tuple[float, float] = _pc.FIGSIZE,
) -> Figure:
    """Campbell diagram: natural frequencies and engine-order lines against engine speed.

    Parameters
    ----------
    speeds_rpm : array, shape (n_speeds,)
        Increasing engine speeds [rpm]; two values (the range ends) suffice for
        speed-independent frequencies.
    natural_freqs_hz : array, shape (n_speeds, n_modes) or (n_modes,)
        Natural frequencies [Hz].
    orders : sequence of float
        Engine orders drawn as dashed lines :math:`f = o \\, n_e / 60` (the paper's focus is
        the 3rd order).
    mode_labels : sequence of str, optional
        Default ``"mode 1"``, ``"mode 2"``, ...
    mark_crossings : bool
        Mark the crossings (:func:`campbell_crossings`) as one scatter collection, each
        labelled with its engine speed [rpm].
    xlabel, ylabel, title : str, optional
    figsize : (float, float)
        Figure size [in].

    Returns
    -------
    matplotlib.figure.Figure
        One axes; ``n_modes + len(orders)`` lines and, with ``mark_crossings``, one collection.
    """
    where = "campbell"
    speeds, freqs, order_arr = _pc.campbell_inputs(speeds_rpm, natural_freqs_hz, orders, where)
    n_modes = freqs.shape[1]
    if mode_labels is None:
        mode_labels = [f"mode {i + 1}" for i in range(n_modes)]
    elif len(mode_labels) != n_modes:
        raise InputError("mode_labels", list(mode_labels), f"{n_modes} labels", where=where)
    fig, ax = _pc.new_axes(figsize, title)
    for i in range(n_modes):
        ax.plot(speeds, freqs[:, i], color=_pc.color(i), linewidth=1.8,
                label=str(mode_labels[i]))
    for j, order in enumerate(order_arr):
        ax.plot(speeds, order * speeds / 60.0, color="0.4", linewidth=0.9,
                linestyle=_ORDER_STYLES[j % len(_ORDER_STYLES)], label=f"order {order:g}")
    if mark_crossings:
        cross = campbell_crossings(speeds, freqs, order_arr)
        ax.scatter([c.speed_rpm for c in cross], [c.freq_hz for c in cross], s=40,
                   facecolors="none", edgecolors="k", zorder=3, label="crossings")
        for c in cross:  # the resonance speed the engine passes, beside its marker
            ax.annotate(f"{c.speed_rpm:.0f} rpm", (c.speed_rpm, c.freq_hz),
                        xytext=(6, -10), textcoords="offset points", fontsize="x-small",
                        zorder=4)
    ax.set_xlim(speeds[0], speeds[-1])
    _pc.finish(ax, xlabel, ylabel, None)
    return fig


# --------------------------------------------------------------------------- files


@contextlib.contextmanager
def _laid_out(fig: Figure, dpi: float) -> Iterator[None]:
    """``fig`` laid out by its layout engine at ``dpi``, the engine off until the block ends.

    ``savefig`` with a layout engine first draws the whole figure with drawing switched off,
    for the engine to run inside that draw, and then draws it again for the file. Running the
    engine here instead, with the figure at the file's dpi (as ``savefig`` sets it), gives
    the same positions without the first draw."""
    engine = fig.get_layout_engine()
    if engine is None or isinstance(engine, PlaceHolderLayoutEngine):
        yield
        return
    shown = fig.dpi
    try:
        fig.dpi = dpi
        engine.execute(fig)
    finally:
        fig.dpi = shown
    with matplotlib.rc_context({"figure.autolayout": False,
                                 "figure.constrained_layout.use": False}):
        fig.set_layout_engine(None)  # None, not "none": savefig's first draw is for engines
    try:
        yield
    finally:
        fig.set_layout_engine(engine)


def _write_png(fig: Figure, file: Any, dpi: float) -> None:
    """``fig`` as PNG to ``file`` (a path or a binary file) at ``dpi`` [dots per inch].

    A figure built here has matplotlib's base canvas, which cannot draw: ``savefig`` then
    makes an Agg canvas, and a renderer, for each of its two draws, and each renderer
    parses every mathtext label again. Here the figure gets one Agg canvas for good (no
    backend switch, nothing else changes: a figure with a canvas of its own, e.g. pyplot's,
    keeps it), its layout engine runs once at the file's dpi (:func:`_laid_out`), and the
    one draw reuses the layout's renderer. On the paper run's 25 figures: the same pixels,
    in about a fifth less CPU time (``benchmarks/figure_saving.py``)."""
    if type(fig.canvas) is FigureCanvasBase:
        FigureCanvasAgg(fig)
    with _laid_out(fig, dpi):
        fig.savefig(file, format="png", dpi=dpi,
                    pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: float = 150.0,
                close: bool = True) -> Path:
    """Write ``fig`` as PNG to ``path`` atomically (see :func:`tvaopt.io.atomic_path`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or os.PathLike
        Target, ending in ``.png``; parent directories are created.
    dpi : float
        Resolution [dots per inch].
    close : bool
        Release the figure from pyplot's figure manager if pyplot is in use (figures built
        here are not registered there, and are freed once unreferenced).

    Returns
    -------
    pathlib.Path
    """
    target = Path(path)
    if target.suffix.lower() != ".png":
        raise InputError("path", os.fspath(path), "a path ending in .png", where="save_figure")
    if not isinstance(fig, Figure):
        raise InputError("fig", type(fig).__name__, "a matplotlib Figure", where="save_figure")
    with atomic_path(target) as tmp:
        _write_png(fig, tmp, dpi)
    pyplot = sys.modules.get("matplotlib.pyplot")
    if close and pyplot is not None:
        pyplot.close(fig)
    return target
