"""A problem whose ``measure`` runs in chunks, optionally in parallel.

The GSA functions evaluate a whole analysis in one ``problem.measure`` call. A Sobol' analysis
of the peak-to-peak functionals is large (:math:`N (m + 2)` designs at a few ms each, since the
extrema need a grid search), so :class:`BatchedProblem` splits that call into chunks and maps
them with any ``map``-like callable, e.g. ``concurrent.futures.ProcessPoolExecutor().map``.
The problem is passed in (composition); nothing global changes.

The exact solver's measures of a design do not depend on the other designs of its batch to
rounding (measured on the DMF: the 41 MDR designs alone, one by one, and stacked on a Sobol'
sample agree within 2e-16 relative in all six functionals), so chunking does not change the
results beyond rounding.
"""

from __future__ import annotations

import functools
import numbers
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

import numpy as np

from tvaopt.errors import InputError

__all__ = ["BatchedProblem"]

Mapper = Callable[..., Iterable[Any]]


class BatchedProblem:
    """Wraps a problem with the GSA's batch interface; ``measure`` runs chunk by chunk.

    Parameters
    ----------
    problem : MeasurableProblem
        Supplies ``var_names``, ``xl``, ``xu``, ``named_designs``, ``measure`` and, if present,
        ``model``. Must be picklable for a process pool.
    batch_size : int, default 4096
        Designs per ``problem.measure`` call.
    mapper : callable, optional
        ``mapper(func, chunks)`` returning the results in order (builtin ``map`` by default;
        ``ProcessPoolExecutor.map`` to use several processes).

    Attributes
    ----------
    calls : int
        Number of ``problem.measure`` calls made so far.
    """

    def __init__(self, problem: Any, batch_size: int = 4096, mapper: Mapper | None = None):
        if (isinstance(batch_size, bool) or not isinstance(batch_size, numbers.Integral)
                or batch_size < 1):
            raise InputError("batch_size", batch_size, "an integer >= 1",
                             where="BatchedProblem")
        if mapper is not None and not callable(mapper):
            raise InputError("mapper", type(mapper).__name__, "None or a map-like callable",
                             where="BatchedProblem")
        self.problem = problem
        self.batch_size = int(batch_size)
        self.mapper: Mapper = map if mapper is None else mapper
        self.calls = 0

    @property
    def var_names(self) -> list[str]:
        """Design parameter names of the wrapped problem."""
        return list(self.problem.var_names)

    @property
    def xl(self) -> np.ndarray:
        """Lower optimisation bounds of the wrapped problem."""
        return np.asarray(self.problem.xl)

    @property
    def xu(self) -> np.ndarray:
        """Upper optimisation bounds of the wrapped problem."""
        return np.asarray(self.problem.xu)

    @property
    def named_designs(self) -> dict[str, dict[str, float]]:
        """Named designs of the wrapped problem."""
        return self.problem.named_designs

    @property
    def model(self) -> Any:
        """The wrapped problem's model (``None`` if it has none)."""
        return getattr(self.problem, "model", None)

    def _chunks(self, X: np.ndarray) -> Iterator[np.ndarray]:
        for lo in range(0, X.shape[0], self.batch_size):
            yield X[lo : lo + self.batch_size]

    def measure(self, X: np.ndarray, measures: Sequence[str]) -> np.ndarray:
        """``problem.measure`` on chunks of ``batch_size`` rows, stacked, shape (n, k)."""
        X = np.asarray(X, dtype=float)
        func = functools.partial(self.problem.measure, measures=list(measures))
        parts = [np.asarray(Y, dtype=float) for Y in self.mapper(func, self._chunks(X))]
        self.calls += len(parts)
        return np.concatenate(parts, axis=0)
