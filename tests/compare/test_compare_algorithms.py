"""Registry of optimisers: names, parameter checking, reference directions, MOEA/D limits."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from pymoo.algorithms.moo.moead import MOEAD
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.algorithms.moo.sms import SMSEMOA
from pymoo.decomposition.pbi import PBI

from tvaopt.compare import (
    ALGORITHMS,
    RandomSearch,
    WeightedMultistart,
    algorithm_parameters,
    make_algorithm,
)
from tvaopt.compare._refdirs import das_dennis_partitions, simplex_points
from tvaopt.errors import InputError

HAS_NUMBA = importlib.util.find_spec("numba") is not None


def test_registry_names():
    assert set(ALGORITHMS) == {"nsga2", "paper_ga", "nsga3", "smsemoa", "agemoea2", "moead",
                               "random", "weighted_multistart"}


@pytest.mark.parametrize(("name", "cls"), [("nsga2", NSGA2), ("paper_ga", NSGA2),
                                           ("nsga3", NSGA3), ("smsemoa", SMSEMOA),
                                           ("moead", MOEAD), ("random", RandomSearch),
                                           ("weighted_multistart", WeightedMultistart)])
def test_builds_each_algorithm(name, cls):
    assert isinstance(make_algorithm(name, 2), cls)


def test_unknown_algorithm_lists_the_allowed_names():
    with pytest.raises(InputError) as exc:
        make_algorithm("nsga4", 2)
    msg = str(exc.value)
    assert "'nsga4'" in msg
    for name in ALGORITHMS:
        assert name in msg


def test_typo_in_parameter_is_an_error_naming_the_allowed_ones():
    # pymoo itself would keep pop_sise silently via **kwargs
    with pytest.raises(InputError) as exc:
        make_algorithm("nsga2", 2, pop_sise=50)
    msg = str(exc.value)
    assert "pop_sise" in msg and "pop_size" in msg and "n_offsprings" in msg


@pytest.mark.parametrize("key", ["seed", "termination", "callback", "evaluator", "verbose"])
def test_run_keywords_are_not_algorithm_parameters(key):
    with pytest.raises(InputError):
        make_algorithm("nsga2", 2, **{key: None})


def test_parameters_come_from_the_constructor_signature():
    params = algorithm_parameters("nsga2")
    assert {"pop_size", "sampling", "crossover", "mutation", "survival",
            "n_offsprings", "eliminate_duplicates", "repair"} <= set(params)
    assert "output" not in params and "seed" not in params
    assert algorithm_parameters("random") == ("batch_size",)
    assert "ref_dirs" not in algorithm_parameters("moead")
    assert "pop_size" in algorithm_parameters("moead")


def test_parameters_are_passed_on():
    algo = make_algorithm("nsga2", 2, pop_size=24, n_offsprings=12)
    assert algo.pop_size == 24 and algo.n_offsprings == 12
    assert make_algorithm("paper_ga", 2).pop_size == 100
    assert make_algorithm("random", 2, batch_size=7).batch_size == 7


@pytest.mark.parametrize("bad", [0, 1, 2.5, True, "10"])
def test_bad_population_size(bad):
    with pytest.raises(InputError, match="pop_size"):
        make_algorithm("nsga2", 2, pop_size=bad)


def test_nsga3_reference_directions_match_population():
    algo = make_algorithm("nsga3", 2, pop_size=30)
    assert algo.ref_dirs.shape == (30, 2) and algo.pop_size == 30
    np.testing.assert_allclose(algo.ref_dirs.sum(axis=1), 1.0)
    algo3 = make_algorithm("nsga3", 3, pop_size=15)  # Das-Dennis, 4 partitions
    assert algo3.ref_dirs.shape == (15, 3)


def test_simplex_points_lattice_and_fallback():
    assert das_dennis_partitions(3, 15) == 4
    assert das_dennis_partitions(3, 16) is None
    w = simplex_points(2, 5)
    np.testing.assert_allclose(np.sort(w[:, 0]), [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    np.testing.assert_allclose(simplex_points(3, 1), [[1 / 3, 1 / 3, 1 / 3]])


def test_moead_neighbourhood_fits_the_population():
    small = make_algorithm("moead", 2, pop_size=8)
    assert small.n_neighbors == 8 and len(small.ref_dirs) == 8
    assert make_algorithm("moead", 2).n_neighbors == 20
    with pytest.raises(InputError, match="n_neighbors"):
        make_algorithm("moead", 2, pop_size=10, n_neighbors=11)
    with pytest.raises(InputError, match="n_neighbors"):
        make_algorithm("moead", 2, n_neighbors=1)


def test_moead_decomposition_by_name():
    assert isinstance(make_algorithm("moead", 2, decomposition="pbi").decomposition, PBI)
    with pytest.raises(InputError, match="tchebicheff"):
        make_algorithm("moead", 2, decomposition="chebyshev")


def test_baseline_parameter_values_are_checked():
    with pytest.raises(InputError, match="method"):
        make_algorithm("weighted_multistart", 2, method="BFGS")
    with pytest.raises(InputError, match="scalarization"):
        make_algorithm("weighted_multistart", 2, scalarization="pbi")
    with pytest.raises(InputError, match="batch_size"):
        make_algorithm("random", 2, batch_size=0)


def test_single_objective_is_rejected():
    with pytest.raises(InputError, match="n_obj"):
        make_algorithm("nsga2", 1)


@pytest.mark.skipif(HAS_NUMBA, reason="numba is installed")
def test_agemoea2_without_numba_says_what_is_missing():
    with pytest.raises(ImportError, match="numba"):
        make_algorithm("agemoea2", 2)


@pytest.mark.skipif(not HAS_NUMBA, reason="AGE-MOEA-II needs numba")
def test_agemoea2_with_numba():
    assert make_algorithm("agemoea2", 2, pop_size=20).pop_size == 20



@pytest.mark.skipif(not HAS_NUMBA, reason="needs numba")
def test_numba_functions_compiled_without_a_cache_get_one(tmp_path, monkeypatch):
    """``cache_numba_functions`` (used on pymoo's AGE-MOEA helpers) turns numba's on-disk
    cache on for a module's uncached jitted functions and its classes' jitted static
    methods, leaves cached ones and plain functions alone, and a second call finds nothing
    left to do; the module loaded anew (a new process's view) then loads the function from
    the cache instead of compiling it."""
    import importlib
    import sys

    from tvaopt.compare.algorithms import cache_numba_functions
    (tmp_path / "uncached_mod.py").write_text(
        "from numba import njit\n"
        "@njit\n"
        "def twice(x):\n    return 2.0 * x\n"
        "@njit(cache=True)\n"
        "def cached(x):\n    return x\n"
        "def plain(x):\n    return x\n"
        "class Holder:\n"
        "    @staticmethod\n"
        "    @njit\n"
        "    def thrice(x):\n        return 3.0 * x\n")
    import numba
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")  # numba's default place, __pycache__
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "uncached_mod", raising=False)
    stats = []
    for _ in range(2):
        m = importlib.import_module("uncached_mod")
        assert sorted(cache_numba_functions(m)) == ["Holder.thrice", "twice"]
        assert cache_numba_functions(m) == []
        assert (m.twice(2.0), m.Holder.thrice(2.0)) == (4.0, 6.0)
        stats.append((len(m.twice.stats.cache_hits), len(m.twice.stats.cache_misses)))
        del sys.modules["uncached_mod"]
    assert stats == [(0, 1), (1, 0)]  # compiled the first time, then loaded from the cache
    assert list((tmp_path / "__pycache__").glob("uncached_mod.twice-*.nbi"))


def test_duplicate_check_reads_the_designs_as_pymoo_does():
    """designs_of is Population.get("X"), and an algorithm with it runs exactly as pymoo's
    own (same seed, same problem: the same final population); eliminate_duplicates=False
    and a custom check are left as given."""
    from pymoo.core.duplicate import DefaultDuplicateElimination, NoDuplicateElimination
    from pymoo.core.population import Population
    from pymoo.optimize import minimize
    from pymoo.problems import get_problem

    from tvaopt.compare.algorithms import designs_of

    X = np.random.default_rng(3).random((7, 4))
    pop = Population.new("X", X)
    np.testing.assert_array_equal(designs_of(pop), pop.get("X"))
    assert designs_of(pop).shape == (7, 4)
    problem = get_problem("zdt1", n_var=6)
    ours = make_algorithm("nsga2", 2, pop_size=20)
    check = ours.eliminate_duplicates
    assert isinstance(check, DefaultDuplicateElimination) and check.func is designs_of
    assert ours.mating.eliminate_duplicates is check
    a = minimize(problem, ours, ("n_gen", 15), seed=4)
    b = minimize(problem, NSGA2(pop_size=20), ("n_gen", 15), seed=4)
    np.testing.assert_array_equal(a.pop.get("X"), b.pop.get("X"))
    assert isinstance(make_algorithm("nsga2", 2, eliminate_duplicates=False)
                      .eliminate_duplicates, NoDuplicateElimination)
    custom = DefaultDuplicateElimination(epsilon=1e-3)
    assert make_algorithm("paper_ga", 2, eliminate_duplicates=custom).eliminate_duplicates \
        is custom
