"""Problem-level benchmarks (issue: absorber designs as pymoo Problems).

Prints, in one run:

1. hypervolume of the paper's optimiser setting (NSGA2, population 100, 100 generations,
   seed 1, exact solver) on ``dmf`` at 800 and 1400 rpm, against a 10x larger budget
   (population 100, 1000 generations, seed 1), with one reference point for both;
2. one population evaluation of 100 designs on ``dmf_range`` (29 speeds), exact vs ivp;
3. a full paper-budget run (10,000 evaluations) on ``dmf`` at 1400 rpm, exact, and the ivp
   equivalent extrapolated from a measured subset (labelled as such).

Usage: ``python benchmarks/bench_problems.py [--quick]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from moocore import hypervolume
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize

from tvaopt.problems import load_problem


def timed(f, *args, repeat: int = 1, **kwargs):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f(*args, **kwargs)
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="skip the 10x-budget runs")
    args = ap.parse_args()

    print("1. hypervolume, paper budget vs 10x budget (dmf, NSGA2 pop 100, seed 1)")
    if not args.quick:
        for speed in (800, 1400):
            p = load_problem("dmf", speed=speed)
            t1, r1 = timed(minimize, p, NSGA2(pop_size=100), ("n_gen", 100), seed=1)
            t10, r10 = timed(minimize, p, NSGA2(pop_size=100), ("n_gen", 1000), seed=1)
            ref = np.vstack([r1.F, r10.F]).max(axis=0) * 1.1
            hv1, hv10 = hypervolume(r1.F, ref=ref), hypervolume(r10.F, ref=ref)
            print(f"   {speed} rpm: HV(10^4 evals) = {hv1:.4f}, HV(10^5 evals) = {hv10:.4f}, "
                  f"ratio = {hv1 / hv10:.5f} (ref point {np.round(ref, 3).tolist()}); "
                  f"min std(Tg) {r1.F[:, 0].min():.3f} vs {r10.F[:, 0].min():.3f} N m; "
                  f"{t1:.2f} s vs {t10:.2f} s")

    print("2. one population evaluation, dmf_range, 100 designs x 29 speeds")
    p = load_problem("dmf_range")
    X = np.random.default_rng(0).uniform(p.xl, p.xu, (100, p.n_var))
    p.evaluate(X)
    t_ex, _ = timed(p.evaluate, X, repeat=5)
    pi = load_problem("dmf_range", solver="ivp")
    n_sub = 4
    t_iv_sub, _ = timed(pi.evaluate, X[:n_sub])
    t_iv = t_iv_sub * 100 / n_sub
    print(f"   exact: {t_ex * 1e3:.1f} ms (target <= 50 ms)")
    print(f"   ivp (RK45, 1e-5): {t_iv:.1f} s, EXTRAPOLATED from {n_sub} designs "
          f"({t_iv_sub:.2f} s measured); ratio {t_iv / t_ex:.0f}x")

    print("3. full paper-budget run (10,000 evaluations), dmf at 1400 rpm")
    p = load_problem("dmf", speed=1400)
    t_run, res = timed(minimize, p, NSGA2(pop_size=100), ("n_gen", 100), seed=1)
    print(f"   exact: {t_run:.2f} s (target <= 2 s), {res.algorithm.evaluator.n_eval} evals")
    pi = load_problem("dmf", speed=1400, solver="ivp")
    Xs = np.random.default_rng(1).uniform(pi.xl, pi.xu, (20, 4))
    t_sub, _ = timed(pi.evaluate, Xs)
    t_full = t_sub / 20 * 10_000
    print(f"   ivp (RK45, 1e-5): {t_full:.0f} s, EXTRAPOLATED from 20 evaluations "
          f"({t_sub:.2f} s measured); ratio {t_full / t_run:.0f}x")


if __name__ == "__main__":
    main()
