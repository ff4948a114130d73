"""Where a single-speed NSGA-II run of the paper's setting spends its time. Usage::

    python benchmarks/pymoo_run_split.py [--repeats 5]

The paper's optimiser setting (``paper_ga``: NSGA-II, population 100, 100 generations) on
``dmf`` at 1200 rpm, exact solver, seed 1, as the paper run's studies build it. Prints the
best wall time, the time inside the problem's evaluation (tvaopt's simulator, from pymoo's
call of ``_evaluate`` to its return) and the rest: pymoo's own mating, survival, duplicate
elimination and bookkeeping.

The duplicate elimination reads the designs straight from the individuals
(:func:`tvaopt.compare.algorithms.designs_of`): an earlier measurement here found 0.973 s
against 0.997 s a run for it, within the noise of that day; ``benchmarks/duplicate_check.py``
compares the two ways alternately, in CPU time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from pymoo.optimize import minimize

from tvaopt.compare.algorithms import make_algorithm
from tvaopt.problems import load_problem


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    problem = load_problem("dmf", speed=1200)
    spent = {"evaluate": 0.0}
    evaluate = problem._evaluate

    def timed(X, out, *a, **k):
        t0 = time.perf_counter()
        try:
            return evaluate(X, out, *a, **k)
        finally:
            spent["evaluate"] += time.perf_counter() - t0

    problem._evaluate = timed
    best, in_eval = np.inf, 0.0
    for _ in range(args.repeats):
        spent["evaluate"] = 0.0
        t0 = time.perf_counter()
        minimize(problem, make_algorithm("paper_ga", 2), ("n_gen", 100), seed=1)
        wall = time.perf_counter() - t0
        if wall < best:
            best, in_eval = wall, spent["evaluate"]
    print(f"paper_ga (NSGA-II 100 x 100) on dmf at 1200 rpm, best of {args.repeats}: "
          f"{best:.3f} s; evaluation {in_eval:.3f} s ({in_eval / best:.0%}), pymoo's own "
          f"{best - in_eval:.3f} s ({1 - in_eval / best:.0%})")


if __name__ == "__main__":
    main()
