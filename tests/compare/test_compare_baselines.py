"""Baselines: exact budgets (counted by the problem itself), fronts, history, seeds."""

from __future__ import annotations

import moocore
import numpy as np
import pytest
from compare_problems import CountingZDT1, HalfPlane, Unbounded

from tvaopt.compare import RandomSearch, WeightedMultistart, run_baseline
from tvaopt.errors import InputError

CONFIGS = [
    ("random", {"batch_size": 64}),
    ("weighted_multistart", {}),  # L-BFGS-B, batches of n_var + 1 for the gradient
    ("weighted_multistart", {"method": "Powell", "scalarization": "tchebycheff"}),
    ("weighted_multistart", {"method": "Nelder-Mead", "n_weights": 3}),
    ("weighted_multistart", {"method": "SLSQP", "n_init": 5}),
]


@pytest.mark.parametrize(("name", "params"), CONFIGS)
@pytest.mark.parametrize("n_evals", [1, 7, 333])
def test_budget_is_exact(name, params, n_evals):
    problem = CountingZDT1()
    res = run_baseline(name, problem, n_evals, 0, keep_archive=True, **params)
    assert problem.count == n_evals  # counted by the problem: no evaluation unaccounted
    assert res.n_evals_used == n_evals and len(res.archive_F) == n_evals
    assert res.history[-1][0] == n_evals
    np.testing.assert_array_equal(res.history[-1][1], res.F)


@pytest.mark.parametrize(("name", "params"), CONFIGS)
def test_front_is_the_nondominated_archive(name, params):
    res = run_baseline(name, CountingZDT1(), 200, 3, keep_archive=True, **params)
    expected = moocore.filter_dominated(res.archive_F)
    assert sorted(map(tuple, res.F)) == sorted(map(tuple, expected))
    # the designs belong to the objective vectors
    np.testing.assert_allclose(CountingZDT1().evaluate(res.X), res.F)


@pytest.mark.parametrize(("name", "params"), CONFIGS)
def test_same_seed_same_result_and_generator_seed(name, params):
    a = run_baseline(name, CountingZDT1(), 150, 0, **params)
    b = run_baseline(name, CountingZDT1(), 150, 0, **params)
    c = run_baseline(name, CountingZDT1(), 150, np.random.default_rng(0), **params)
    np.testing.assert_array_equal(a.F, b.F)
    np.testing.assert_array_equal(a.F, c.F)  # default_rng(0) is seed 0
    d = run_baseline(name, CountingZDT1(), 150, 1, **params)
    assert not np.array_equal(a.F, d.F)


def test_history_is_monotone_and_per_batch():
    res = run_baseline("random", CountingZDT1(), 250, 0, batch_size=100)
    assert [n for n, _ in res.history] == [100, 200, 250]
    grid = run_baseline("random", CountingZDT1(), 250, 0, batch_size=100, record_every=50)
    assert [n for n, _ in grid.history] == [50, 100, 150, 200, 250]
    for (_, before), (_, after) in zip(grid.history, grid.history[1:], strict=False):
        # a later front weakly dominates every earlier point
        assert all(np.any(np.all(after <= p, axis=1)) for p in before)


def test_multistart_finds_the_convex_front():
    # ZDT1 is convex and its Pareto set lies on a bound: the weighted sum with L-BFGS-B finds
    # points very close to f2 = 1 - sqrt(f1)
    res = run_baseline("weighted_multistart", CountingZDT1(n_var=4), 800, 0, n_weights=5)
    gap = res.F[:, 1] - (1.0 - np.sqrt(res.F[:, 0]))
    assert len(res.F) >= 5 and np.median(gap) < 1e-3


@pytest.mark.parametrize(("name", "params"), CONFIGS[:3])
def test_front_contains_only_feasible_points(name, params):
    res = run_baseline(name, HalfPlane(), 300, 0, keep_archive=True, **params)
    assert len(res.F) > 0
    assert np.all(res.F.sum(axis=1) >= 0.5 - 1e-12)
    assert np.any(res.archive_cv > 0)  # infeasible points were evaluated but not kept


def test_bad_arguments():
    with pytest.raises(InputError, match="baseline"):
        run_baseline("nsga2", CountingZDT1(), 10, 0)
    with pytest.raises(InputError, match="batch_size"):
        run_baseline("random", CountingZDT1(), 10, 0, batch_sise=3)
    with pytest.raises(InputError, match="seed"):
        RandomSearch().run(CountingZDT1(), 10, None)
    with pytest.raises(InputError, match="seed"):
        RandomSearch().run(CountingZDT1(), 10, -1)
    with pytest.raises(InputError, match="n_evals"):
        WeightedMultistart().run(CountingZDT1(), 0, 0)
    with pytest.raises(InputError, match="bounds"):
        RandomSearch().run(Unbounded(), 10, 0)
