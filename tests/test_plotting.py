"""Tests of tvaopt.plotting: what each figure draws, and PNG output."""

from __future__ import annotations

import sys

import matplotlib
import numpy as np
import pytest
from matplotlib.collections import PathCollection
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from tvaopt import io, plotting
from tvaopt.errors import InputError

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _legend_texts(fig: Figure) -> list[str]:
    legend = fig.axes[0].get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend else []


def _front(scale: float, n: int = 8) -> np.ndarray:
    x = np.linspace(1.0, 3.0, n)
    return np.c_[x, scale / x][::-1]  # unsorted on purpose


def test_pareto_fronts_lines_labels_and_highlight():
    fronts = {800: _front(10.0), 1400: _front(5.0)}
    compare = {800: _front(12.0), 1400: _front(6.0), 2000: _front(2.0)}
    fig = plotting.pareto_fronts(fronts, "std($T_g$) [N m]", "std($T_f$) [N m]", title="DMF",
                                 highlight=(1.0, 2.0, 0.0, 20.0), compare=compare,
                                 compare_label="DMF", marker="*", legend_title="$n_e$ [rpm]")
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert len(ax.lines) == 5
    assert ax.get_xlabel() == "std($T_g$) [N m]" and ax.get_ylabel() == "std($T_f$) [N m]"
    assert ax.get_title() == "DMF"
    # colour legend: one entry per label (a comparison front of a shown label shares its
    # colour); style legend: the main fronts against the comparison fronts
    colours = [a for a in ax.artists if a is not ax.get_legend()]
    assert [t.get_text() for t in colours[0].get_texts()] == ["800", "1400", "2000, DMF"]
    assert _legend_texts(fig) == ["this study", "DMF"]
    main, dotted = ax.lines[0], ax.lines[2]
    assert main.get_marker() == "*" and main.get_linestyle() == "-"
    assert dotted.get_linestyle() == ":"
    assert main.get_color() == dotted.get_color()  # same speed, same colour
    assert ax.lines[4].get_color() not in {ln.get_color() for ln in ax.lines[:2]}
    assert np.all(np.diff(main.get_xdata()) >= 0)  # drawn in order of x
    rects = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert len(rects) == 1 and rects[0].get_width() == 1.0 and rects[0].get_height() == 20.0


@pytest.mark.parametrize(
    "fronts, highlight",
    [({}, None), ({"a": np.zeros((3, 3))}, None), ({"a": np.zeros(4)}, None),
     ({"a": _front(1.0)}, (2.0, 1.0, 0.0, 1.0)), ({"a": _front(1.0)}, (1.0, 2.0))],
)
def test_pareto_fronts_bad_input(fronts, highlight):
    with pytest.raises(InputError):
        plotting.pareto_fronts(fronts, "x", "y", highlight=highlight)


def test_measure_vs_speed():
    speeds = np.linspace(600.0, 2000.0, 15)
    curves = {"nominal": speeds / 100, "optimised 800 rpm": speeds / 200}
    fig = plotting.measure_vs_speed(speeds, curves, "std($T_g$) [N m]",
                                    styles={"nominal": {"color": "k"}})
    ax = fig.axes[0]
    assert len(ax.lines) == 2
    assert ax.get_ylabel() == "std($T_g$) [N m]" and "rpm" in ax.get_xlabel()
    assert _legend_texts(fig) == ["nominal", "optimised 800 rpm"]
    assert ax.lines[0].get_color() == "k"
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), speeds / 200)
    with pytest.raises(InputError, match="length"):
        plotting.measure_vs_speed(speeds, {"a": speeds[:-1]}, "y")
    with pytest.raises(InputError, match="styles"):
        plotting.measure_vs_speed(speeds, curves, "y", styles={"typo": {}})


def test_time_histories_dashed():
    t = np.linspace(0.0, 0.1, 50)
    curves = {"nominal 800": np.sin(t), "optimised 800": 0.3 * np.sin(t)}
    fig = plotting.time_histories(t, curves, "$T_g$ [N m]", dashed=["nominal 800"],
                                  styles={"optimised 800": {"color": "C0"}})
    ax = fig.axes[0]
    assert len(ax.lines) == 2 and _legend_texts(fig) == list(curves)
    assert ax.lines[0].get_linestyle() == "--" and ax.lines[1].get_linestyle() == "-"
    assert ax.lines[0].get_color() == ax.lines[1].get_color()
    assert ax.get_xlabel() == "Time $t$ [s]"
    with pytest.raises(InputError, match="dashed"):
        plotting.time_histories(t, curves, "y", dashed=["nope"])
    with pytest.raises(InputError):
        plotting.time_histories(t, {}, "y")


def test_campbell_crossings_analytic():
    # constant 30 Hz meets order o at n = 60 * 30 / o rpm
    cross = plotting.campbell_crossings([0.0, 2000.0], [30.0, 500.0], orders=(1.5, 3.0, 6.0))
    assert [(c.order, c.mode) for c in cross] == [(1.5, 0), (3.0, 0), (6.0, 0)]
    np.testing.assert_allclose([c.speed_rpm for c in cross], [1200.0, 600.0, 300.0])
    np.testing.assert_allclose([c.freq_hz for c in cross], [30.0, 30.0, 30.0])
    # speed-dependent mode f = 10 + n/100 meets order 3 (f = n/20) at n = 250 rpm, f = 12.5
    speeds = np.linspace(0.0, 1000.0, 7)
    cross = plotting.campbell_crossings(speeds, (10.0 + speeds / 100)[:, None], orders=[3])
    assert len(cross) == 1
    assert cross[0].speed_rpm == pytest.approx(250.0) and cross[0].freq_hz == pytest.approx(12.5)
    # a crossing on a grid point is found once
    cross = plotting.campbell_crossings([0.0, 600.0, 1200.0], [30.0], orders=[3])
    assert [c.speed_rpm for c in cross] == [600.0]


def test_campbell_figure():
    speeds = np.array([600.0, 1300.0, 2000.0])
    fig = plotting.campbell(speeds, [25.0, 80.0], mode_labels=["DMF", "shaft"])
    ax = fig.axes[0]
    assert len(ax.lines) == 2 + 4
    assert len(ax.collections) == 1 and isinstance(ax.collections[0], PathCollection)
    expected = plotting.campbell_crossings(speeds, [25.0, 80.0])
    np.testing.assert_allclose(ax.collections[0].get_offsets(),
                               [[c.speed_rpm, c.freq_hz] for c in expected])
    assert len(expected) == 4  # counted in test_campbell_expected_crossing_count
    assert _legend_texts(fig)[:3] == ["DMF", "shaft", "order 1.5"]
    np.testing.assert_allclose(ax.lines[3].get_ydata(), 3 * speeds / 60)
    fig = plotting.campbell(speeds, np.c_[[20.0, 21.0, 22.0]], orders=[3], mark_crossings=False)
    assert len(fig.axes[0].lines) == 2 and len(fig.axes[0].collections) == 0


def test_campbell_expected_crossing_count():
    # n = 60 f / o within [600, 2000] rpm. 25 Hz: only o = 1.5 (1000 rpm). 80 Hz: o = 3
    # (1600), 4.5 (1066.7), 6 (800); o = 1.5 would be 3200 rpm, outside.
    cross = plotting.campbell_crossings([600.0, 2000.0], [25.0, 80.0])
    got = sorted((c.mode, round(c.speed_rpm, 6)) for c in cross)
    assert got == [(0, 1000.0), (1, 800.0), (1, 1066.666667), (1, 1600.0)]


@pytest.mark.parametrize(
    "speeds, freqs, orders",
    [([600.0], [20.0], (3,)), ([2000.0, 600.0], [20.0], (3,)), ([600.0, 2000.0], [-1.0], (3,)),
     ([600.0, 2000.0], np.ones((3, 2)), (3,)), ([600.0, 2000.0], [20.0], (0,)),
     ([600.0, 2000.0], [np.nan], (3,))],
)
def test_campbell_bad_input(speeds, freqs, orders):
    with pytest.raises(InputError):
        plotting.campbell(speeds, freqs, orders)


def test_save_figure_png_atomic(tmp_path, monkeypatch):
    fig = plotting.measure_vs_speed([600.0, 2000.0], {"a": [1.0, 2.0]}, "y")
    target = tmp_path / "figs" / "std.png"
    assert plotting.save_figure(fig, target, dpi=50) == target
    data = target.read_bytes()
    assert data.startswith(PNG_SIGNATURE) and data[12:16] == b"IHDR"
    # a failing write leaves the previous PNG and no temporary file
    monkeypatch.setattr(io.os, "replace", lambda s, d: (_ for _ in ()).throw(OSError("full")))
    with pytest.raises(OSError, match="full"):
        plotting.save_figure(fig, target, dpi=50)
    assert target.read_bytes() == data
    assert [p.name for p in target.parent.iterdir()] == ["std.png"]
    with pytest.raises(InputError, match=r"\.png"):
        plotting.save_figure(fig, tmp_path / "x.pdf")


@pytest.mark.parametrize("dpi", [50.0, 150.0])
def test_save_figure_draws_what_savefig_draws(tmp_path, dpi):
    """save_figure's one layout and one draw (its own Agg canvas, the layout engine run at the
    file's dpi) give matplotlib's own savefig pixels, here on a figure whose two legends sit
    outside the axes, where the layout matters; the figure keeps its engine and dpi."""
    from PIL import Image

    def figure():
        return plotting.pareto_fronts(
            {800: _front(10.0), 1400: _front(5.0)}, "std($T_g$) [N m]", "std($T_f$) [N m]",
            title="DMF", compare={800: _front(12.0), 2000: _front(2.0)}, compare_label="DMF",
            main_label="DMF+TMD", legend_title="$n_e$ [rpm]")

    def pixels(name):
        return np.asarray(Image.open(tmp_path / name))

    theirs = figure()
    theirs.savefig(tmp_path / "plain.png", format="png", dpi=dpi)
    theirs.savefig(tmp_path / "plain2.png", format="png", dpi=dpi)
    fig = figure()
    engine, shown = fig.get_layout_engine(), fig.dpi
    plotting.save_figure(fig, tmp_path / "ours.png", dpi=dpi)
    a, b = pixels("plain.png"), pixels("ours.png")
    assert a.shape == b.shape and a.shape[1] == round(6.4 * dpi)
    assert np.array_equal(a, b)
    assert fig.get_layout_engine() is engine and fig.dpi == shown
    # a second save lays out again from the first one's positions, as savefig's does (which
    # moves a few pixels: constrained layout iterates)
    plotting.save_figure(fig, tmp_path / "ours2.png", dpi=dpi)
    assert np.array_equal(pixels("ours2.png"), pixels("plain2.png"))


def test_no_global_matplotlib_state_changed():
    backend = matplotlib.get_backend() if "matplotlib.pyplot" in sys.modules else None
    before = dict(matplotlib.rcParams)
    plotting.campbell([600.0, 2000.0], [30.0])
    plotting.pareto_fronts({"a": _front(1.0)}, "x", "y")
    assert dict(matplotlib.rcParams) == before
    if backend is not None:
        assert matplotlib.get_backend() == backend
