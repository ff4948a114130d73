"""Shared test data: the paper's bounds and designs (Tables 1-4, Eqs. 40-43)."""

from __future__ import annotations

import numpy as np

TABLE1_BOUNDS = {"k1": (10312, 26242), "c1": (0, 100), "Jp": (0.2, 3.6), "Js": (0.1, 2.0)}
TABLE3_BOUNDS = {**TABLE1_BOUNDS, "k0": (5000, 12732), "J0": (0.05, 0.4), "c0": (0.01, 0.08)}
NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}

# Table 2: speed, k1*, c1*, Jp*, Js*, min std(Tg), nominal std(Tg)
TABLE2 = [
    (800, 10501, 51, 3.6, 0.1, 33, 92),
    (1000, 10503, 50, 3.5, 0.1, 28, 126),
    (1200, 11157, 64, 3.4, 2.0, 23, 127),
    (1400, 10854, 85, 3.4, 1.9, 19, 38),
    (1600, 10867, 88, 2.3, 2.0, 17, 25),
    (1800, 11228, 94, 2.1, 1.7, 16, 22),
    (2000, 11218, 94, 1.7, 1.6, 15, 21),
]


def random_designs(bounds: dict[str, tuple[float, float]], n: int, seed: int
                   ) -> dict[str, np.ndarray]:
    """``n`` designs uniform in ``bounds``."""
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(lo, hi, n) for k, (lo, hi) in bounds.items()}
