"""pymoo's duplicate elimination reading the designs through ``Population.get`` (its
default) against :func:`tvaopt.compare.algorithms.designs_of` (what tvaopt's algorithms
use). Usage::

    python benchmarks/duplicate_check.py [--rounds 7]

The paper's optimiser setting (``paper_ga``: NSGA-II, population 100, 100 generations) on
``dmf`` at 1200 rpm, exact solver, seed 1, both ways alternately; prints the best CPU time of
each, the ratio, and whether the two fronts are the same.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from pymoo.core.duplicate import DefaultDuplicateElimination
from pymoo.optimize import minimize

from tvaopt.compare.algorithms import make_algorithm
from tvaopt.problems import load_problem


def _with_pymoos_check(alg):
    """``alg`` with pymoo's own default duplicate check, wherever the GA holds it."""
    check = DefaultDuplicateElimination()
    alg.eliminate_duplicates = check
    alg.mating.eliminate_duplicates = check
    alg.initialization.eliminate_duplicates = check
    return alg


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    problem = load_problem("dmf", speed=1200)
    ways = {"Population.get": _with_pymoos_check, "designs_of": lambda alg: alg}
    best = dict.fromkeys(ways, np.inf)
    fronts = {}
    for _ in range(args.rounds):
        for name, way in ways.items():
            alg = way(make_algorithm("paper_ga", 2))
            t0 = time.process_time()
            res = minimize(problem, alg, ("n_gen", 100), seed=1)
            best[name] = min(best[name], time.process_time() - t0)
            fronts[name] = (res.X, res.F)
    print(f"paper_ga (NSGA-II 100 x 100) on dmf at 1200 rpm, best of {args.rounds}:")
    for name in ways:
        print(f"  duplicate check through {name:15s} {best[name]:.3f} s CPU")
    (xa, fa), (xb, fb) = fronts.values()
    print(f"  ratio {best['Population.get'] / best['designs_of']:.3f}x; the same front: "
          f"{np.array_equal(xa, xb) and np.array_equal(fa, fb)}")


if __name__ == "__main__":
    main()
