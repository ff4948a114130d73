"""pymoo's NSGA-II against tvaopt's (:mod:`tvaopt.compare.nsga2`: the same operators, reading
and writing the individuals directly), in one process, alternately. Usage::

    python benchmarks/nsga2_operators.py [--rounds 7]

The paper's optimiser setting (``paper_ga``: NSGA-II, population 100, 100 generations) on
``dmf`` at 1200 rpm, exact solver, seed 1, on one thread (as in a worker of the paper run),
each evaluation logged as tvaopt's runs log it. "pymoo" is pymoo's ``NSGA2`` with tvaopt's
duplicate check (:func:`tvaopt.compare._population.designs_of`) and the logging evaluator
setting its outputs through ``Population.set`` (both as before ``tvaopt.compare.nsga2``);
"tvaopt" is what ``paper_ga`` builds now, with the evaluator of tvaopt's runs. Prints the best
and median CPU time of each, the ratios, the time inside the problem's evaluation, and
whether the two runs made the same evaluations (every design and objective, to the bit).
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2 as PymooNSGA2
from pymoo.core.duplicate import DefaultDuplicateElimination
from pymoo.optimize import minimize

from tvaopt.compare._archive import EvaluationLog, LoggingEvaluator
from tvaopt.compare._population import designs_of
from tvaopt.compare.algorithms import make_algorithm
from tvaopt.problems import load_problem


class PopulationSetEvaluator(LoggingEvaluator):
    """The logging evaluator as it was: outputs set and read through ``Population``."""

    def _eval(self, problem, pop, evaluate_values_of, **kwargs):
        X = pop.get("X")
        out = problem.evaluate(X, return_values_of=evaluate_values_of,
                               return_as_dictionary=True, **kwargs)
        for key, val in out.items():
            if val is not None:
                pop.set(key, val)
        pop.apply(lambda ind: ind.evaluated.update(out.keys()))
        F = out["F"] if out.get("F") is not None else pop.get("F")
        self.log.add(X, F, out.get("G"), out.get("H"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    numba.set_num_threads(1)
    problem = load_problem("dmf", speed=1200)
    spent = {"evaluate": 0.0}
    evaluate = problem._evaluate

    def timed(X, out, *a, **k):
        t0 = time.process_time()
        try:
            return evaluate(X, out, *a, **k)
        finally:
            spent["evaluate"] += time.process_time() - t0

    problem._evaluate = timed
    ways = {
        "pymoo": (lambda: PymooNSGA2(
            pop_size=100, eliminate_duplicates=DefaultDuplicateElimination(func=designs_of)),
            PopulationSetEvaluator),
        "tvaopt": (lambda: make_algorithm("paper_ga", 2), LoggingEvaluator),
    }
    times: dict[str, list[float]] = {name: [] for name in ways}
    in_eval: dict[str, list[float]] = {name: [] for name in ways}
    logs = {}
    for _ in range(args.rounds):
        for name, (make, evaluator) in ways.items():
            log = EvaluationLog(problem.n_var, problem.n_obj)
            spent["evaluate"] = 0.0
            t0 = time.process_time()
            minimize(problem, make(), ("n_gen", 100), seed=1, evaluator=evaluator(log))
            times[name].append(time.process_time() - t0)
            in_eval[name].append(spent["evaluate"])
            logs[name] = log.arrays()
    print(f"paper_ga (NSGA-II 100 x 100) on dmf at 1200 rpm, 1 thread, {args.rounds} rounds "
          "alternating, CPU time:")
    for name in ways:
        t = np.array(times[name])
        print(f"  {name:6s} best {t.min():.3f} s, median {np.median(t):.3f} s; "
              f"evaluation {np.median(in_eval[name]):.3f} s (median), the rest "
              f"{np.median(t - np.array(in_eval[name])):.3f} s")
    same = all(np.array_equal(a, b) for a, b in zip(logs["pymoo"], logs["tvaopt"], strict=True))
    print(f"  ratio of the bests {min(times['pymoo']) / min(times['tvaopt']):.3f}x, of the "
          f"medians {np.median(times['pymoo']) / np.median(times['tvaopt']):.3f}x; "
          f"the same evaluations: {same}")


if __name__ == "__main__":
    main()
