"""Cost of the DMF GSA: MDR (m N + 1 evaluations) against SALib Sobol' (N (m + 2)).

Measured in one run on the DMF at one speed, normal inputs about the nominal design, CoV 0.1:
the wall time per design of the std functionals (closed form) and of the ptp functionals (grid
search + refinement), of an MDR analysis of all six, and of a Sobol' analysis at ``--sobol-N``,
with the ratios and the extrapolation to N = 2^14 (the acceptance run of
``benchmarks/gsa_dmf_table.py``). Usage::

    python benchmarks/bench_gsa.py [--speed 1200] [--sobol-N 1024]
"""

from __future__ import annotations

import argparse
import time

from tvaopt.problems import load_problem
from tvaopt.sensitivity import DMF_FUNCTIONALS, mdr, run_gsa, salib_problem_about, sobol

STD = [m for m in DMF_FUNCTIONALS if m.startswith("std")]
PTP = [m for m in DMF_FUNCTIONALS if m.startswith("ptp")]


def _timed(func, *args, **kwargs) -> float:
    t0 = time.perf_counter()
    func(*args, **kwargs)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--speed", type=float, default=1200.0)
    ap.add_argument("--sobol-N", type=int, default=2**10)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    problem = load_problem("dmf", speed=args.speed)
    salib = salib_problem_about(problem, "nominal")
    X = sobol.sample(salib, args.sobol_N, seed=args.seed)
    problem.measure(X[:8], list(DMF_FUNCTIONALS))  # warm-up

    t_std = _timed(problem.measure, X, STD) / len(X)
    t_ptp = _timed(problem.measure, X, PTP) / len(X)
    t_mdr = _timed(run_gsa, problem, "nominal", DMF_FUNCTIONALS)
    t_sob = _timed(run_gsa, problem, "nominal", DMF_FUNCTIONALS, method="sobol",
                   sobol_N=args.sobol_N, seed=args.seed)
    m = len(problem.var_names)
    n_mdr, n_sob = mdr.evaluations(m, 10), sobol.evaluations(m, args.sobol_N)
    n_full = sobol.evaluations(m, 2**14)
    print(f"DMF at {args.speed:g} rpm, {len(X)} designs")
    print(f"per design: std x3 {t_std * 1e6:8.1f} us   ptp x3 {t_ptp * 1e6:8.1f} us   "
          f"ratio ptp/std {t_ptp / t_std:6.1f}")
    print(f"MDR (N = 10, {n_mdr} evaluations):         {t_mdr:8.3f} s")
    print(f"Sobol (N = {args.sobol_N}, {n_sob} evaluations): {t_sob:8.3f} s   "
          f"ratio Sobol/MDR: time {t_sob / t_mdr:7.1f}, evaluations {n_sob / n_mdr:7.1f}")
    print(f"Sobol at N = 2^14 ({n_full} evaluations), extrapolated: "
          f"{t_sob * n_full / n_sob:7.1f} s (std only: {t_std * n_full:5.2f} s)")


if __name__ == "__main__":
    main()
