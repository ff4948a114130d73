"""MDR (paper Eqs. 8-10, N = 10) against SALib Sobol' total indices on the DMF (Figs. 4-6).

Normal inputs about the nominal design (Eq. 40, Table 1), coefficient of variation 0.1, the six
functionals of Eqs. 26-27 (F1..F6 = std Tg, std Tf, std twist, ptp Tg, ptp Tf, ptp twist), the
problem file's default transient scenario, at 800, 1200 and 1400 rpm. Prints, per speed, every
(functional, input) entry: MDR S1/ST, Sobol S1/ST with their 95% bootstrap half-widths and
|ST_MDR - ST_Sobol|; the sums of S1 and ST per functional (their difference is the share of
interactions, which MDR models only as products); the evaluation counts (MDR m N + 1, Sobol
N (m + 2)); the max |dST| per speed against the acceptance threshold 0.1; the wall times; and
the MDR convergence study in N at 1200 rpm (the paper settled on N = 10). Usage::

    python benchmarks/gsa_dmf_table.py [--sobol-N 16384] [--jobs 2] [--csv out.csv]

The Sobol' run is dominated by the peak-to-peak functionals (a grid search per design); it is
split into chunks of ``--batch-size`` designs and mapped over ``--jobs`` processes.
"""

from __future__ import annotations

import argparse
import csv
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from tvaopt.problems import load_problem
from tvaopt.sensitivity import (
    DMF_FUNCTIONALS,
    BatchedProblem,
    compare_on_problem,
    convergence_on_problem,
    run_gsa,
)
from tvaopt.sensitivity.sobol import Comparison

THRESHOLD = 0.1  # the issue's acceptance: |ST_MDR - ST_Sobol| <= 0.1 in every entry
CONVERGENCE_NS = (2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24)  # N = 24: outer node 8.5 sd, k1 > 0


def table(comp: Comparison, speed: float) -> list[str]:
    head = (f"{'F':>2} {'functional':>9} {'input':>5} {'MDR S1':>7} {'MDR ST':>7} "
            f"{'Sobol S1':>8} {'+-':>6} {'Sobol ST':>8} {'+-':>6} {'|dST|':>6}")
    lines = [f"--- {speed:g} rpm ---", head]
    for r in comp.rows:
        j = DMF_FUNCTIONALS.index(r["output"]) + 1
        d = abs(r["mdr_ST"] - r["sobol_ST"])
        flag = "  > 0.1" if d > THRESHOLD else ""
        lines.append(f"F{j} {r['output']:>9} {r['input']:>5} {r['mdr_S1']:7.3f} "
                     f"{r['mdr_ST']:7.3f} {r['sobol_S1']:8.3f} {r['sobol_S1_conf']:6.3f} "
                     f"{r['sobol_ST']:8.3f} {r['sobol_ST_conf']:6.3f} {d:6.3f}{flag}")
    lines.append("sums per functional:   sum S1 MDR / Sobol   sum ST MDR / Sobol")
    for j, name in enumerate(DMF_FUNCTIONALS):
        lines.append(f"  F{j + 1} {name:>9}        {comp.mdr['S1'][:, j].sum():6.3f} / "
                     f"{comp.sobol['S1'][:, j].sum():6.3f}      "
                     f"{comp.mdr['ST'][:, j].sum():6.3f} / {comp.sobol['ST'][:, j].sum():6.3f}")
    return lines


def convergence(speed: float) -> list[str]:
    problem = load_problem("dmf", speed=speed)
    t0 = time.perf_counter()
    study = convergence_on_problem(problem, "nominal", DMF_FUNCTIONALS, Ns=CONVERGENCE_NS)
    dt = time.perf_counter() - t0
    n_max = study.Ns[-1]
    lines = [f"=== MDR convergence in N at {speed:g} rpm (ST; change to N = {n_max}) ===",
             f"{sum(study.evaluations)} evaluations in one batch, {dt:.2f} s"]
    for j, name in enumerate(study.output_names):
        lines.append(f"F{j + 1} {name:<9} " + "  ".join(f"{n:>7}" for n in study.names)
                     + "   max change")
        for a, N in enumerate(study.Ns):
            vals = "  ".join(f"{v:7.4f}" for v in study.ST[a, :, j])
            lines.append(f"   N={N:<6} {vals}   {study.change[a, :, j].max():.2e}")
    lines.append(f"max |ST(N) - ST({n_max})| over all inputs and functionals:")
    for a, N in enumerate(study.Ns):
        std = study.change[a, :, :3].max()
        ptp = study.change[a, :, 3:].max()
        lines.append(f"   N={N:<3} all {study.max_change[a]:.2e}   std {std:.2e}   ptp {ptp:.2e}")
    i10, i16 = study.Ns.index(10), study.Ns.index(16)
    lines.append(f"max |ST(10) - ST(16)| = {np.abs(study.ST[i10] - study.ST[i16]).max():.4f}")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--speeds", type=float, nargs="+", default=[800.0, 1200.0, 1400.0])
    ap.add_argument("--sobol-N", type=int, default=2**14)
    ap.add_argument("--mdr-N", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--batch-size", type=int, default=4096)
    ap.add_argument("--csv", default=None, help="write every row to this CSV file")
    args = ap.parse_args()

    pool = ProcessPoolExecutor(args.jobs) if args.jobs > 1 else None
    rows: list[dict[str, Any]] = []
    summary = []
    try:
        for speed in args.speeds:
            problem = load_problem("dmf", speed=speed)
            t0 = time.perf_counter()
            res = run_gsa(problem, "nominal", DMF_FUNCTIONALS, N=args.mdr_N)
            t_mdr = time.perf_counter() - t0
            batched = BatchedProblem(problem, args.batch_size,
                                     mapper=None if pool is None else pool.map)
            t0 = time.perf_counter()
            comp = compare_on_problem(batched, "nominal", DMF_FUNCTIONALS, N_mdr=args.mdr_N,
                                      N_sobol=args.sobol_N, seed=args.seed)
            t_cmp = time.perf_counter() - t0
            # The MDR designs stacked on the Sobol' sample and chunked give the MDR alone
            # (the solver's values do not depend on the batch, to rounding).
            same = float(np.abs(res["ST"] - comp.mdr["ST"]).max())
            print("\n".join(table(comp, speed)))
            dST = np.abs(comp.mdr["ST"] - comp.sobol["ST"])
            excess = dST - comp.sobol["ST_conf"]
            print(f"evaluations: MDR {comp.mdr['evaluations']} (m N + 1), Sobol "
                  f"{comp.sobol['evaluations']} (N (m + 2))")
            print(f"time: MDR alone {t_mdr:.2f} s; MDR + Sobol {t_cmp:.1f} s "
                  f"({args.jobs} process(es), {batched.calls} chunks); "
                  f"max |ST(MDR alone) - ST(MDR in the batch)| = {same:.1e}")
            summary.append((speed, dST.max(), dST[:, :3].max(), dST[:, 3:].max(),
                            comp.sobol["ST_conf"].max(), excess.max(), t_cmp))
            rows += [{"speed_rpm": speed, **r, "abs_dST": abs(r["mdr_ST"] - r["sobol_ST"])}
                     for r in comp.rows]
            print(flush=True)
    finally:
        if pool is not None:
            pool.shutdown()

    print(f"=== max |ST_MDR - ST_Sobol| per speed (N_MDR = {args.mdr_N}, "
          f"N_Sobol = {args.sobol_N}, seed {args.seed}) ===")
    print("speed   all     std     ptp   max ST_conf  max(|dST| - conf)  time [s]  <= 0.1")
    for speed, d_all, d_std, d_ptp, conf, exc, t in summary:
        print(f"{speed:5g}  {d_all:.4f}  {d_std:.4f}  {d_ptp:.4f}  {conf:11.4f}  "
              f"{exc:17.4f}  {t:8.1f}  {'yes' if d_all <= THRESHOLD else 'NO'}")
    print()
    print("\n".join(convergence(1200.0)))
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
