"""Sensitivity plots: content of the figures, no global matplotlib state touched."""

from __future__ import annotations

import io

import matplotlib
import numpy as np
import pytest
from matplotlib.container import BarContainer
from matplotlib.figure import Figure

from tvaopt.errors import InputError
from tvaopt.sensitivity import mdr, sobol
from tvaopt.sensitivity.convergence import convergence_study
from tvaopt.sensitivity.plots import plot_convergence, plot_indices

PROBLEM = {"num_vars": 3, "names": ["k1", "c1", "Jp"],
           "bounds": [[1.0, 0.1], [2.0, 0.4], [3.0, 0.3]], "dists": ["norm"] * 3}


def _func(X):
    return np.column_stack([np.prod(X, axis=1), X[:, 0] * X[:, 1] ** 2])


@pytest.fixture
def mdr_result():
    X = mdr.sample(PROBLEM, 4)
    return mdr.analyze(PROBLEM, X, _func(X), output_names=["F1", "F2"])


def _bars(fig):
    return [c for c in fig.axes[0].containers if isinstance(c, BarContainer)]


def test_grouped_bars_by_parameter(mdr_result):
    rc = dict(matplotlib.rcParams)
    backend = matplotlib.get_backend()
    fig = plot_indices(mdr_result, title="800 rpm")
    assert isinstance(fig, Figure)
    bars = _bars(fig)
    assert len(bars) == 2  # one bar series per functional
    assert [b.get_label() for b in bars] == ["F1", "F2"]
    np.testing.assert_allclose([p.get_height() for p in bars[1]], mdr_result["ST"][:, 1])
    labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert labels == ["k1", "c1", "Jp"]
    assert fig.axes[0].get_legend() is not None
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    assert buf.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"
    assert dict(matplotlib.rcParams) == rc and matplotlib.get_backend() == backend


def test_grouped_bars_by_functional_with_sobol_error_bars():
    S = sobol.run(PROBLEM, _func, 256, seed=0, output_names=["F1", "F2"])
    fig = plot_indices(S, index="S1", group_by="functional")
    bars = _bars(fig)
    assert [b.get_label() for b in bars] == ["k1", "c1", "Jp"]
    np.testing.assert_allclose([p.get_height() for p in bars[2]], S["S1"][2, :])
    assert all(b.errorbar is not None for b in bars)


def test_plain_array_and_bad_options():
    fig = plot_indices(np.array([0.2, 0.7]), names=["a", "b"])
    assert len(_bars(fig)) == 1
    with pytest.raises(InputError, match="group_by"):
        plot_indices(np.array([0.2, 0.7]), group_by="speed")
    with pytest.raises(InputError, match="names"):
        plot_indices(np.array([0.2, 0.7]), names=["a"])
    with pytest.raises(InputError, match="index"):
        plot_indices({"ST": [0.1]}, index="S2")


def test_convergence_plot():
    study = convergence_study(PROBLEM, _func, Ns=[2, 3, 4, 6], output_names=["F1", "F2"])
    fig = plot_convergence(study)
    assert len(fig.axes) == 3
    assert len(fig.axes[0].get_lines()) == 3  # one line per input
    np.testing.assert_allclose(fig.axes[1].get_lines()[2].get_ydata(), study.ST[:, 2, 1])
    assert fig.axes[2].get_yscale() == "log"
    assert len(plot_convergence(study, output="F2").axes) == 2
    with pytest.raises(InputError, match="output"):
        plot_convergence(study, output="F9")
