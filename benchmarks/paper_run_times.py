"""The whole paper run, timed several times in a row, with its CPU time. Usage::

    python benchmarks/paper_run_times.py [--runs 5]

Each run is ``tvaopt run configs/paper`` in its own process (2 workers on 2 cores), as in
``bench_kernels.py``. Prints each run's wall time and its CPU time (the command and its
workers: the same work every run, so a change of it is the host's speed, not the run's), then
the best and the median.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_kernels import REPO, cpu_model


def one_run() -> tuple[float, float]:
    """Wall time and CPU time [s] of one ``tvaopt run configs/paper``."""
    exe = Path(sys.executable).with_name("tvaopt")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run([str(exe), "run", str(REPO / "configs" / "paper"), "--out", out,
                        "--quiet"], check=True, capture_output=True)
        wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    print(f"{time.strftime('%Y-%m-%d %H:%M:%S')}, load average {os.getloadavg()[0]:.2f}, "
          f"{os.cpu_count()} x {cpu_model()}")
    walls = []
    for i in range(args.runs):
        wall, cpu = one_run()
        walls.append(wall)
        print(f"  run {i + 1}: {wall:5.1f} s wall, {cpu:5.1f} s CPU", flush=True)
    print(f"tvaopt run configs/paper: best {min(walls):.1f} s, median "
          f"{np.median(walls):.1f} s of {len(walls)} ({time.strftime('%H:%M:%S')})")


if __name__ == "__main__":
    main()
