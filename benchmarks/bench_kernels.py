"""Exact-solver kernels: std per design-speed, ratio against solve_ivp, std+ptp before/after,
compile time, and the whole paper run. Usage::

    python benchmarks/bench_kernels.py [--designs 100] [--ivp-cases 12] [--no-paper]
        [--paper-runs 3]

The std kernels run once on one thread and once on all of numba's threads (rows over the
threads; LAPACK's eigen-decompositions split over as many Python threads); the rest uses
all threads. Times are the minimum of ``--repeats`` calls (std; 5 for std+ptp after, 2
before; wall clock, one process); the machine is shared, so they are upper bounds. "before"
of std+ptp is the NumPy path of the exact solver before issue 16 (``ExpSum.window_moments``
and the 32-candidate search of ``_reference_extrema.py``); "after" is ``evaluate`` as it is.
The paper run (``tvaopt run configs/paper``, its own process, 2 workers) is timed
``--paper-runs`` times in a row: the first after an install also fills the caches (numba's
kernels not met above, matplotlib's fonts), and a host of this machine kind runs one and
the same work from day to day, even from minute to minute, up to about 1.4x slower.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
from _reference_extrema import reference_extrema

from tvaopt.model import dmf, dmf_tmd, from_dict
from tvaopt.scenario import Scenario
from tvaopt.solvers import evaluate, exact
from tvaopt.solvers._forcing import Outputs

TABLE1 = {"k1": (10312, 26242), "c1": (0, 100), "Jp": (0.2, 3.6), "Js": (0.1, 2.0)}
TABLE3 = {**TABLE1, "k0": (5000, 12732), "J0": (0.05, 0.4), "c0": (0.01, 0.08)}
SIGNALS = ["Tg", "Tf", "twist"]
SPEEDS = np.arange(600, 2001, 50.0)
REPO = Path(__file__).resolve().parents[1]


def inertia_chain(n: int):
    """``n`` inertias in a row, the first driven by the engine, the last coupled to the drive."""
    inertias = [{"name": f"j{i}", "J": f"J{i}"} for i in range(n)]
    links = [{"name": f"T{i}", "between": [f"j{i}", f"j{i + 1}"], "k": f"k{i}", "c": f"c{i}"}
             for i in range(n - 1)]
    links.append({"name": "Tg", "between": [f"j{n - 1}", "drive"], "k": "kv", "c": "cv"})
    return from_dict({"name": f"chain{n}", "engine": "j0", "inertias": inertias,
                      "couplings": links, "defaults": {"kv": 1e5, "cv": 0.1}})


def cases(B: int, rng: np.random.Generator) -> list[tuple[str, object, dict, list[str]]]:
    out = []
    for name, model, bounds in (("dmf", dmf(), TABLE1), ("dmf_tmd", dmf_tmd(), TABLE3)):
        d = {k: rng.uniform(lo, hi, B) for k, (lo, hi) in bounds.items()}
        out.append((name, model, d, [f"std_{s}" for s in SIGNALS]))
    for n in (8, 16):
        d = {f"J{i}": rng.uniform(0.05, 2.0, B) for i in range(n)}
        d |= {f"k{i}": rng.uniform(5e3, 5e4, B) for i in range(n - 1)}
        d |= {f"c{i}": rng.uniform(0.0, 50.0, B) for i in range(n - 1)}
        out.append((f"chain of {n}", inertia_chain(n), d, ["std_Tg"]))
    return out


def best_time(f, repeats: int) -> float:
    f()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def before(model, d, scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """std and ptp (B*S, K) by the NumPy path of the exact solver before issue 16."""
    system = model.assemble(d)
    out = Outputs.signals(system, system.signal_rows(SIGNALS))
    es, _ = exact.transient_expsum(system, (SPEEDS * np.pi / 30)[None], scenario, out)
    _, std = es.window_moments(scenario.t_start, scenario.t_end)
    vmax, vmin = reference_extrema(es, scenario.t_start, scenario.t_end, scenario.sample_rate)
    return std, vmax - vmin


def compile_times() -> tuple[float, float]:
    """First std+ptp call in a fresh process: with an empty numba cache, then with it filled."""
    code = ("import time; t = time.perf_counter(); import tvaopt; "
            "tvaopt.evaluate(tvaopt.dmf(), {'k1': 12732, 'c1': 30, 'Jp': 1.8, 'Js': 0.9}, "
            "[800, 900], ['std_Tg', 'ptp_Tg']); print(time.perf_counter() - t)")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        run = [sys.executable, "-c", code]
        cold = float(subprocess.run(run, env=env, capture_output=True, text=True,
                                    check=True).stdout)
        warm = float(subprocess.run(run, env=env, capture_output=True, text=True,
                                    check=True).stdout)
    return cold, warm


def paper_run() -> float:
    exe = Path(sys.executable).with_name("tvaopt")
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run([str(exe), "run", str(REPO / "configs" / "paper"), "--out", out,
                        "--quiet"], check=True, capture_output=True)
        return time.perf_counter() - t0


def cpu_model() -> str:
    """The processor's model name (``/proc/cpuinfo``) and its clock [MHz]: the hosts of this
    machine kind differ from day to day (times are only comparable on one host)."""
    try:
        info = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return "unknown processor"
    field = {ln.split(":")[0].strip(): ln.split(":", 1)[1].strip() for ln in info if ":" in ln}
    return f"{field.get('model name', '?')} (family {field.get('cpu family', '?')} model " \
           f"{field.get('model', '?')}, {float(field.get('cpu MHz', 'nan')):.0f} MHz)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--designs", type=int, default=100)
    ap.add_argument("--ivp-cases", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=25)
    ap.add_argument("--seed", type=int, default=2024)
    ap.add_argument("--no-paper", action="store_true")
    ap.add_argument("--paper-runs", type=int, default=3,
                    help="runs of the paper, one after another (the first in a new install "
                         "also fills the numba and matplotlib caches)")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    B, S = args.designs, SPEEDS.size
    print(f"{time.strftime('%Y-%m-%d %H:%M:%S')}, load average {os.getloadavg()[0]:.2f}, "
          f"{B} designs x {S} speeds, {os.cpu_count()} x {cpu_model()}")
    sc = Scenario()
    threads = numba.get_num_threads()
    print(f"std measures per design-speed (evaluate, whole call), on 1 and on {threads} "
          "threads (numba.set_num_threads):")
    batch = cases(B, rng)
    per_ds = {}
    for name, model, d, ms in batch:
        t = {1: np.inf, threads: np.inf}
        evaluate(model, d, SPEEDS, ms)
        for _ in range(args.repeats):  # interleaved, so a drift of the machine hits both
            for n in t:
                numba.set_num_threads(n)
                t0 = time.perf_counter()
                evaluate(model, d, SPEEDS, ms)
                t[n] = min(t[n], (time.perf_counter() - t0) / (B * S))
        numba.set_num_threads(threads)
        per_ds[name] = t[threads]
        print(f"  {name:12s} {', '.join(ms):30s} {t[1] * 1e6:7.2f} us (1 thread) "
              f"{t[threads] * 1e6:7.2f} us ({threads} threads)")

    name, model, d, ms = batch[0]
    pick = rng.choice(B * S, size=args.ivp_cases, replace=False)
    t0 = time.perf_counter()
    for c in pick:
        b, s = divmod(int(c), S)
        evaluate(model, {k: v[b] for k, v in d.items()}, SPEEDS[s], ms, solver="ivp",
                 rtol=1e-5, atol=1e-5)
    t_ivp = (time.perf_counter() - t0) / pick.size
    print(f"solve_ivp RK45 1e-5, dmf std, {pick.size} design-speeds: {t_ivp * 1e3:.1f} ms each"
          f" -> exact is {t_ivp / per_ds['dmf']:.0f}x faster")

    for name, model, d, _ in batch[:2]:
        ms = [f"{st}_{s}" for st in ("std", "ptp") for s in SIGNALS]
        t_new = best_time(lambda m=model, d=d, ms=ms: evaluate(m, d, SPEEDS, ms), 5)
        t_old = best_time(lambda m=model, d=d: before(m, d, sc), 2)
        std_old, ptp_old = before(model, d, sc)
        v, _ = evaluate(model, d, SPEEDS, ms)
        ptp_new = np.stack([v[f"ptp_{s}"].reshape(-1) for s in SIGNALS], -1)
        std_new = np.stack([v[f"std_{s}"].reshape(-1) for s in SIGNALS], -1)
        print(f"std+ptp {name}: before {t_old * 1e3:.0f} ms, after {t_new * 1e3:.0f} ms, "
              f"{t_old / t_new:.1f}x; std max rel diff {np.max(np.abs(std_new / std_old - 1)):.1e},"
              f" ptp after - before in [{np.min(ptp_new / ptp_old - 1):.1e}, "
              f"{np.max(ptp_new / ptp_old - 1):.1e}] (relative)")

    cold, warm = compile_times()
    print(f"first std+ptp call in a new process: {cold:.1f} s with an empty numba cache, "
          f"{warm:.1f} s with the cache filled (import included)")
    if not args.no_paper:
        load = os.getloadavg()[0]
        runs = [paper_run() for _ in range(max(1, args.paper_runs))]
        print(f"tvaopt run configs/paper: {', '.join(f'{t:.1f}' for t in runs)} s wall, "
              f"best {min(runs):.1f} s, median {np.median(runs):.1f} s ({len(runs)} runs in a "
              f"row; load average {load:.2f} before, {os.getloadavg()[0]:.2f} after, "
              f"{time.strftime('%H:%M:%S')})")


if __name__ == "__main__":
    main()
