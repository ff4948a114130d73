"""Shared test data: the paper's bounds and designs (Tables 1-4, Eqs. 40-43)."""

from __future__ import annotations

import numpy as np

TABLE1_BOUNDS = {"k1": (10312, 26242), "c1": (0, 100), "Jp": (0.2, 3.6), "Js": (0.1, 2.0)}
TABLE3_BOUNDS = {**TABLE1_BOUNDS, "k0": (5000, 12732), "J0": (0.05, 0.4), "c0": (0.01, 0.08)}
# the paper's numbers live in the package (tvaopt.paper); the tests read them from there
from tvaopt.paper import NOMINAL_DMF as NOMINAL  # noqa: E402,F401
from tvaopt.paper import TABLE2  # noqa: E402,F401


def random_designs(bounds: dict[str, tuple[float, float]], n: int, seed: int
                   ) -> dict[str, np.ndarray]:
    """``n`` designs uniform in ``bounds``."""
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(lo, hi, n) for k, (lo, hi) in bounds.items()}


def count_measure_rows(problem, monkeypatch) -> list[int]:
    """Record the batch size of every ``problem.measure`` call (one-batch assertions)."""
    rows: list[int] = []
    measure = problem.measure

    def counting(X, measures):
        rows.append(len(X))
        return measure(X, measures)

    monkeypatch.setattr(problem, "measure", counting)
    return rows
