"""GSA of the real DMF problem (paper Section 4.1, Figs. 4-6): MDR against SALib Sobol'.

The full acceptance run (three speeds, N_Sobol = 2^14) is ``benchmarks/gsa_dmf_table.py``;
there the largest |ST_MDR - ST_Sobol| is 0.037 / 0.073 / 0.071 at 800 / 1200 / 1400 rpm (all in
the ptp functionals; std <= 0.05), with 95% bootstrap half-widths ST_conf <= 0.021. Here: one
speed, the hardest (1200 rpm), N_Sobol = 2^10, all six functionals.
"""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.container import BarContainer
from matplotlib.figure import Figure

from helpers import count_measure_rows
from tvaopt.errors import InputError
from tvaopt.problems import load_problem
from tvaopt.sensitivity import (
    DMF_FUNCTIONALS,
    compare_on_problem,
    convergence_on_problem,
    mdr,
    run_gsa,
)
from tvaopt.sensitivity.plots import plot_indices
from tvaopt.sensitivity.sobol import evaluations as sobol_evaluations

TABLE1_NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}  # Eq. 40, Table 1
ACCEPTANCE = 0.1  # the issue's |ST_MDR - ST_Sobol| bound at N_Sobol = 2^14
SOBOL_N = 2**10
#: Allowed |ST(N=10) - ST(N=16)| at 1200 rpm: measured 0.023 (800 rpm: 1.6e-4, 1400: 0.011),
#: rounded up by ~30%; under a third of the acceptance bound, so the quadrature is not what
#: spends it. N = 3 is 0.14 away: the bound separates converged from unconverged rules.
CONVERGENCE_TOL = 0.03




@pytest.fixture(scope="module")
def dmf1200():
    return load_problem("dmf", speed=1200)


@pytest.fixture(scope="module")
def comparison(dmf1200):
    return compare_on_problem(dmf1200, "nominal", DMF_FUNCTIONALS, N_mdr=10, N_sobol=SOBOL_N,
                              seed=0)


def test_functional_order_is_the_papers():
    assert DMF_FUNCTIONALS == ("std_Tg", "std_Tf", "std_twist", "ptp_Tg", "ptp_Tf",
                               "ptp_twist")


def test_mdr_uses_41_evaluations_in_one_batch(monkeypatch):
    problem = load_problem("dmf", speed=800)
    rows = count_measure_rows(problem, monkeypatch)
    S = run_gsa(problem, "nominal", DMF_FUNCTIONALS, N=10)
    assert rows == [41] and S["evaluations"] == 41 == mdr.evaluations(4, 10)
    assert S["design"] == TABLE1_NOMINAL
    assert S["problem"]["dists"] == ["norm"] * 4
    np.testing.assert_allclose([b[1] for b in S["problem"]["bounds"]],
                               [0.1 * v for v in TABLE1_NOMINAL.values()])
    assert S["ST"].shape == (4, 6) and np.all((S["ST"] >= 0) & (S["ST"] <= 1))


def test_comparison_reports_both_evaluation_counts(comparison):
    assert comparison.mdr["evaluations"] == 41
    assert comparison.sobol["evaluations"] == SOBOL_N * 6 == sobol_evaluations(4, SOBOL_N)
    assert {r["mdr_evaluations"] for r in comparison.rows} == {41}
    assert {r["sobol_evaluations"] for r in comparison.rows} == {SOBOL_N * 6}
    assert len(comparison.rows) == 24
    assert "evaluations: MDR 41, Sobol 6144" in comparison.format()


def test_mdr_total_indices_agree_with_sobol_at_1200rpm(comparison):
    """|ST_MDR - ST_Sobol| <= 0.1 + ST_conf in all 24 entries.

    At N_Sobol = 2^10 the Sobol' estimate itself is uncertain by its 95% half-width ST_conf
    (measured <= 0.069 over seeds 0-5, <= 0.017 at 2^14), so that is added to the acceptance
    bound. Measured over seeds 0-5: max(|dST| - ST_conf) = 0.025-0.037, so seed 0 is not a
    lucky draw and the bound keeps >= 0.06 of margin; an MDR with too few Gauss nodes (N = 2,
    below: 0.195 over the bound) exceeds it.
    """
    dST = np.abs(comparison.mdr["ST"] - comparison.sobol["ST"])
    conf = comparison.sobol["ST_conf"]
    assert np.all(conf < 0.08)  # the estimate is informative at this N
    bad = np.argwhere(dST > ACCEPTANCE + conf)
    assert bad.size == 0, [(DMF_FUNCTIONALS[j], ["k1", "c1", "Jp", "Js"][i], dST[i, j])
                           for i, j in bad]
    # and so do the first-order indices, within the same kind of bound
    assert np.all(np.abs(comparison.mdr["S1"] - comparison.sobol["S1"])
                  <= ACCEPTANCE + comparison.sobol["S1_conf"])


def test_an_unconverged_mdr_fails_the_same_bound(dmf1200, comparison):
    """The agreement test can fail: MDR with N = 2 Gauss nodes is outside the bound."""
    coarse = run_gsa(dmf1200, "nominal", DMF_FUNCTIONALS, N=2)
    dST = np.abs(coarse["ST"] - comparison.sobol["ST"])
    assert np.any(dST > ACCEPTANCE + comparison.sobol["ST_conf"])


def test_mdr_converged_at_10_nodes(dmf1200):
    study = convergence_on_problem(dmf1200, "nominal", DMF_FUNCTIONALS, Ns=(3, 10, 16))
    assert study.evaluations == (13, 41, 65)
    assert study.max_change[1] <= CONVERGENCE_TOL
    assert study.max_change[0] > CONVERGENCE_TOL


def test_gauss_nodes_beyond_the_physical_range_are_refused(dmf1200):
    # the outer Gauss-Hermite node of N = 32 is 10.0 sd below the mean: k1 < 0 at CoV 0.1
    with pytest.raises(InputError, match="k1 sample point"):
        convergence_on_problem(dmf1200, "nominal", ["std_Tg"], Ns=(10, 32))


def test_bar_chart_like_fig4():
    """Fig. 4 layout: design parameters d1..d4 on x, one bar series per functional F1..F6."""
    S = run_gsa(load_problem("dmf", speed=800), "nominal", DMF_FUNCTIONALS)
    labels = [f"F{j + 1}" for j in range(6)]
    fig = plot_indices(S, output_names=labels, title="800 rpm")
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    bars = [c for c in ax.containers if isinstance(c, BarContainer)]
    assert [b.get_label() for b in bars] == labels
    assert [len(b) for b in bars] == [4] * 6
    assert [t.get_text() for t in ax.get_xticklabels()] == ["k1", "c1", "Jp", "Js"]
    heights = np.array([[p.get_height() for p in b] for b in bars]).T  # (4 params, 6 F)
    np.testing.assert_allclose(heights, S["ST"])
    assert ax.get_title() == "800 rpm"
