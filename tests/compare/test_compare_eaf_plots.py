"""Attainment surfaces on a hand example, EAF differences, and the figures' artists."""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
import pytest
from matplotlib.collections import PatchCollection, PolyCollection
from matplotlib.figure import Figure

from tvaopt.compare import (
    attainment_surfaces,
    eaf_difference,
    median_attainment_surface,
    plot_attainment,
    plot_convergence,
    plot_eaf_difference,
)
from tvaopt.errors import InputError

RUN_1 = np.array([[1.0, 3.0], [3.0, 1.0]])
RUN_2 = np.array([[2.0, 2.0]])


def test_attainment_surfaces_by_hand():
    surf = attainment_surfaces([RUN_1, RUN_2], levels=(50, 100))
    # attained by at least one of two runs: the union of the dominated regions
    np.testing.assert_allclose(surf[50.0], [[1, 3], [2, 2], [3, 1]])
    # attained by both: the intersection, whose corners are (2, 3) and (3, 2)
    np.testing.assert_allclose(surf[100.0], [[2, 3], [3, 2]])
    np.testing.assert_allclose(median_attainment_surface([RUN_1, RUN_2]), surf[50.0])


def test_attainment_input_is_checked():
    with pytest.raises(InputError, match=r"fronts\[1\]"):
        attainment_surfaces([RUN_1, np.empty((0, 2))])
    with pytest.raises(InputError, match="levels"):
        attainment_surfaces([RUN_1], levels=(0,))
    with pytest.raises(InputError, match="fronts"):
        eaf_difference([np.ones((1, 3))], [np.ones((1, 3))])


def test_eaf_difference_sign():
    better = [RUN_1 - 0.5, RUN_2 - 0.5]
    rects = eaf_difference(better, [RUN_1, RUN_2])
    assert rects.shape[1] == 5 and len(rects) > 0
    # A attains at least as often everywhere, somewhere more often
    assert np.all(rects[:, 4] >= 0) and np.any(rects[:, 4] > 0)
    swapped = eaf_difference([RUN_1, RUN_2], better)
    assert np.all(swapped[:, 4] <= 0) and np.any(swapped[:, 4] < 0)
    assert np.all(eaf_difference([RUN_1, RUN_2], [RUN_1, RUN_2])[:, 4] == 0)


def _trace(seed):
    rng = np.random.default_rng(seed)
    n = np.array([20, 40, 60, 80, 100])
    return n, np.cumsum(rng.random(5))


def test_convergence_figure():
    rc = dict(mpl.rcParams)
    traces = {"nsga2": [_trace(s) for s in range(5)], "random": [_trace(s + 9) for s in range(3)]}
    fig = plot_convergence(traces, title="ZDT1")
    assert isinstance(fig, Figure)
    (ax,) = fig.axes
    assert len(ax.lines) == 2
    assert sum(isinstance(c, PolyCollection) for c in ax.collections) == 2
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["nsga2 (n=5)", "random (n=3)"]
    assert ax.get_xlabel() == "evaluations" and ax.get_title() == "ZDT1"
    _, y = ax.lines[0].get_data()
    np.testing.assert_allclose(y, np.median(np.vstack([_trace(s)[1] for s in range(5)]), axis=0))
    assert dict(mpl.rcParams) == rc  # no global state changed
    with pytest.raises(InputError, match="traces"):
        plot_convergence({"nsga2": []})


def test_convergence_with_different_checkpoints():
    traces = {"a": [(np.array([10, 30]), np.array([1.0, 2.0])),
                    (np.array([20, 30]), np.array([1.5, 2.5]))]}
    x, y = plot_convergence(traces).axes[0].lines[0].get_data()
    # drawn only where both runs have a value: from 20 on
    np.testing.assert_array_equal(x, [20, 30])
    np.testing.assert_allclose(y, [1.25, 2.25])


def test_attainment_figure():
    fronts = {"a": [RUN_1, RUN_2], "b": [RUN_1 + 1.0, RUN_2 + 1.0]}
    fig = plot_attainment(fronts, levels=(25, 50, 75), reference=RUN_1 - 0.5)
    (ax,) = fig.axes
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["reference front", "a 25%", "a 50%", "a 75%", "b 25%", "b 50%", "b 75%"]
    assert len(ax.lines) == 7
    median_a = ax.lines[2]
    assert median_a.get_linestyle() == "-" and ax.lines[1].get_linestyle() == "--"


def test_eaf_difference_figure():
    fig = plot_eaf_difference([RUN_1 - 0.5, RUN_2 - 0.5], [RUN_1, RUN_2], names=("A", "B"))
    assert isinstance(fig, Figure)
    left, right = fig.axes[:2]
    assert len(fig.axes) == 3  # two panels and the colour bar
    assert left.get_title() == "A attains more often"
    for ax in (left, right):
        assert sum(isinstance(c, PatchCollection) for c in ax.collections) == 1
        assert len(ax.lines) == 2
    assert len(left.collections[0].get_paths()) > 0
    assert len(right.collections[0].get_paths()) == 0
