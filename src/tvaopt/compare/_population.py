"""Reading and writing a pymoo population's values directly.

pymoo keeps a population as an array of :class:`~pymoo.core.individual.Individual` objects
and moves values in and out through :meth:`Population.get` and :meth:`Population.set`, which
look each key up by name on every individual (``hasattr``, then ``getattr``: for ``FEAS`` and
``CV`` the property runs twice). These functions do the same for the keys pymoo's operators
use most, through each individual's property (``X``, ``F``, ``G``, ``H``, ``CV``) or its
``data`` dictionary, where ``Individual.set`` puts any other key.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pymoo.core.individual import Individual


def designs_of(pop: Any) -> np.ndarray:
    """The design vectors of a pymoo population, shape ``(len(pop), n_var)``: what
    ``pop.get("X")`` returns (the same arrays, in one :func:`numpy.array`), read through each
    individual's ``X`` property instead of :meth:`Individual.get`'s generic lookup.

    pymoo's duplicate elimination reads the designs of the population and of the offspring
    each time it checks a batch, several times a generation: with this instead of
    ``Population.get``, a paper-setting NSGA-II run on ``dmf`` takes 4-6% less CPU time for
    the same front (``benchmarks/duplicate_check.py``: 1.042x and 1.055x in two runs)."""
    return np.array([ind.X for ind in pop])


def objectives_of(pop: Any) -> np.ndarray:
    """The objective vectors of a population, shape ``(len(pop), n_obj)``: ``pop.get("F")``."""
    return np.array([ind.F for ind in pop])


def set_designs(pop: Any, X: np.ndarray) -> None:
    """Give each individual of ``pop`` its row of the 2-D array ``X``, as ``pop.set("X", X)``
    does: a copy of the row (a view of ``X``)."""
    for ind, x in zip(pop, X, strict=True):
        ind.X = x.copy()


def set_rows(pop: Any, key: str, values: Any) -> None:
    """``pop.set(key, values)``: each individual gets ``values[i]``, copied where it is a view.

    Done directly for a key that is a property of :class:`Individual` (``F``, ``G``, ``H``,
    ``X``, ``CV``, ...) and an array of one row per individual; anything else (a scalar for
    all, another key, a length that does not match, which pymoo refuses) is left to
    :meth:`Population.set`.
    """
    if not (isinstance(getattr(Individual, key, None), property)
            and isinstance(values, np.ndarray) and values.ndim >= 1
            and len(values) == len(pop)):
        pop.set(key, values)
        return
    for ind, v in zip(pop, values, strict=True):
        if isinstance(v, np.ndarray) and not v.flags["OWNDATA"]:
            v = v.copy()
        setattr(ind, key, v)
