"""Compiled solver benchmark (issue 10): the nonlinear arc-spring DMF, compiled against ivp.

Prints, in one run:

1. one population evaluation (100 designs uniform in the bounds, one speed) of
   ``dmf_arc_spring`` with ``ivp`` (solve_ivp RK45 at its defaults, rtol 1e-5 as the paper's
   ode45) and with the ``compiled`` solver, wall time, and their ratio (target >= 300x):
   compiled at the same method and tolerances (the same steps: the cost of the machinery),
   and at its defaults (rtol 1e-9: 1e-6 agreement with DOP853 at 1e-10, where the ivp
   default is off by up to 1e-2); the ivp population is evaluated once, the compiled one
   five times;
2. a paper-budget NSGA2 run (population 100, 100 generations, seed 1) on ``dmf_arc_spring``
   at 800 rpm with ``compiled`` (target <= 30 s on 2 cores), and the same run's cost
   estimated for ``ivp`` from step 1.

The compiled kernels are compiled (or loaded from numba's cache) before any timing. The
machine may be shared: the times are upper bounds.

Usage: ``python benchmarks/bench_compiled.py [--speed 800]``
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize

import tvaopt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--speed", type=float, default=800.0)
    args = ap.parse_args()
    comp = tvaopt.load_problem("dmf_arc_spring", speed=args.speed)
    ivp = tvaopt.load_problem("dmf_arc_spring", speed=args.speed, solver="ivp")
    X = np.random.default_rng(0).uniform(comp.xl, comp.xu, (100, comp.n_var))
    t0 = time.perf_counter()
    comp.evaluate(X[:2])
    print(f"compiled kernels ready in {time.perf_counter() - t0:.1f} s (numba threads: "
          f"{numba.get_num_threads()})")
    same = tvaopt.load_problem("dmf_arc_spring", speed=args.speed,
                               solver_options={"rtol": 1e-5, "atol": 1e-5})  # ivp's defaults
    t0 = time.perf_counter()
    Fi = ivp.evaluate(X)
    t_ivp = time.perf_counter() - t0
    print(f"1. one population (100 designs) of dmf_arc_spring at {args.speed:g} rpm: ivp "
          f"(RK45 at its defaults) {t_ivp:.2f} s")
    for label, p in (("same method and tolerances", same), ("its defaults", comp)):
        p.evaluate(X[:2])
        t0 = time.perf_counter()
        for _ in range(5):
            Fc = p.evaluate(X)
        t_comp = (time.perf_counter() - t0) / 5
        dev = float(np.max(np.abs(Fc / Fi - 1)))
        print(f"   compiled, {label}: {1e3 * t_comp:.1f} ms, ratio {t_ivp / t_comp:.0f}x "
              f"(target >= 300x); largest difference of the objectives from ivp {dev:.1g}")
    t0 = time.perf_counter()
    res = minimize(comp, NSGA2(pop_size=100), ("n_gen", 100), seed=1)
    t_run = time.perf_counter() - t0
    print(f"2. paper-budget NSGA2 (100 x 100, seed 1) on dmf_arc_spring at {args.speed:g} rpm "
          f"with compiled: {t_run:.1f} s (target <= 30 s), {len(res.F)} designs on the front, "
          f"{comp.n_failed} failed designs; with ivp about {100 * t_ivp / 60:.0f} min "
          "(100 populations as in step 1)")


if __name__ == "__main__":
    main()
