"""The paper run with and without the collector freeze before the workers fork. Usage::

    python benchmarks/gc_freeze.py [--rounds 2]

Runs ``tvaopt run configs/paper`` (2 workers) alternately as shipped and with ``gc.freeze``
made a no-op, in this one process, and prints for each: the wall time, the tasks' summed
time in the workers, and the time the workers' tasks spent in garbage collections (a
``gc.callbacks`` hook set before the workers fork, so they inherit it).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import tempfile
import time
from pathlib import Path

import tvaopt.studies.executors as executors
import tvaopt.studies.runner as runner

REPO = Path(__file__).resolve().parents[1]
_GC = [0.0, 0.0]  # seconds in collections, start of the current one
_LOG = Path(tempfile.mkdtemp()) / "tasks.jsonl"  # one line per task, from the workers
_CALL = executors._call


def _on_gc(phase: str, info: dict) -> None:
    if phase == "start":
        _GC[1] = time.perf_counter()
    else:
        _GC[0] += time.perf_counter() - _GC[1]


def _timed_call(task):
    t0, g0 = time.perf_counter(), _GC[0]
    try:
        return _CALL(task)
    finally:
        with _LOG.open("a") as f:
            f.write(json.dumps([os.getpid(), time.perf_counter() - t0, _GC[0] - g0]) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    gc.callbacks.append(_on_gc)
    executors._call = _timed_call
    freeze = gc.freeze
    for r in range(args.rounds):
        for mode in ("frozen", "not frozen"):
            gc.freeze = freeze if mode == "frozen" else (lambda: None)
            _LOG.write_text("")
            t0 = time.perf_counter()
            with tempfile.TemporaryDirectory() as out:
                runner.run([REPO / "configs" / "paper"], out, quiet=True, workers=2)
            wall = time.perf_counter() - t0
            rows = [json.loads(line) for line in _LOG.read_text().splitlines()]
            busy, in_gc = sum(r[1] for r in rows), sum(r[2] for r in rows)
            print(f"round {r + 1} {mode:10s}: wall {wall:5.2f} s, tasks {busy:5.1f} s, "
                  f"of which collections {in_gc:4.2f} s")
    gc.freeze = freeze


if __name__ == "__main__":
    main()
