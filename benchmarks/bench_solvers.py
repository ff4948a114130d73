"""Exact vs ivp (RK45, 1e-5, as the paper's ode45) on 100 random designs x 29 speeds.

Prints the wall time of each, the ratio, and each one's error against a tight-tolerance
reference (DOP853, rtol 1e-11). Usage::

    python benchmarks/bench_solvers.py [--designs 100] [--ref-subset 100]

The reference integration of all 2900 cases takes minutes; ``--ref-subset`` picks that many
random (design, speed) cases for the error statistics (all cases are timed).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from tvaopt.model import dmf
from tvaopt.solvers import evaluate

BOUNDS = {"k1": (10312, 26242), "c1": (0, 100), "Jp": (0.2, 3.6), "Js": (0.1, 2.0)}
STD = ["std_Tg", "std_Tf", "std_twist"]
PTP = ["ptp_Tg", "ptp_Tf", "ptp_twist"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--designs", type=int, default=100)
    ap.add_argument("--ref-subset", type=int, default=100)
    ap.add_argument("--seed", type=int, default=2024)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    d = {k: rng.uniform(lo, hi, args.designs) for k, (lo, hi) in BOUNDS.items()}
    speeds = np.arange(600, 2001, 50.0)
    model = dmf()

    evaluate(model, {k: v[:2] for k, v in d.items()}, speeds[:2], STD)  # warm-up
    t0 = time.perf_counter()
    _ex_std, _ = evaluate(model, d, speeds, STD)
    t_ex_std = time.perf_counter() - t0
    t0 = time.perf_counter()
    ex_all, _ = evaluate(model, d, speeds, STD + PTP)
    t_ex_all = time.perf_counter() - t0

    n_cases = args.designs * speeds.size
    t0 = time.perf_counter()
    iv_std, _ = evaluate(model, d, speeds, STD, solver="ivp", rtol=1e-5, atol=1e-5)
    t_iv_std = time.perf_counter() - t0
    # ptp with ivp on a subset (dense output + refinement), extrapolated
    sub = rng.choice(n_cases, size=min(args.ref_subset, n_cases), replace=False)
    bi, si = np.unravel_index(sub, (args.designs, speeds.size))
    t0 = time.perf_counter()
    iv_ptp = np.empty((sub.size, len(PTP)))
    ref = np.empty((sub.size, len(STD + PTP)))
    for j, (b, s) in enumerate(zip(bi, si, strict=True)):
        one = {k: v[b] for k, v in d.items()}
        v, _ = evaluate(model, one, speeds[s], PTP, solver="ivp", rtol=1e-5, atol=1e-5)
        iv_ptp[j] = [v[m][0, 0] for m in PTP]
    t_iv_ptp_sub = time.perf_counter() - t0
    for j, (b, s) in enumerate(zip(bi, si, strict=True)):
        one = {k: v[b] for k, v in d.items()}
        v, _ = evaluate(model, one, speeds[s], STD + PTP, solver="ivp", method="DOP853",
                        rtol=1e-11, atol=1e-13)
        ref[j] = [v[m][0, 0] for m in STD + PTP]

    def rel_err(values_by_measure: dict, names: list[str], offset: int) -> np.ndarray:
        return np.concatenate([np.abs(values_by_measure[m][bi, si] / ref[:, offset + i] - 1)
                               for i, m in enumerate(names)])

    e_ex_std = rel_err(ex_all, STD, 0)
    e_ex_ptp = rel_err(ex_all, PTP, len(STD))
    e_iv_std = rel_err(iv_std, STD, 0)
    e_iv_ptp = np.concatenate([np.abs(iv_ptp[:, i] / ref[:, len(STD) + i] - 1)
                               for i in range(len(PTP))])
    t_iv_ptp = t_iv_ptp_sub * n_cases / sub.size

    print(f"cases: {args.designs} designs x {speeds.size} speeds = {n_cases}")
    print(f"exact, std measures        : {t_ex_std * 1e3:9.1f} ms")
    print(f"exact, std + ptp measures  : {t_ex_all * 1e3:9.1f} ms")
    print(f"ivp RK45 1e-5, std measures: {t_iv_std * 1e3:9.1f} ms")
    print(f"ivp RK45 1e-5, ptp measures: {t_iv_ptp * 1e3:9.1f} ms "
          f"(extrapolated from {sub.size} cases)")
    print(f"speed-up std : {t_iv_std / t_ex_std:8.0f}x")
    print(f"speed-up ptp : {t_iv_ptp / t_ex_all:8.0f}x (exact std+ptp vs ivp ptp)")
    print(f"relative error vs DOP853 1e-11 on {sub.size} cases (median / max):")
    print(f"  exact std  {np.median(e_ex_std):.1e} / {e_ex_std.max():.1e}")
    print(f"  exact ptp  {np.median(e_ex_ptp):.1e} / {e_ex_ptp.max():.1e}")
    print(f"  ivp   std  {np.median(e_iv_std):.1e} / {e_iv_std.max():.1e}")
    print(f"  ivp   ptp  {np.median(e_iv_ptp):.1e} / {e_iv_ptp.max():.1e}")


if __name__ == "__main__":
    main()
