"""pymoo's NSGA-II, its operators reading and writing the individuals directly.

pymoo moves values in and out of a population's individuals through :meth:`Population.get`
and :meth:`Population.set`, which look every key up by name on every individual
(:mod:`tvaopt.compare._population` reads and writes them directly). In a single-speed
optimisation of the paper's setting (NSGA-II, 100 x 100, ``dmf``) pymoo's share of the run
is about 70%, and that bookkeeping leads its profile (``benchmarks/pymoo_run_split.py``).

:class:`NSGA2` here is pymoo's :class:`pymoo.algorithms.moo.nsga2.NSGA2` with the same
operators, each doing what pymoo's does but reading the individuals' ``X``, ``F`` and ``CV``
properties and their ``data`` directly:

- :func:`binary_tournament`: pymoo's tournament (``comp_by_dom_and_crowding``), decided for all
  pairs at once, drawing pymoo's random choice for each tie in the same order;
- :class:`SBX` and :class:`PM`: pymoo's simulated binary crossover and polynomial mutation,
  whose own ``_do`` makes the offspring, with the designs read and written directly;
- :class:`RankAndCrowding`: pymoo's survival, writing ``rank`` and ``crowding`` directly;
- :class:`KeepDesigns`: pymoo's ``NoRepair``, which sets every offspring's design to a copy of
  itself, without the copy;
- ``NSGA2._set_optimum``: pymoo's, reading feasibility once per individual.

The numbers are pymoo's: the same seed gives the same populations, to the bit, as pymoo's own
``NSGA2`` (``tests/compare/test_nsga2.py`` runs both on unconstrained, constrained,
three-objective and tie-heavy problems). Operators passed by the user are used as given.
"""

from __future__ import annotations

from copy import deepcopy
from typing import Any

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2 as PymooNSGA2
from pymoo.algorithms.moo.nsga2 import binary_tournament as pymoo_binary_tournament
from pymoo.core.population import Population
from pymoo.core.repair import NoRepair
from pymoo.core.variable import get
from pymoo.operators.crossover.sbx import SBX as PymooSBX
from pymoo.operators.mutation.pm import PM as PymooPM
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.operators.selection.tournament import TournamentSelection
from pymoo.operators.survival.rank_and_crowding import RankAndCrowding as PymooRankAndCrowding
from pymoo.util import default_random_state
from pymoo.util.display.multi import MultiObjectiveOutput
from pymoo.util.randomized_argsort import randomized_argsort

from tvaopt.compare._population import designs_of, objectives_of, set_designs

__all__ = ["NSGA2", "PM", "SBX", "KeepDesigns", "RankAndCrowding", "binary_tournament"]


def binary_tournament(pop: Any, P: np.ndarray, algorithm: Any, **kwargs: Any) -> np.ndarray:
    """pymoo's NSGA-II binary tournament for all pairs of ``P`` at once.

    Pair ``(a, b)``: if either is infeasible (``CV > 0``), the smaller ``CV`` wins; if both are
    feasible, the one that Pareto-dominates the other wins, else the larger crowding distance.
    A tie is broken by ``algorithm.random_state.choice([a, b])``, drawn for the tied pairs in
    the order of ``P``'s rows, as pymoo's loop draws them: the same winners for the same
    generator. Comparisons with NaN are false in both, so NaN ties as in pymoo.

    Tournament types other than ``comp_by_dom_and_crowding``, and populations with a feasible
    individual that has no crowding distance, are left to pymoo's function (pymoo's survival
    gives every feasible survivor one; an infeasible individual has none and needs none).

    Returns
    -------
    numpy.ndarray
        Winners' indices, shape ``(len(P), 1)``, integers.
    """
    n_tournaments, n_parents = P.shape
    if n_parents != 2:
        raise ValueError("Only implemented for binary tournament!")
    cv = np.array([ind.CV[0] for ind in pop])
    crowding = [ind.data.get("crowding") for ind in pop]
    if algorithm.tournament_type != "comp_by_dom_and_crowding" or any(
            c is None and not v > 0.0 for c, v in zip(crowding, cv, strict=True)):
        return pymoo_binary_tournament(pop, P, algorithm, **kwargs)
    a, b = P[:, 0], P[:, 1]
    F = objectives_of(pop)
    cd = np.array([np.nan if c is None else c for c in crowding], dtype=float)  # read if feasible
    S = np.full(n_tournaments, -1, dtype=np.int64)
    tied = np.zeros(n_tournaments, dtype=bool)

    infeasible = (cv[a] > 0.0) | (cv[b] > 0.0)
    less, more = infeasible & (cv[a] < cv[b]), infeasible & (cv[a] > cv[b])
    S[less], S[more] = a[less], b[more]
    tied |= infeasible & ~less & ~more

    Fa, Fb = F[a], F[b]
    a_better, b_better = (Fa < Fb).any(axis=1), (Fb < Fa).any(axis=1)
    feasible = ~infeasible
    a_dominates = feasible & a_better & ~b_better
    b_dominates = feasible & b_better & ~a_better
    S[a_dominates], S[b_dominates] = a[a_dominates], b[b_dominates]
    by_crowding = feasible & ~a_dominates & ~b_dominates
    larger, smaller = by_crowding & (cd[a] > cd[b]), by_crowding & (cd[a] < cd[b])
    S[larger], S[smaller] = a[larger], b[smaller]
    tied |= by_crowding & ~larger & ~smaller

    random_state = algorithm.random_state
    for i in np.flatnonzero(tied):
        S[i] = random_state.choice([a[i], b[i]])
    return S[:, None]


def _crossover_do(self: Any, problem: Any, pop: Any, parents: Any = None, *args: Any,
                  random_state: Any = None, **kwargs: Any) -> Population:
    """pymoo's ``Crossover.do``, reading the parents' designs through their ``X`` and
    writing the offspring's with :func:`set_designs`."""
    if parents is not None:
        pop = [pop[mating] for mating in parents]
    n_parents, n_offsprings = self.n_parents, self.n_offsprings
    n_matings, n_var = len(pop), problem.n_var
    X = np.swapaxes(np.array([[parent.X for parent in mating] for mating in pop]), 0, 1)
    if self.vtype is not None:
        X = X.astype(self.vtype)
    Xp = np.empty(shape=(n_offsprings, n_matings, n_var), dtype=X.dtype)
    prob = get(self.prob, size=n_matings)
    cross = random_state.random(n_matings) < prob
    if np.any(cross):
        Q = self._do(problem, X, *args, random_state=random_state, **kwargs)
        assert Q.shape == (n_offsprings, n_matings, problem.n_var), \
            "Shape is incorrect of crossover impl."
        Xp[:, cross] = Q[:, cross]
    for k in np.flatnonzero(~cross):
        if n_offsprings < n_parents:
            s = random_state.choice(np.arange(self.n_parents), size=n_offsprings,
                                    replace=False)
        elif n_offsprings == n_parents:
            s = np.arange(n_parents)
        else:
            s = []
            while len(s) < n_offsprings:
                s.extend(random_state.permutation(n_parents))
            s = s[:n_offsprings]
        Xp[:, k] = np.copy(X[s, k])
    Xp = Xp.reshape(-1, X.shape[-1])
    off = Population.empty(len(Xp))
    set_designs(off, Xp)
    return off


class SBX(PymooSBX):
    """pymoo's simulated binary crossover (:class:`pymoo.operators.crossover.sbx.SBX`, the same
    parameters and draws), reading and writing the designs directly."""

    do = default_random_state(_crossover_do)


class PM(PymooPM):
    """pymoo's polynomial mutation (:class:`pymoo.operators.mutation.pm.PM`, the same
    parameters and draws), reading and writing the designs directly."""

    @default_random_state
    def do(self, problem: Any, pop: Any, inplace: bool = True, *args: Any,
           random_state: Any = None, **kwargs: Any) -> Any:
        """pymoo's ``Mutation.do`` with :func:`designs_of` and :func:`set_designs`."""
        if not inplace:
            pop = deepcopy(pop)
        n_mut = len(pop)
        X = designs_of(pop)
        Xp = self._do(problem, X, *args, random_state=random_state, **kwargs)
        prob = get(self.prob, size=n_mut)
        mut = random_state.random(size=n_mut) <= prob
        set_designs(pop[mut], Xp[mut])
        return pop


class RankAndCrowding(PymooRankAndCrowding):
    """pymoo's NSGA-II survival (non-dominated sorting, crowding distance of the split front,
    its random tie order), reading the objectives and writing ``rank`` and ``crowding``
    into each individual's ``data`` directly (where ``Individual.set`` puts them)."""

    def _do(self, problem: Any, pop: Any, *args: Any, random_state: Any = None,
            n_survive: int | None = None, **kwargs: Any) -> Population:
        F = objectives_of(pop).astype(float, copy=False)
        survivors: list[int] = []
        fronts = self.nds.do(F, n_stop_if_ranked=n_survive)
        for k, front in enumerate(fronts):
            I = np.arange(len(front))  # noqa: E741 (pymoo's name)
            if len(survivors) + len(I) > n_survive:
                n_remove = len(survivors) + len(front) - n_survive
                crowding_of_front = self.crowding_func.do(F[front, :], n_remove=n_remove)
                I = randomized_argsort(crowding_of_front, order="descending",  # noqa: E741
                                       method="numpy", random_state=random_state)
                I = I[:-n_remove]  # noqa: E741
            else:
                crowding_of_front = self.crowding_func.do(F[front, :], n_remove=0)
            for j, i in enumerate(front):
                data = pop[i].data
                data["rank"] = k
                data["crowding"] = crowding_of_front[j]
            survivors.extend(front[I])
        return pop[survivors]


class KeepDesigns(NoRepair):
    """pymoo's ``NoRepair`` (the designs as they are) without setting each design to a copy
    of itself."""

    def do(self, problem: Any, pop: Any, **kwargs: Any) -> Any:
        return pop


class NSGA2(PymooNSGA2):
    """pymoo's NSGA-II (:class:`pymoo.algorithms.moo.nsga2.NSGA2`, the same parameters and the
    same numbers) with the operators of this module as its defaults.

    Parameters
    ----------
    pop_size, sampling, selection, crossover, mutation, survival, output
        As pymoo's; ``None`` takes this module's counterpart of pymoo's default
        (``TournamentSelection(binary_tournament)``, ``SBX(eta=15, prob=0.9)``,
        ``PM(eta=20)``, ``RankAndCrowding()``).
    **kwargs
        pymoo's :class:`~pymoo.algorithms.base.genetic.GeneticAlgorithm` keywords; without a
        ``repair``, :class:`KeepDesigns`.
    """

    def __init__(self, pop_size: int = 100, sampling: Any = None, selection: Any = None,
                 crossover: Any = None, mutation: Any = None, survival: Any = None,
                 output: Any = None, **kwargs: Any) -> None:
        if kwargs.get("repair") is None:
            kwargs["repair"] = KeepDesigns()
        super().__init__(
            pop_size=pop_size,
            sampling=FloatRandomSampling() if sampling is None else sampling,
            selection=(TournamentSelection(func_comp=binary_tournament)
                       if selection is None else selection),
            crossover=SBX(eta=15, prob=0.9) if crossover is None else crossover,
            mutation=PM(eta=20) if mutation is None else mutation,
            survival=RankAndCrowding() if survival is None else survival,
            output=MultiObjectiveOutput() if output is None else output,
            **kwargs)

    def _set_optimum(self, **kwargs: Any) -> None:
        """pymoo's: the least infeasible individual if none is feasible, else the first
        front, with each individual's ``FEAS`` and ``CV`` read once."""
        pop = self.pop
        if not any(np.any(ind.FEAS) for ind in pop):
            self.opt = pop[[np.argmin(np.array([ind.CV for ind in pop]))]]
        else:
            self.opt = pop[np.array([ind.data.get("rank") for ind in pop]) == 0]
