"""Optimiser comparison studies: registry, baselines, seeded runs, indicators, statistics, plots.

Typical flow (any pymoo problem)::

    records = [run_one(problem, name, {}, seed, n_evals, problem_name="zdt1")
               for name in ("nsga2", "random") for seed in range(5)]
    table = score_runs(records)                     # one normalised space per problem
    summarise(table); compare_to_baseline(table, "random"); best_algorithms(table)
    plot_convergence(table.traces("zdt1"))
"""

from __future__ import annotations

from tvaopt.compare.algorithms import (
    ALGORITHMS,
    PAPER_GA_N_EVALS,
    AlgorithmFactory,
    algorithm_parameters,
    make_algorithm,
)
from tvaopt.compare.baselines import (
    BASELINES,
    Baseline,
    BaselineResult,
    RandomSearch,
    WeightedMultistart,
    run_baseline,
)
from tvaopt.compare.eaf import attainment_surfaces, eaf_difference, median_attainment_surface
from tvaopt.compare.indicators import (
    ObjectiveSpace,
    build_space,
    hypervolume,
    igd_plus,
    indicator_trace,
    on_grid,
    reference_front,
)
from tvaopt.compare.plots import plot_attainment, plot_convergence, plot_eaf_difference
from tvaopt.compare.runner import RunRecord, run_one
from tvaopt.compare.scores import RunScore, ScoreTable, score_runs
from tvaopt.compare.statistics import (
    BestAlgorithm,
    Comparison,
    SummaryRow,
    best_algorithms,
    compare_to_baseline,
    holm,
    rank_sum_test,
    smallest_p_value,
    summarise,
    vargha_delaney_a12,
)

__all__ = [
    "ALGORITHMS",
    "BASELINES",
    "PAPER_GA_N_EVALS",
    "AlgorithmFactory",
    "Baseline",
    "BaselineResult",
    "BestAlgorithm",
    "Comparison",
    "ObjectiveSpace",
    "RandomSearch",
    "RunRecord",
    "RunScore",
    "ScoreTable",
    "SummaryRow",
    "WeightedMultistart",
    "algorithm_parameters",
    "attainment_surfaces",
    "best_algorithms",
    "build_space",
    "compare_to_baseline",
    "eaf_difference",
    "holm",
    "hypervolume",
    "igd_plus",
    "indicator_trace",
    "make_algorithm",
    "median_attainment_surface",
    "on_grid",
    "plot_attainment",
    "plot_convergence",
    "plot_eaf_difference",
    "rank_sum_test",
    "reference_front",
    "run_baseline",
    "run_one",
    "score_runs",
    "smallest_p_value",
    "summarise",
    "vargha_delaney_a12",
]
