"""Statistics: Holm on a textbook example, A12, rank tests, summaries, best algorithm."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pymoo.problems import get_problem

from tvaopt.compare import (
    RunRecord,
    best_algorithms,
    compare_to_baseline,
    holm,
    rank_sum_test,
    run_one,
    score_runs,
    summarise,
    vargha_delaney_a12,
)
from tvaopt.compare.statistics import a12_magnitude, quantile, smallest_p_value
from tvaopt.errors import InputError


def test_holm_textbook_example():
    # Wikipedia, "Holm-Bonferroni method", example: four hypotheses, alpha = 0.05;
    # H4 (0.005 < 0.05/4) and H1 (0.01 < 0.05/3) are rejected, H3 (0.03 > 0.05/2) is not
    p = np.array([0.01, 0.04, 0.03, 0.005])
    adjusted = holm(p)
    np.testing.assert_allclose(adjusted, [0.03, 0.06, 0.06, 0.02])
    np.testing.assert_array_equal(adjusted <= 0.05, [True, False, False, True])


def _holm_sequential(p, alpha):
    """Holm's procedure as stated: reject in ascending order while p_(k) <= alpha/(m-k+1)."""
    order = np.argsort(p, kind="stable")
    reject = np.zeros(len(p), dtype=bool)
    for k, i in enumerate(order):
        if p[i] > alpha / (len(p) - k):
            break
        reject[i] = True
    return reject


def test_holm_agrees_with_the_sequential_procedure():
    rng = np.random.default_rng(0)
    for _ in range(200):
        p = rng.random(rng.integers(1, 8)) ** 3
        alpha = rng.choice([0.01, 0.05, 0.1])
        np.testing.assert_array_equal(holm(p) <= alpha, _holm_sequential(p, alpha))
    np.testing.assert_allclose(holm(np.array([0.02])), [0.02])
    np.testing.assert_allclose(holm(np.array([0.6, 0.6])), [1.0, 1.0])


def test_vargha_delaney():
    assert vargha_delaney_a12([1, 2, 3], [1, 2, 3]) == 0.5
    assert vargha_delaney_a12([4, 5], [1, 2, 3]) == 1.0
    assert vargha_delaney_a12([1, 2, 3], [4, 5]) == 0.0
    assert vargha_delaney_a12([1, 3], [2, 2]) == 0.5
    assert [a12_magnitude(a) for a in (0.5, 0.6, 0.3, 0.95)] == \
        ["negligible", "small", "medium", "large"]


def test_rank_sum_test():
    u, p = rank_sum_test(np.arange(6, 11), np.arange(1, 6))
    assert u == 25.0 and p == pytest.approx(2 / 252)  # exact: 2 of C(10, 5) orderings
    assert smallest_p_value(5, 5) == pytest.approx(p)
    assert rank_sum_test(np.ones(5), np.ones(5)) == (12.5, 1.0)
    x = np.array([0.3, 0.1, 0.7, 0.5, 0.2])
    assert rank_sum_test(x, x)[1] == pytest.approx(1.0)


def test_quantile_with_inf():
    assert quantile(np.array([1.0, np.inf, np.inf]), 0.5) == np.inf
    assert quantile(np.array([10.0, np.inf]), 0.5) == np.inf
    x = np.array([3.0, 1.0, 4.0, 2.0])
    for q in (0.25, 0.5, 0.75):
        assert quantile(x, q) == pytest.approx(np.quantile(x, q))
    assert np.isnan(quantile(np.array([]), 0.5))


R = np.array([[0.0, 1.0], [1.0, 0.0]])
WEAK = np.array([[0.5, 1.0]])


def _record(algorithm, seed, history):
    return RunRecord(problem="p", algorithm=algorithm, params={}, seed=seed,
                     n_evals=history[-1][0], n_evals_used=history[-1][0],
                     X=np.empty((len(history[-1][1]), 1)), F=history[-1][1],
                     history=tuple(history), wall_time=0.0)


def test_evaluations_to_target_and_not_reached():
    records = [
        _record("a", 0, [(10, WEAK), (20, R)]),
        _record("a", 1, [(10, R), (20, R)]),
        _record("b", 0, [(10, WEAK), (20, np.array([[0.5, 1.0], [1.0, 0.0]]))]),
        _record("b", 1, [(10, R), (20, R)]),
    ]
    table = score_runs(records)
    best_hv = 1.1 * 1.1 - 1.0  # R against (1.1, 1.1) in the normalised space
    assert table.targets["p"] == pytest.approx(0.99 * best_hv)
    assert [s.evals_to_target for s in table.scores] == [20.0, 10.0, np.inf, 10.0]
    rows = {r.algorithm: r for r in summarise(table)}
    assert rows["a"].evals_to_target_median == 15.0 and rows["a"].n_reached == 2
    assert rows["b"].evals_to_target_median == np.inf and rows["b"].n_reached == 1
    assert rows["a"].hv_median == pytest.approx(best_hv) and rows["a"].igd_plus_median == 0.0
    assert rows["b"].hv_iqr > 0.0


def test_undefined_target_is_nan():
    # margin 0: the reference front lies on the reference point, every hypervolume is 0
    table = score_runs([_record("a", 0, [(10, R)])], margin=0.0)
    assert np.isnan(table.scores[0].evals_to_target)
    assert np.isnan(summarise(table)[0].evals_to_target_median)


def test_bad_statistics_arguments():
    table = score_runs([_record("a", 0, [(10, R)])])
    with pytest.raises(InputError, match="baseline"):
        compare_to_baseline(table, "random")
    with pytest.raises(InputError, match="indicator"):
        best_algorithms(table, indicator="gd")
    with pytest.raises(InputError, match="alpha"):
        best_algorithms(table, alpha=0.0)
    with pytest.raises(InputError, match="records"):
        score_runs([])
    assert "only algorithm" in best_algorithms(table)[0].statement


@pytest.fixture(scope="module")
def zdt1_table():
    """NSGA-II and random search on ZDT1, 5 seeds, 400 evaluations, plus an identical copy."""
    problem = get_problem("zdt1", n_var=6)
    records = [run_one(problem, name, params, seed, 400, problem_name="zdt1")
               for name, params in (("nsga2", {"pop_size": 20}), ("random", {}))
               for seed in range(5)]
    copies = [dataclasses.replace(r, algorithm="nsga2_copy")
              for r in records if r.algorithm == "nsga2"]
    return score_runs(records + copies)


def test_wilcoxon_detects_the_better_algorithm(zdt1_table):
    comps = {c.algorithm: c for c in compare_to_baseline(zdt1_table, "random")}
    for name in ("nsga2", "nsga2_copy"):
        c = comps[name]
        assert c.verdict == "better" and c.a12 == 1.0 and c.magnitude == "large"
        assert c.p_value < 0.01 and c.p_holm == pytest.approx(min(1.0, 2 * c.p_value))
    igd = {c.algorithm: c for c in compare_to_baseline(zdt1_table, "random",
                                                       indicator="igd_plus")}
    assert igd["nsga2"].verdict == "better" and igd["nsga2"].median < igd["nsga2"].median_baseline


def test_identical_samples_are_not_significant(zdt1_table):
    comps = {c.algorithm: c for c in compare_to_baseline(zdt1_table, "nsga2")}
    same = comps["nsga2_copy"]
    assert same.p_value == pytest.approx(1.0) and same.a12 == 0.5
    assert not same.significant and same.verdict == "no significant difference"
    assert comps["random"].verdict == "worse"


def test_best_algorithm_with_support(zdt1_table):
    (best,) = best_algorithms(zdt1_table)
    assert best.algorithm == "nsga2"  # ties with its copy broken by name
    assert best.better_than == ("random",) and best.not_different_from == ("nsga2_copy",)
    assert best.worse_than == ()
    assert "not significantly different from nsga2_copy" in best.statement
    assert "significantly better than random" in best.statement
    without_copy = dataclasses.replace(
        zdt1_table, scores=tuple(s for s in zdt1_table.scores if s.algorithm != "nsga2_copy"))
    (best,) = best_algorithms(without_copy)
    assert best.statement.endswith("significantly better than all others at alpha=0.05 "
                                   "after Holm")
