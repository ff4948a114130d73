"""The paper run's start (imports and config loading) with the collector running and paused.
Usage::

    python benchmarks/collector_at_start.py [--rounds 3]

Each round starts two fresh interpreters, one that imports ``tvaopt.studies`` and loads
``configs/paper`` as ``tvaopt run`` does (inside :func:`tvaopt._collector.collector_paused`)
and one with the collector left running, and prints their times and the collections made.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

START = """
import gc, sys, time
spent = [0.0, 0.0, 0]
def hook(phase, info):
    if phase == "start":
        spent[1] = time.perf_counter()
    else:
        spent[0] += time.perf_counter() - spent[1]
        spent[2] += 1
gc.callbacks.append(hook)
paused = sys.argv[1] == "paused"
t0 = time.perf_counter()
from tvaopt._collector import collector_paused
import contextlib
with collector_paused() if paused else contextlib.nullcontext():
    import tvaopt.studies
    from tvaopt.studies.loading import load_configs
    load_configs([sys.argv[2]])
print(f"{time.perf_counter() - t0:.2f} s, {spent[0]:.2f} s in {spent[2]} collections")
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    for r in range(args.rounds):
        for mode in ("paused", "running"):
            res = subprocess.run([sys.executable, "-c", START, mode,
                                  str(REPO / "configs" / "paper")],
                                 capture_output=True, text=True, check=True)
            print(f"round {r + 1}, collector {mode:8s}: imports and configs "
                  f"{res.stdout.strip()}")


if __name__ == "__main__":
    main()
