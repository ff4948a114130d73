"""tvaopt's NSGA-II operators give pymoo's numbers: the same seed, the same populations."""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2 as PymooNSGA2
from pymoo.core.population import Population
from pymoo.core.problem import Problem
from pymoo.operators.crossover.sbx import SBX as PymooSBX
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from tvaopt.compare import make_algorithm
from tvaopt.compare._archive import EvaluationLog, LoggingEvaluator
from tvaopt.compare._population import designs_of, objectives_of, set_designs, set_rows
from tvaopt.compare.nsga2 import NSGA2, PM, SBX, KeepDesigns, RankAndCrowding


class Steps(Problem):
    """Objectives (and, constrained, a violation) on a coarse staircase: many designs share
    their objectives, fronts and crowding distances, so every tie-break of the tournament and
    the survival is drawn. ``feasible``: the share of the design space that is feasible (1:
    unconstrained); the violation is on a staircase too, so infeasible designs tie on it, and
    with a small share they fill the population for generations and meet in tournaments."""

    def __init__(self, feasible: float = 1.0) -> None:
        super().__init__(n_var=3, n_obj=2, n_ieq_constr=0 if feasible == 1.0 else 1,
                         xl=0.0, xu=1.0)
        self.feasible = feasible

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = np.column_stack([np.floor(4 * x[:, 0]), np.floor(4 * (1 - x[:, 0]) + x[:, 1])])
        if self.n_ieq_constr:  # g <= 0 for x2 >= 1 - feasible, in steps of 0.25 above
            out["G"] = np.ceil(4 * (1.0 - self.feasible - x[:, 2]))[:, None] / 4


PROBLEMS = {
    "zdt1": lambda: get_problem("zdt1", n_var=6),
    "tnk (constrained)": lambda: get_problem("tnk"),
    "dtlz2 (three objectives)": lambda: get_problem("dtlz2", n_obj=3),
    "steps (ties)": lambda: Steps(),
    "steps (ties, constrained)": lambda: Steps(feasible=1 / 3),
    "steps (ties, rarely feasible)": lambda: Steps(feasible=0.02),
}


def _run(algorithm, problem, seed):
    log = EvaluationLog(problem.n_var, problem.n_obj)
    result = minimize(problem, algorithm, ("n_gen", 25), seed=seed,
                      evaluator=LoggingEvaluator(log))
    return result, log


@pytest.mark.parametrize("name", PROBLEMS)
@pytest.mark.parametrize("seed", [1, 7])
def test_the_same_runs_as_pymoos_nsga2(name, seed, monkeypatch):
    """Every evaluation, the final population (designs, objectives, violation, rank,
    crowding) and the optimum equal pymoo's own NSGA2's, to the bit; every tournament is
    decided by tvaopt's vectorised one (pymoo's, its fallback, is never called)."""
    import tvaopt.compare.nsga2 as nsga2

    def not_expected(*args, **kwargs):
        raise AssertionError("the tournament fell back to pymoo's loop")

    monkeypatch.setattr(nsga2, "pymoo_binary_tournament", not_expected)
    problem = PROBLEMS[name]()
    ours, log_ours = _run(make_algorithm("nsga2", problem.n_obj, pop_size=30), problem, seed)
    theirs, log_theirs = _run(PymooNSGA2(pop_size=30), problem, seed)
    for a, b in zip(log_ours.arrays(), log_theirs.arrays(), strict=True):
        np.testing.assert_array_equal(a, b)
    assert log_ours.n == log_theirs.n == 30 * 25
    for key in ("X", "F", "CV", "rank", "crowding"):
        np.testing.assert_array_equal(ours.pop.get(key), theirs.pop.get(key), err_msg=key)
    np.testing.assert_array_equal(ours.opt.get("X"), theirs.opt.get("X"))
    if name.startswith("steps"):  # the ties these problems are for did occur
        crowding = ours.pop.get("crowding")
        assert len(np.unique(crowding)) < len(crowding)  # equal crowding distances
        F = log_ours.arrays()[1]
        assert len(np.unique(F, axis=0)) < len(F)  # designs with equal objectives
    if name.startswith("steps (ties, "):
        cv = log_ours.arrays()[2]
        assert len(np.unique(cv[cv > 0])) < np.count_nonzero(cv > 0)  # equal violations


def test_tvaopt_problem_runs_as_with_pymoos_nsga2():
    from tvaopt.problems import load_problem

    problem = load_problem("dmf", speed=1200)
    ours, log_ours = _run(make_algorithm("paper_ga", 2, pop_size=20), problem, 3)
    theirs, log_theirs = _run(PymooNSGA2(pop_size=20), problem, 3)
    for a, b in zip(log_ours.arrays(), log_theirs.arrays(), strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ours.F, theirs.F)


def test_the_registry_builds_it_with_its_operators():
    algorithm = make_algorithm("paper_ga", 2)
    assert isinstance(algorithm, NSGA2) and isinstance(algorithm, PymooNSGA2)
    assert type(algorithm).__name__ == "NSGA2"  # what the run's metadata names
    mating = algorithm.mating
    assert isinstance(mating.crossover, SBX) and isinstance(mating.mutation, PM)
    assert isinstance(algorithm.survival, RankAndCrowding)
    assert isinstance(algorithm.repair, KeepDesigns)
    assert (mating.crossover.eta.value, mating.crossover.prob.value) == (15, 0.9)
    assert mating.mutation.eta.value == 20
    assert algorithm.pop_size == 100


def test_operators_given_are_used_as_given():
    crossover, survival = PymooSBX(eta=5), RankAndCrowding(crowding_func="mnn")
    algorithm = NSGA2(pop_size=10, crossover=crossover, survival=survival, repair=None)
    assert algorithm.mating.crossover is crossover and algorithm.survival is survival
    problem = get_problem("zdt2", n_var=4)
    ours = minimize(problem, algorithm, ("n_gen", 10), seed=2)
    theirs = minimize(problem, PymooNSGA2(pop_size=10, crossover=PymooSBX(eta=5),
                                          survival=RankAndCrowding(crowding_func="mnn")),
                      ("n_gen", 10), seed=2)
    np.testing.assert_array_equal(ours.pop.get("X"), theirs.pop.get("X"))


def test_other_tournament_types_are_pymoos():
    problem = get_problem("zdt1", n_var=5)
    ours, theirs = make_algorithm("nsga2", 2, pop_size=16), PymooNSGA2(pop_size=16)
    ours.tournament_type = theirs.tournament_type = "comp_by_rank_and_crowding"
    a = minimize(problem, ours, ("n_gen", 12), seed=5)
    b = minimize(problem, theirs, ("n_gen", 12), seed=5)
    np.testing.assert_array_equal(a.pop.get("X"), b.pop.get("X"))


def test_population_helpers_are_get_and_set():
    rng = np.random.default_rng(3)
    X, F = rng.random((7, 4)), rng.random((7, 2))
    pop = Population.new("X", X)
    np.testing.assert_array_equal(designs_of(pop), pop.get("X"))
    set_rows(pop, "F", F)
    np.testing.assert_array_equal(objectives_of(pop), F)
    assert all(ind.F.flags["OWNDATA"] for ind in pop)  # copies, not views of F
    F[0, 0] = -1.0
    assert pop[0].F[0] != -1.0
    set_rows(pop, "G", np.zeros((7, 0)))
    assert [ind.G.shape for ind in pop] == [(0,)] * 7
    set_rows(pop, "tag", np.arange(7))  # not a property: left to Population.set (data)
    assert pop.get("tag").tolist() == list(range(7))
    set_rows(pop, "F", 2.0)  # one value for all: Population.set's
    assert objectives_of(pop).tolist() == [2.0] * 7
    with pytest.raises(Exception, match="do not match"):  # pymoo's own refusal
        set_rows(pop, "F", np.zeros((3, 2)))
    Y = rng.random((7, 4))
    set_designs(pop, Y)
    np.testing.assert_array_equal(pop.get("X"), Y)
    assert all(ind.X.base is None for ind in pop)


def test_keep_designs_leaves_the_designs():
    pop = Population.new("X", np.ones((3, 2)))
    before = [ind.X for ind in pop]
    assert KeepDesigns().do(None, pop) is pop
    assert all(ind.X is x for ind, x in zip(pop, before, strict=True))
