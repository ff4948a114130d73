"""Accuracy of the compiled solver against solve_ivp DOP853 at rtol 1e-10 (the reference).

For each nonlinear problem, random designs uniform in the problem file's bounds, at three
speeds: the largest and the median relative error of std and ptp of Tg, Tf and the twist,
for the compiled solver at its default tolerances and at the tolerances given, with the CPU
time per evaluation. Usage::

    python benchmarks/compiled_accuracy.py [--designs 20] [--seed 0] [--tol 1e-9/1e-11 ...]

The reference (Python right-hand side, DOP853 at rtol 1e-10, atol 1e-12) takes minutes.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from tvaopt import load_problem
from tvaopt.solvers import compiled, evaluate

PROBLEMS = ("dmf_two_stage", "dmf_arc_spring", "dmf_cpva")
SPEEDS = (800.0, 1100.0, 1800.0)
MEASURES = [f"{s}_{g}" for g in ("Tg", "Tf", "twist") for s in ("std", "ptp")]
REFERENCE = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}


def random_params(problem: str, n: int, seed: int) -> tuple[object, dict[str, np.ndarray]]:
    """The problem and ``n`` designs uniform in its bounds (with its fixed parameters)."""
    p = load_problem(problem, speed=SPEEDS[0])
    X = np.random.default_rng(seed).uniform(p.xl, p.xu, (n, p.n_var))
    return p, p.decode(X)


def reference(p: object, params: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """DOP853 at rtol 1e-10, one design at a time, (n, S) per measure."""
    n = next(iter(params.values())).size
    out = {m: np.empty((n, len(SPEEDS))) for m in MEASURES}
    for b in range(n):
        one = {k: v[b:b + 1] for k, v in params.items()}
        vals, _ = evaluate(p.model, one, SPEEDS, MEASURES, scenario=p.spec.scenario,
                           solver="ivp", **REFERENCE)
        for m in MEASURES:
            out[m][b] = vals[m][0]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--designs", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tol", nargs="*", default=[], help="rtol/atol pairs, e.g. 1e-9/1e-11")
    args = ap.parse_args()
    tols = [(compiled.DEFAULT_RTOL, compiled.DEFAULT_ATOL)]
    tols += [tuple(float(x) for x in t.split("/")) for t in args.tol]
    for name in PROBLEMS:
        p, params = random_params(name, args.designs, args.seed)
        t0 = time.perf_counter()
        ref = reference(p, params)
        print(f"{name}: {args.designs} designs x {len(SPEEDS)} speeds; reference (DOP853 "
              f"rtol 1e-10) {time.perf_counter() - t0:.0f} s")
        for rtol, atol in tols:
            evaluate(p.model, params, SPEEDS[:1], MEASURES[:1], scenario=p.spec.scenario,
                     solver="compiled", rtol=rtol, atol=atol)  # compiled, warm
            c0 = time.process_time()
            vals, _ = evaluate(p.model, params, SPEEDS, MEASURES, scenario=p.spec.scenario,
                               solver="compiled", rtol=rtol, atol=atol)
            cpu = (time.process_time() - c0) / vals[MEASURES[0]].size * 1e3
            errs = {m: np.abs(vals[m] / ref[m] - 1) for m in MEASURES}
            worst = max(float(e.max()) for e in errs.values())
            median = float(np.median(np.concatenate([e.ravel() for e in errs.values()])))
            print(f"  compiled rtol {rtol:g} atol {atol:g}: max rel error {worst:.2g}, median "
                  f"{median:.2g}; {cpu:.2f} ms CPU per evaluation (design x speed, all six "
                  "measures)")
            print("    per measure:", ", ".join(f"{m} {float(e.max()):.1g}"
                                                for m, e in errs.items()))


if __name__ == "__main__":
    main()
