"""Multi-objective optimisers by name: an explicit registry of pymoo algorithms and baselines.

:data:`ALGORITHMS` maps a name to an :class:`AlgorithmFactory`; :func:`make_algorithm` builds
one. Unlike pymoo, whose constructors swallow any keyword through ``**kwargs`` (a typo such
as ``pop_sise=50`` is silently kept), a factory accepts only the named parameters of the
algorithm's constructor (read from its signature), the base-class keywords it forwards
(``n_offsprings``, ``eliminate_duplicates``, ``repair``), and its own extras; anything else is
an :class:`~tvaopt.errors.InputError` listing the allowed names. Keywords that belong to the
run (``seed``, ``termination``, ``callback``, ``evaluator``, ...) are not algorithm parameters:
:func:`tvaopt.compare.runner.run_one` sets them.

Not registered: R-NSGA-II (``rnsga2``) needs aspiration points and converges to the regions
near them by design, so its front is not comparable by hypervolume or IGD+ with methods that
approximate the whole front.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from pymoo.algorithms.moo.moead import MOEAD
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.algorithms.moo.sms import SMSEMOA
from pymoo.core.duplicate import DefaultDuplicateElimination
from pymoo.decomposition.asf import ASF
from pymoo.decomposition.pbi import PBI
from pymoo.decomposition.tchebicheff import Tchebicheff
from pymoo.decomposition.weighted_sum import WeightedSum

from tvaopt.compare._checks import check_int
from tvaopt.compare._population import designs_of
from tvaopt.compare._refdirs import simplex_points
from tvaopt.compare.baselines import RandomSearch, WeightedMultistart
from tvaopt.compare.nsga2 import NSGA2
from tvaopt.errors import InputError, pop_options, unknown_name

#: Keywords owned by the run, never by the algorithm's configuration.
RUN_KEYWORDS = frozenset({
    "termination", "output", "display", "callback", "archive", "save_history", "verbose",
    "seed", "evaluator", "return_least_infeasible", "progress",
})
#: Keywords of :class:`pymoo.algorithms.base.genetic.GeneticAlgorithm` reached via ``**kwargs``.
GA_FORWARDED = frozenset({"n_offsprings", "eliminate_duplicates", "repair"})

#: MOEA/D decompositions by name (an instance is accepted too).
DECOMPOSITIONS: dict[str, Callable[[], Any]] = {
    "tchebicheff": Tchebicheff, "pbi": PBI, "weighted_sum": WeightedSum, "asf": ASF,
}

#: Generations of the paper's GA; with :data:`PAPER_GA_POP_SIZE` its budget is about
#: :data:`PAPER_GA_N_EVALS` evaluations (MATLAB ``gamultiobj`` also evaluates the initial
#: population).
PAPER_GA_POP_SIZE = 100
PAPER_GA_GENERATIONS = 100
PAPER_GA_N_EVALS = PAPER_GA_POP_SIZE * PAPER_GA_GENERATIONS


def _load_agemoea2() -> type:
    try:
        from pymoo.algorithms.moo import age, age2
    except Exception as exc:  # pymoo raises a bare Exception when numba is missing
        raise ImportError("algorithm 'agemoea2' needs numba, which is not installed "
                          "(pip install numba); pymoo says: " + str(exc)) from exc
    cache_numba_functions(age, age2)
    return age2.AGEMOEA2


def cache_numba_functions(*modules: Any) -> list[str]:
    """Turn on numba's on-disk cache for the jitted functions of ``modules`` (and their
    classes' static methods) that were compiled without it.

    pymoo's AGE-MOEA(-II) survival compiles its numba helpers anew in every process (about
    8 s here, on the first generation of every run in a new worker); cached, a later process
    loads them. The cache is numba's own, keyed on the source file's stamp and each
    function's bytecode, so a pymoo upgrade recompiles; where no cache folder is writable
    (numba's locators: beside the source, then the user's cache) a function is left as it
    was. Returns the names of the functions whose caching was turned on.
    """
    from numba.core.caching import NullCache
    from numba.core.registry import CPUDispatcher

    found: list[tuple[str, Any]] = []
    for module in modules:
        for name, obj in vars(module).items():
            if isinstance(obj, type) and obj.__module__ == module.__name__:
                found += [(f"{name}.{k}", v.__func__) for k, v in vars(obj).items()
                          if isinstance(v, staticmethod)]
            else:
                found.append((name, obj))
    out = []
    for name, obj in found:
        if isinstance(obj, CPUDispatcher) and isinstance(obj._cache, NullCache):
            try:
                obj.enable_caching()
            except RuntimeError:  # numba: no writable cache folder for this file
                continue
            out.append(name)
    return out


def _duplicate_check(value: Any) -> Any:
    """pymoo's default duplicate elimination (``True``) as the same check, reading the
    designs with :func:`designs_of`; ``False`` and custom objects are left to pymoo."""
    if isinstance(value, bool) and value:
        return DefaultDuplicateElimination(func=designs_of)
    return value


@dataclass(frozen=True)
class AlgorithmFactory:
    """Builds one registered optimiser from checked parameters.

    Attributes
    ----------
    name : str
        Registry name (used in error messages).
    load : callable
        Returns the class (lazily, for classes with optional dependencies).
    defaults : mapping
        Parameter values the factory sets unless given.
    forwarded : frozenset of str
        Base-class keywords the constructor passes on through ``**kwargs``.
    excluded : frozenset of str
        Constructor parameters the factory sets itself (not user parameters).
    extra : frozenset of str
        Parameters that are not constructor arguments, consumed by ``prepare``.
    prepare : callable or None
        ``prepare(n_obj, params) -> kwargs`` turns checked parameters into constructor keywords.
    """

    name: str
    load: Callable[[], type]
    defaults: Mapping[str, Any] = field(default_factory=dict)
    forwarded: frozenset[str] = frozenset()
    excluded: frozenset[str] = frozenset()
    extra: frozenset[str] = frozenset()
    prepare: Callable[[int, dict[str, Any]], dict[str, Any]] | None = None

    def parameters(self) -> tuple[str, ...]:
        """The parameter names this algorithm accepts, sorted."""
        sig = inspect.signature(self.load().__init__)
        named = {p.name for p in sig.parameters.values()
                 if p.name != "self" and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
        return tuple(sorted((named | self.forwarded | self.extra) - self.excluded - RUN_KEYWORDS))

    def __call__(self, n_obj: int, **params: Any) -> Any:
        """Build the optimiser for a problem with ``n_obj`` objectives."""
        where = f"algorithm {self.name!r}"
        n_obj = check_int(n_obj, "n_obj", minimum=2, where=where)
        allowed = self.parameters()  # read from the constructor's signature
        pop_options(params, allowed, where=where)
        kwargs = {**self.defaults, **params}
        for key in ("pop_size", "n_offsprings"):
            if kwargs.get(key) is not None:
                check_int(kwargs[key], key, minimum=2 if key == "pop_size" else 1, where=where)
        if "eliminate_duplicates" in allowed:  # True is also pymoo's default
            kwargs["eliminate_duplicates"] = _duplicate_check(
                kwargs.get("eliminate_duplicates", True))
        if self.prepare is not None:
            kwargs = self.prepare(n_obj, kwargs)
        return self.load()(**kwargs)


def _nsga3(n_obj: int, kwargs: dict[str, Any]) -> dict[str, Any]:
    kwargs["ref_dirs"] = simplex_points(n_obj, kwargs["pop_size"])
    return kwargs


def _moead(n_obj: int, kwargs: dict[str, Any]) -> dict[str, Any]:
    pop_size = kwargs.pop("pop_size")
    where = "algorithm 'moead'"
    # pymoo's default of 20 neighbours would exceed a small population
    n_neighbors = kwargs.get("n_neighbors", min(20, pop_size))
    if check_int(n_neighbors, "n_neighbors", minimum=2, where=where) > pop_size:
        raise InputError("n_neighbors", n_neighbors, f"an integer in [2, pop_size = {pop_size}]",
                         where=where)
    kwargs["n_neighbors"] = n_neighbors
    decomposition = kwargs.get("decomposition")
    if isinstance(decomposition, str):
        if decomposition not in DECOMPOSITIONS:
            raise unknown_name("decomposition", decomposition, DECOMPOSITIONS, where=where)
        kwargs["decomposition"] = DECOMPOSITIONS[decomposition]()
    kwargs["ref_dirs"] = simplex_points(n_obj, pop_size)
    return kwargs


#: The optimisers by name. ``paper_ga`` is NSGA-II with a population of 100, the closest pymoo
#: counterpart of the paper's MATLAB ``gamultiobj`` run (population 100, 100 generations, elite
#: count 4, Pareto fraction 1). The mapping is approximate: NSGA-II's elitism keeps the best
#: fronts of parents plus offspring rather than 4 elite individuals, a Pareto fraction of 1
#: corresponds to NSGA-II letting the first front fill the whole population, and the variation
#: operators differ (SBX and polynomial mutation vs. MATLAB's intermediate crossover and
#: adaptive feasible mutation). Run it with :data:`PAPER_GA_N_EVALS` evaluations.
#:
#: ``nsga3`` and ``moead`` take ``pop_size`` (default 100) and build that many reference
#: directions (Das-Dennis when a lattice has exactly that many points, as always for two
#: objectives, else Riesz s-energy with a fixed seed). ``moead`` defaults to
#: ``n_neighbors = min(20, pop_size)`` and rejects more neighbours than the population;
#: ``decomposition`` is a name from :data:`DECOMPOSITIONS` or a pymoo instance (pymoo's
#: default: Tchebycheff for two objectives, PBI for more). MOEA/D does not handle constraints.
ALGORITHMS: dict[str, AlgorithmFactory] = {
    "nsga2": AlgorithmFactory("nsga2", lambda: NSGA2, forwarded=GA_FORWARDED),
    "paper_ga": AlgorithmFactory("paper_ga", lambda: NSGA2, forwarded=GA_FORWARDED,
                                 defaults={"pop_size": PAPER_GA_POP_SIZE}),
    "nsga3": AlgorithmFactory("nsga3", lambda: NSGA3, forwarded=frozenset({"repair"}),
                              defaults={"pop_size": 100}, excluded=frozenset({"ref_dirs"}),
                              prepare=_nsga3),
    "smsemoa": AlgorithmFactory("smsemoa", lambda: SMSEMOA, forwarded=frozenset({"repair"})),
    "agemoea2": AlgorithmFactory("agemoea2", _load_agemoea2, forwarded=frozenset({"repair"})),
    "moead": AlgorithmFactory("moead", lambda: MOEAD, forwarded=frozenset({"repair"}),
                              defaults={"pop_size": 100}, excluded=frozenset({"ref_dirs"}),
                              extra=frozenset({"pop_size"}), prepare=_moead),
    "random": AlgorithmFactory("random", lambda: RandomSearch),
    "weighted_multistart": AlgorithmFactory("weighted_multistart", lambda: WeightedMultistart),
}


def make_algorithm(name: str, n_obj: int, **params: Any) -> Any:
    """Build the optimiser ``name`` for a problem with ``n_obj`` objectives.

    Parameters
    ----------
    name : str
        A key of :data:`ALGORITHMS`.
    n_obj : int
        Number of objectives (>= 2), needed for reference directions.
    **params
        Algorithm parameters; see :func:`algorithm_parameters` for the allowed names.

    Returns
    -------
    pymoo.core.algorithm.Algorithm or tvaopt.compare.baselines.Baseline

    Raises
    ------
    tvaopt.errors.InputError
        Unknown name or parameter (the message lists the allowed ones), or a bad value.
    """
    if name not in ALGORITHMS:
        raise unknown_name("algorithm", name, ALGORITHMS, where="make_algorithm")
    return ALGORITHMS[name](n_obj, **params)


def algorithm_parameters(name: str) -> tuple[str, ...]:
    """The parameter names accepted by algorithm ``name`` (for validating configs up front)."""
    if name not in ALGORITHMS:
        raise unknown_name("algorithm", name, ALGORITHMS, where="algorithm_parameters")
    return ALGORITHMS[name].parameters()
