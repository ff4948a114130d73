"""The sweep's order analysis: every speed at once against one ``simulate`` per speed, in one
process. Usage::

    python benchmarks/bench_orders.py [--repeats 5]

For the nominal design of ``dmf``, ``dmf_tmd``, ``dmf_cpva`` (speed-dependent: one row a
speed) and ``truck_driveline``, 141 speeds (600-2000 rpm, the paper's sweeps), orders 1.5, 3,
4.5, 6 in Tg (Tf where there is no Tg) and in the engine's and gearbox input's accelerations:
the time of :func:`tvaopt.studies.orders.order_amplitudes` and of the route it replaced
(kept here as the reference: ``simulate`` with the steady solver over one period at each
speed, then the same DFT), interleaved, and the largest difference relative to each
signal's largest amplitude.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import tvaopt
from tvaopt.model.excitation import rpm_to_rad_s
from tvaopt.studies import orders

SPEEDS = list(np.arange(600.0, 2001.0, 10.0))
ORDERS = [1.5, 3.0, 4.5, 6.0]


def per_speed(model, params, speeds, order_list, scenario, signals, inertias):
    """The order analysis before 2026-12-20: one steady ``simulate`` a speed."""
    orders_arr = np.asarray(order_list, dtype=float)
    forcing = orders._forcing_orders(scenario)
    g = orders.base_order([*orders_arr, *forcing])
    k = np.rint(orders_arr / g).astype(int)
    n = max(64, 8 * int(max([k.max(), *(r / g for r in forcing)])))
    acc = {i: orders.ACC_SIGNAL.format(i) for i in inertias}
    wanted = list(dict.fromkeys([*signals, *acc.values()]))
    sig = {s: np.empty((len(speeds), k.size)) for s in signals}
    accel = {i: np.empty((len(speeds), k.size)) for i in inertias}
    for si, speed in enumerate(speeds):
        period = 2.0 * np.pi / (g * float(rpm_to_rad_s(speed)))
        t = np.arange(n + 1) * (period / n)
        r = tvaopt.simulate(model, params, speed, scenario=scenario, solver="steady",
                            signals=wanted, t=t)
        for s in signals:
            sig[s][si] = orders._amplitudes(r[s], k, period, order_list)
        for i in inertias:
            accel[i][si] = orders._amplitudes(r[acc[i]], k, period, order_list)
    return sig, accel


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"order analysis of {len(SPEEDS)} speeds, all at once / one simulate a speed:")
    for name in ("dmf", "dmf_tmd", "dmf_cpva", "truck_driveline"):
        p = tvaopt.load_problem(name, speed=1000)
        params = {k: np.asarray(v).ravel()[:1]
                  for k, v in p.decode(((p.xl + p.xu) / 2)[None]).items()}
        model, scen = p.model, p.spec.scenario
        eng, gb = orders.isolation_inertias(model)
        sigs = ["Tg"] if "Tg" in model.signal_names else ["Tf"]
        args_ = (model, params, SPEEDS, ORDERS, scen, sigs, [eng, gb])
        t = {"new": np.inf, "old": np.inf}
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            new = orders.order_amplitudes(*args_)
            t["new"] = min(t["new"], time.perf_counter() - t0)
            t0 = time.perf_counter()
            old = per_speed(*args_)
            t["old"] = min(t["old"], time.perf_counter() - t0)
        dif = max(float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
                  for a, b in [(new.signals[s], old[0][s]) for s in sigs]
                  + [(new.accelerations[i], old[1][i]) for i in (eng, gb)])
        print(f"  {name:16s} {t['new'] * 1e3:7.1f} / {t['old'] * 1e3:7.1f} ms "
              f"({t['old'] / t['new']:.1f}x); max diff {dif:.1e} of the largest")


if __name__ == "__main__":
    main()
