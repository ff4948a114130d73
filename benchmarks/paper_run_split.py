"""Where the paper run's time goes, in one process (``--workers 1``). Usage::

    python benchmarks/paper_run_split.py

Prints the whole run's wall time and the time inside: config loading, the optimisations
(``run_front``), the studies' writes (``write_study``) and, within those, the figures
(``save_figure``), and the run's explorer and report (``write_outputs``).
"""

from __future__ import annotations

import functools
import tempfile
import time
from pathlib import Path

import tvaopt.plotting as plotting
import tvaopt.studies.kinds.pareto as pareto
import tvaopt.studies.runner as runner

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    spent: dict[str, float] = {}

    def timed(module, name):
        f = getattr(module, name)

        @functools.wraps(f)
        def wrapper(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return f(*args, **kwargs)
            finally:
                spent[name] = spent.get(name, 0.0) + time.perf_counter() - t0
        setattr(module, name, wrapper)

    for module, name in ((runner, "load_configs"), (runner, "write_study"),
                         (runner, "write_outputs"), (plotting, "save_figure"),
                         (pareto, "run_front")):
        timed(module, name)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as out:
        runner.run([REPO / "configs" / "paper"], out, quiet=True, workers=1)
    print(f"tvaopt run configs/paper --workers 1: {time.perf_counter() - t0:.1f} s")
    for name, t in spent.items():
        print(f"  {name:14s} {t:6.1f} s")


if __name__ == "__main__":
    main()
