"""The exact solver's symmetric eigen path against LAPACK's full decomposition, in one process.
Usage::

    python benchmarks/bench_symmetric_path.py [--repeats 15]

Prints, for the cases of ``bench_kernels.py`` and the truck driveline (100 designs x 29
speeds), the std measures' time per design-speed on 1 and 2 threads with the symmetric path
(``exact.SYMMETRIC_MIN_DOF = 2``: every network) and without it (LAPACK for every network),
interleaved, and the largest relative difference of the measures; then the probe residual
(``exact.inverse_residual``), the basis condition and the largest eigenpair backward error of
the symmetric path for those chains,
heavily damped chains, the truck driveline and three identical tuned masses; then the
eigenvalue stage alone (100 designs, 1 thread): ``exact.symmetric_eigenvalues`` (undamped
modes by ``np.linalg.eigh``, then ``_qep.refined_eigenvalues``, LAPACK where that fails)
against LAPACK's ``np.linalg.eigvals`` of the state matrix, with the share of designs sent to
LAPACK and the largest difference.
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


def eigenvalue_stage(repeats: int) -> None:
    from tvaopt.solvers._qep import refined_eigenvalues
    rng = np.random.default_rng(2024)
    items = [(n, m, d) for n, m, d, _ in cases(100, rng)[2:]]
    p = tvaopt.load_problem("truck_driveline", speed=1200)
    items.append(("truck driveline", p.model,
                  p.decode(np.random.default_rng(3).uniform(p.xl, p.xu, (100, p.n_var)))))
    items.append(("chain of 16, c to 5e2", from_dict(chain(16)),
                  chain_designs(16, 100, 12, c_max=500.0)))
    numba.set_num_threads(1)
    print("eigenvalues per design, refined / LAPACK eigvals (1 thread, 100 designs):")
    for name, model, d in items:
        s = model.assemble(d)
        A = s.state_matrix()
        t = {"refined": np.inf, "lapack": np.inf}
        for _ in range(repeats):
            t0 = time.perf_counter()
            lam = exact.symmetric_eigenvalues(s, A)
            t["refined"] = min(t["refined"], (time.perf_counter() - t0) / s.batch)
            t0 = time.perf_counter()
            np.linalg.eigvals(A)
            t["lapack"] = min(t["lapack"], (time.perf_counter() - t0) / s.batch)
        good = np.zeros(s.batch, dtype=bool)  # which designs the refinement kept
        if np.any(s.drive_k != 0):
            w2, X0, cm, _ = exact._undamped_modes(s)
            refined_eigenvalues(0, s.batch, s.M, s.C, s.K, w2, X0, cm,
                                np.empty(A.shape[:2], complex), good)
        ref = np.linalg.eigvals(A)
        dif = max(float(np.max(np.abs(np.sort(lam[b]) - np.sort(ref[b])))
                        / np.abs(ref[b]).max()) for b in range(s.batch))
        print(f"  {name:24s} {t['refined'] * 1e6:6.1f} / {t['lapack'] * 1e6:6.1f} us "
              f"({t['lapack'] / t['refined']:.2f}x); to LAPACK {1 - good.mean():.0%}; "
              f"max diff {dif:.1e} of the largest")
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()
    timings(args.repeats)
    probes()
    eigenvalue_stage(args.repeats)


if __name__ == "__main__":
    main()
