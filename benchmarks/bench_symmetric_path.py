"""The exact solver's symmetric eigen path against LAPACK's full decomposition, in one process.
Usage::

    python benchmarks/bench_symmetric_path.py [--repeats 15]

Prints, for the cases of ``bench_kernels.py`` and the truck driveline (100 designs x 29
speeds), the std measures' time per design-speed on 1 and 2 threads with the symmetric path
(``exact.SYMMETRIC_MIN_DOF = 2``: every network) and without it (LAPACK for every network),
interleaved, and the largest relative difference of the measures; then the probe residual
(``exact.inverse_residual``), the basis condition and the largest eigenpair backward error of
the symmetric path for those chains,
heavily damped chains, the truck driveline and three identical tuned masses.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np
from bench_kernels import SPEEDS, cases

import tvaopt
from tvaopt.model import from_dict
from tvaopt.solvers import evaluate, exact

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from helpers import chain, chain_designs
from test_qep import triplet_absorbers


def timings(repeats: int) -> None:
    rng = np.random.default_rng(2024)
    B, S = 100, SPEEDS.size
    print("std per design-speed, symmetric path / LAPACK path (1 thread; 2 threads):")
    truck = tvaopt.load_problem("truck_driveline", speed=1200)
    d_truck = truck.decode(np.random.default_rng(3).uniform(truck.xl, truck.xu, (B, truck.n_var)))
    for name, model, d, ms in [*cases(B, rng),
                               ("truck", truck.model, d_truck, ["std_Tg", "std_Tf"])]:
        res, t = {}, {}
        for mode in ("sym", "lapack"):
            exact.SYMMETRIC_MIN_DOF = 2 if mode == "sym" else 10**9
            res[mode] = evaluate(model, d, SPEEDS, ms)[0]
        for nt in (1, 2):
            numba.set_num_threads(nt)
            for mode in ("sym", "lapack"):
                t[mode, nt] = np.inf
            for _ in range(repeats):
                for mode in ("sym", "lapack"):
                    exact.SYMMETRIC_MIN_DOF = 2 if mode == "sym" else 10**9
                    t0 = time.perf_counter()
                    evaluate(model, d, SPEEDS, ms)
                    t[mode, nt] = min(t[mode, nt], (time.perf_counter() - t0) / (B * S))
        dif = max(float(np.nanmax(np.abs(res["sym"][m] / res["lapack"][m] - 1))) for m in ms)
        print(f"  {name:12s} {t['sym', 1] * 1e6:6.2f} / {t['lapack', 1] * 1e6:6.2f} us; "
              f"{t['sym', 2] * 1e6:6.2f} / {t['lapack', 2] * 1e6:6.2f} us; "
              f"max rel diff {dif:.1e}")
    exact.SYMMETRIC_MIN_DOF = 4


def probes() -> None:
    rng = np.random.default_rng(2024)
    items = [(n, m, d) for n, m, d, _ in cases(100, rng)[2:]]
    for c_max in (1e3, 3e3):
        items.append((f"chain of 6, c to {c_max:.0e}", from_dict(chain(6)),
                      chain_designs(6, 5, 3, c_max=c_max)))
    p = tvaopt.load_problem("truck_driveline", speed=1200)
    items.append(("truck driveline", p.model,
                  p.decode(np.random.default_rng(3).uniform(p.xl, p.xu, (6, p.n_var)))))
    items.append(("three identical TMDs", from_dict(triplet_absorbers()), {}))
    print(f"symmetric path: probe residual (limit {exact.MAX_PROBE_RESIDUAL:.0e}), "
          f"condition and eigenpair backward error (limit {exact.MAX_BACKWARD_ERROR:.0e}), "
          "largest over the designs:")
    for name, model, d in items:
        s = model.assemble(d)
        lam, V, W, back = exact._symmetric_eigen(s, s.state_matrix())
        full = exact.inverse_residual(*exact._full_eigen(s.state_matrix())[1:])
        print(f"  {name:24s} probe {exact.inverse_residual(V, W).max():.1e}  "
              f"condition {exact.condition(lam, V, W).max():.1e}  "
              f"backward error {back.max():.1e}  (LAPACK's inverse: probe {full.max():.1e})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()
    timings(args.repeats)
    probes()


if __name__ == "__main__":
    main()
