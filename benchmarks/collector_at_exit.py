"""The interpreter's exit after the paper run's start (imports and config loading), with the
collector's exit walks and with :func:`tvaopt._collector.skip_exit_collections`. Usage::

    python benchmarks/collector_at_exit.py [--rounds 3]

Each round starts two fresh interpreters that import ``tvaopt.studies`` and load
``configs/paper`` as ``tvaopt run`` does; one then calls ``skip_exit_collections`` (as
``tvaopt``'s command does after its work), the other does not. Each prints the time it is
done; this process takes the time the interpreter has ended, and prints the difference: what
the exit costs.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

LOADED = """
import sys, time
from tvaopt._collector import collector_paused, skip_exit_collections
with collector_paused():
    import tvaopt.studies
    from tvaopt.studies.loading import load_configs
    configs = load_configs([sys.argv[2]])
if sys.argv[1] == "skipped":
    skip_exit_collections()
print(repr(time.time()), flush=True)
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    for r in range(args.rounds):
        for mode in ("walked", "skipped"):
            res = subprocess.run([sys.executable, "-c", LOADED, mode,
                                  str(REPO / "configs" / "paper")],
                                 capture_output=True, text=True, check=True)
            ended = time.time()
            print(f"round {r + 1}, exit collections {mode}: the exit took "
                  f"{ended - float(res.stdout.strip()):.3f} s")


if __name__ == "__main__":
    main()
