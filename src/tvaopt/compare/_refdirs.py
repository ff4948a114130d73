"""Points spread over the unit simplex: reference directions (NSGA-III, MOEA/D) and weights."""

from __future__ import annotations

from functools import lru_cache
from math import comb

import numpy as np
from pymoo.util.ref_dirs import get_reference_directions

#: Seed of the Riesz s-energy construction. Fixed so that the reference directions are a
#: property of the algorithm configuration, identical for every run seed.
ENERGY_SEED = 1


def das_dennis_partitions(n_obj: int, n_points: int) -> int | None:
    """The number of partitions ``p`` with exactly ``n_points`` Das-Dennis points, or ``None``.

    .. math:: N(p, m) = \\binom{p + m - 1}{m - 1}
    """
    p = 1
    while comb(p + n_obj - 1, n_obj - 1) < n_points:
        p += 1
    return p if comb(p + n_obj - 1, n_obj - 1) == n_points else None


@lru_cache(maxsize=64)
def _simplex_points(n_obj: int, n_points: int) -> np.ndarray:
    p = das_dennis_partitions(n_obj, n_points)
    if p is not None:
        dirs = get_reference_directions("das-dennis", n_obj, n_partitions=p)
    else:
        dirs = get_reference_directions("energy", n_obj, n_points, seed=ENERGY_SEED)
    dirs = np.asarray(dirs, dtype=float)
    dirs.setflags(write=False)
    return dirs


def simplex_points(n_obj: int, n_points: int) -> np.ndarray:
    """``n_points`` points on the unit simplex in ``n_obj`` dimensions, shape ``(n_points, n_obj)``.

    Das-Dennis (a uniform lattice, which always fits for two objectives: ``p = n_points - 1``)
    when some number of partitions gives exactly ``n_points`` points; otherwise Riesz s-energy
    with a fixed seed (:data:`ENERGY_SEED`), so the result is deterministic. Cached, returned
    as a fresh copy.
    """
    if n_points == 1:
        return np.full((1, n_obj), 1.0 / n_obj)
    return _simplex_points(n_obj, n_points).copy()
