"""A small study end to end on ZDT1 and ZDT2 with every registered algorithm (slow)."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from pymoo.problems import get_problem

from tvaopt.compare import (
    ALGORITHMS,
    best_algorithms,
    compare_to_baseline,
    plot_attainment,
    plot_convergence,
    run_one,
    score_runs,
    summarise,
)

NAMES = [n for n in ALGORITHMS
         if n != "agemoea2" or importlib.util.find_spec("numba") is not None]


@pytest.mark.slow
def test_small_study():
    records = []
    for pname in ("zdt1", "zdt2"):
        problem = get_problem(pname, n_var=10)
        for name in NAMES:
            params = {} if name in ("random", "weighted_multistart", "paper_ga") else \
                {"pop_size": 50}
            # 7 seeds: with 5, Holm over 6 comparisons cannot reach 0.05 (smallest_p_value)
            for seed in range(7):
                records.append(run_one(problem, name, params, seed, 1500, record_every=100,
                                       problem_name=pname))
    table = score_runs(records)
    rows = summarise(table)
    assert len(rows) == 2 * len(NAMES)
    verdicts = {(c.problem, c.algorithm): c.verdict for c in compare_to_baseline(table, "random")}
    igd = {(c.problem, c.algorithm): c.verdict
           for c in compare_to_baseline(table, "random", indicator="igd_plus")}
    # No optimiser is worse than random search. On ZDT2 (concave) several runs of some EAs
    # still have zero hypervolume after 1500 evaluations, tied with random search, so only
    # NSGA-II, MOEA/D and the multi-start are significantly better there in hypervolume.
    # IGD+ still separates them: every optimiser is significantly better there.
    assert "worse" not in verdicts.values()
    assert set(igd.values()) == {"better"}
    for pname in ("zdt1", "zdt2"):
        for name in ("nsga2", "moead", "weighted_multistart"):
            assert verdicts[pname, name] == "better"
    best = best_algorithms(table)
    assert [b.problem for b in best] == ["zdt1", "zdt2"]
    for pname in ("zdt1", "zdt2"):
        traces = table.traces(pname)
        for runs in traces.values():
            assert all(np.all(np.diff(v) >= -1e-12) for _, v in runs)  # archive HV never drops
        plot_convergence(traces)
        plot_attainment({a: [r.F for r in records if r.problem == pname and r.algorithm == a]
                         for a in ("nsga2", "random")})
