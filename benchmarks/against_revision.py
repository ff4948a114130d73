"""This checkout against another one (e.g. a clean clone of an earlier commit with its own
``.venv``), alternating in one sitting. Usage::

    python benchmarks/against_revision.py OTHER_REPO [--rounds 3] [--repeats 15] [--no-paper]
        [--no-std]

Each round runs, in this checkout and then in ``OTHER_REPO`` (each with its own
``.venv/bin/python``), the std timing of this checkout's ``bench_kernels.py`` cases (100
designs x 29 speeds, per design-speed, 1 and 2 threads) and the whole ``tvaopt run
configs/paper``, so a drift of the machine hits both alike.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE / "benchmarks"))
from bench_kernels import cpu_model  # noqa: E402

STD = """
import sys, time
sys.path.insert(0, BENCH)  # this checkout's cases, for both trees
import numba, numpy as np
from bench_kernels import cases, SPEEDS
from tvaopt.solvers import evaluate
B, S, out = 100, SPEEDS.size, []
for name, model, d, ms in cases(B, np.random.default_rng(2024)):
    evaluate(model, d, SPEEDS, ms)
    t = {1: np.inf, 2: np.inf}
    for _ in range(REPEATS):
        for n in t:
            numba.set_num_threads(n)
            t0 = time.perf_counter(); evaluate(model, d, SPEEDS, ms)
            t[n] = min(t[n], (time.perf_counter() - t0) / (B * S) * 1e6)
    out.append(f"{name} {t[1]:.2f}/{t[2]:.2f}")
print(" | ".join(out))
"""


def std_times(repo: Path, repeats: int) -> str:
    code = STD.replace("REPEATS", str(repeats)).replace("BENCH", repr(str(HERE / "benchmarks")))
    return subprocess.run([str(repo / ".venv/bin/python"), "-c", code], cwd=repo,
                          capture_output=True, text=True, check=True).stdout.strip()


def paper(repo: Path) -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run([str(repo / ".venv/bin/tvaopt"), "run", "configs/paper", "--out", out,
                        "--quiet"], cwd=repo, check=True, capture_output=True)
        return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("other", type=Path)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--no-paper", action="store_true")
    ap.add_argument("--no-std", action="store_true")
    args = ap.parse_args()
    repos = {"this": HERE, "other": args.other.resolve()}
    print(f"{time.strftime('%Y-%m-%d %H:%M')}, {cpu_model()}; other: {repos['other']}")
    if not args.no_std:
        print("std us a design-speed, 1/2 threads:")
        for _ in range(args.rounds):
            for label, repo in repos.items():
                print(f"  {label:5s} {std_times(repo, args.repeats)}")
    if not args.no_paper:
        for _ in range(args.rounds):
            for label, repo in repos.items():
                print(f"  {label:5s} tvaopt run configs/paper: {paper(repo):.1f} s")


if __name__ == "__main__":
    main()
