"""Where a single-speed NSGA-II run of the paper's setting spends its time, and what
tvaopt's duplicate elimination saves. Usage::

    python benchmarks/pymoo_run_split.py [--repeats 5]

The paper's optimiser setting (NSGA-II, population 100, 100 generations) on ``dmf`` at
1200 rpm, exact solver, seed 1, in one process, alternating:

- ``pymoo default``: ``NSGA2(pop_size=100)`` with pymoo's own duplicate elimination;
- ``tvaopt``: :func:`tvaopt.compare.algorithms.make_algorithm` (``paper_ga``), whose
  duplicate elimination reads the designs directly (same decisions).

Prints the best wall time of each, their ratio, the time inside the problem's evaluation
(tvaopt's simulator) and the rest (pymoo's mating, survival, duplicate elimination,
bookkeeping), and checks that both runs give the same front.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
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
    builds = {"pymoo default": lambda: NSGA2(pop_size=100),
              "tvaopt": lambda: make_algorithm("paper_ga", 2)}
    best: dict[str, float] = {}
    in_eval: dict[str, float] = {}
    fronts = {}
    for _ in range(args.repeats):
        for name, build in builds.items():
            spent["evaluate"] = 0.0
            t0 = time.perf_counter()
            res = minimize(problem, build(), ("n_gen", 100), seed=1)
            wall = time.perf_counter() - t0
            if wall < best.get(name, np.inf):
                best[name], in_eval[name] = wall, spent["evaluate"]
            fronts[name] = res.F
    same = np.array_equal(fronts["pymoo default"], fronts["tvaopt"])
    print(f"NSGA-II 100 x 100 on dmf at 1200 rpm, best of {args.repeats} (alternating):")
    for name in builds:
        print(f"  {name:14s} {best[name]:6.3f} s   evaluation {in_eval[name]:6.3f} s   "
              f"pymoo's own {best[name] - in_eval[name]:6.3f} s")
    print(f"  pymoo default / tvaopt: {best['pymoo default'] / best['tvaopt']:.3f}x; "
          f"same front: {same}")


if __name__ == "__main__":
    main()
