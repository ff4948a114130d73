"""The evaluation log every run keeps, and the fronts read from it at exact evaluation counts.

Every optimiser, pymoo's or a baseline, writes each evaluation it makes, in order, into an
:class:`EvaluationLog`. The front of a run after ``b`` evaluations is then defined the same way
for all of them: the non-dominated feasible points among the first ``b`` evaluations. This makes
the budget exact even for generational algorithms, whose last generation overshoots a
``("n_eval", n)`` termination by up to one batch of offspring: evaluations beyond the budget are
made but never counted.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import moocore
import numpy as np
from pymoo.core.evaluator import Evaluator

from tvaopt.compare._population import designs_of, objectives_of, set_rows

#: Tolerance on ``|h|`` of equality constraints, pymoo's default (``cv_eq.eps``).
EQ_TOLERANCE = 1e-4


def constraint_violation(G: np.ndarray | None, H: np.ndarray | None, n: int) -> np.ndarray:
    """Total constraint violation of ``n`` designs, shape ``(n,)``; 0 means feasible.

    .. math:: \\mathrm{CV} = \\sum_j \\max(0, g_j) + \\sum_k \\max(0, |h_k| - \\varepsilon)

    with :math:`\\varepsilon` = :data:`EQ_TOLERANCE` (pymoo's convention ``g <= 0``).
    """
    cv = np.zeros(n)
    if G is not None and np.size(G):
        cv += np.maximum(0.0, np.asarray(G, dtype=float).reshape(n, -1)).sum(axis=1)
    if H is not None and np.size(H):
        h = np.abs(np.asarray(H, dtype=float).reshape(n, -1))
        cv += np.maximum(0.0, h - EQ_TOLERANCE).sum(axis=1)
    return cv


@dataclass
class EvaluationLog:
    """Designs, objectives [objective units] and constraint violation, in evaluation order."""

    n_var: int
    n_obj: int
    _X: list[np.ndarray] = field(default_factory=list)
    _F: list[np.ndarray] = field(default_factory=list)
    _cv: list[np.ndarray] = field(default_factory=list)
    n: int = 0
    #: Evaluation counts at which the optimiser finished a generation (or a local run).
    boundaries: list[int] = field(default_factory=list)

    def add(self, X: np.ndarray, F: np.ndarray, G: Any = None, H: Any = None) -> None:
        """Append a batch of evaluated designs."""
        X = np.asarray(X, dtype=float).reshape(-1, self.n_var)
        F = np.asarray(F, dtype=float).reshape(-1, self.n_obj)
        self._X.append(X)
        self._F.append(F)
        self._cv.append(constraint_violation(G, H, len(X)))
        self.n += len(X)

    def mark_boundary(self) -> None:
        """Note that a generation ends at the current evaluation count."""
        if not self.boundaries or self.boundaries[-1] != self.n:
            self.boundaries.append(self.n)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(X, F, CV)`` of all evaluations, shapes ``(n, n_var)``, ``(n, n_obj)``, ``(n,)``."""
        if not self._X:
            return np.empty((0, self.n_var)), np.empty((0, self.n_obj)), np.empty(0)
        return np.vstack(self._X), np.vstack(self._F), np.concatenate(self._cv)


class LoggingEvaluator(Evaluator):
    """A pymoo :class:`~pymoo.core.evaluator.Evaluator` that writes every evaluation to a log."""

    def __init__(self, log: EvaluationLog) -> None:
        super().__init__()
        self.log = log

    def _eval(self, problem: Any, pop: Any, evaluate_values_of: Any, **kwargs: Any) -> None:
        # pymoo's Evaluator._eval, keeping X and the outputs for the log: reading them back
        # from the population (four Population.get loops over the individuals) cost about
        # a tenth of a single-speed NSGA2 run; the values are read and written directly
        # (tvaopt.compare._population), as Population.get and Population.set do
        X = designs_of(pop)
        out = problem.evaluate(X, return_values_of=evaluate_values_of,
                               return_as_dictionary=True, **kwargs)
        for key, val in out.items():
            if val is not None:
                set_rows(pop, key, val)
        keys = out.keys()
        for ind in pop:
            ind.evaluated.update(keys)
        F = out["F"] if out.get("F") is not None else objectives_of(pop)
        self.log.add(X, F, out.get("G"), out.get("H"))


class BudgetExhausted(Exception):
    """Raised by :class:`BudgetedEvaluator` when the budget, or the current cap, is spent."""


class BudgetedEvaluator:
    """Evaluate batches of designs, never more than ``n_evals`` in total.

    A batch that does not fit is cut: its first rows are evaluated and logged, then
    :class:`BudgetExhausted` is raised. ``cap`` (an absolute evaluation count) stops one phase
    of an optimiser earlier, e.g. one local run of a multi-start method.
    """

    def __init__(self, problem: Any, n_evals: int, log: EvaluationLog) -> None:
        self.problem = problem
        self.n_evals = n_evals
        self.log = log
        self.cap = n_evals

    @property
    def remaining(self) -> int:
        """Evaluations left in the whole budget."""
        return self.n_evals - self.log.n

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Objectives ``(k, n_obj)`` and constraint violation ``(k,)`` of the rows of ``X``."""
        room = min(self.n_evals, self.cap) - self.log.n
        if room <= 0:
            raise BudgetExhausted
        X = np.atleast_2d(np.asarray(X, dtype=float))
        take = X[:room]
        out = self.problem.evaluate(take, return_values_of=["F", "G", "H"],
                                    return_as_dictionary=True)
        F = np.asarray(out["F"], dtype=float).reshape(len(take), -1)
        self.log.add(take, F, out.get("G"), out.get("H"))
        if len(X) > room:
            raise BudgetExhausted
        return F, self.log._cv[-1]


def checkpoints(log: EvaluationLog, n_evals: int, record_every: int | None) -> list[int]:
    """Evaluation counts at which the front is recorded, the last one ``min(n_evals, log.n)``.

    ``record_every=None``: at each generation boundary within the budget; an integer: at its
    multiples (a grid shared by all algorithms, convenient for convergence curves).
    """
    end = min(n_evals, log.n)
    if end <= 0:
        return []
    if record_every is None:
        points = {b for b in log.boundaries if 0 < b < end}
    else:
        points = set(range(record_every, end, record_every))
    points.add(end)
    return sorted(points)


def prefix_fronts(F: np.ndarray, cv: np.ndarray, counts: list[int]) -> list[np.ndarray]:
    """Indices of the non-dominated feasible points among the first ``b`` rows, for each ``b``.

    Incremental: the front of a longer prefix is the front of (previous front + new points),
    since a dominated point stays dominated. Of duplicate points the earliest is kept.
    """
    feasible = cv <= 0.0
    front = np.empty(0, dtype=int)
    start = 0
    out = []
    for b in counts:
        new = np.arange(start, b)[feasible[start:b]]
        cand = np.concatenate([front, new])
        if len(cand):
            front = cand[moocore.is_nondominated(F[cand])]
        start = b
        out.append(front.copy())
    return out


@dataclass(frozen=True)
class Trajectory:
    """What a run produced within its budget (shared by pymoo runs and baselines).

    Attributes
    ----------
    X, F : numpy.ndarray
        Final front: non-dominated feasible designs ``(k, n_var)`` and objectives
        ``(k, n_obj)`` among the first ``n_evals`` evaluations.
    history : tuple of (int, numpy.ndarray)
        ``(n_eval, F_nd)`` at each checkpoint, the last one at the budget.
    n_evals_used : int
        Evaluations the optimiser made; only the first ``n_evals`` count.
    archive_X, archive_F, archive_cv : numpy.ndarray or None
        All counted evaluations in order, if kept.
    """

    X: np.ndarray
    F: np.ndarray
    history: tuple[tuple[int, np.ndarray], ...]
    n_evals_used: int
    archive_X: np.ndarray | None
    archive_F: np.ndarray | None
    archive_cv: np.ndarray | None


def trajectory(log: EvaluationLog, n_evals: int, record_every: int | None,
               keep_archive: bool) -> Trajectory:
    """Cut ``log`` at the budget and read the front at each checkpoint."""
    X, F, cv = log.arrays()
    end = min(n_evals, log.n)
    X, F, cv = X[:end], F[:end], cv[:end]
    counts = checkpoints(log, n_evals, record_every)
    fronts = prefix_fronts(F, cv, counts)
    final = fronts[-1] if fronts else np.empty(0, dtype=int)
    return Trajectory(
        X=X[final], F=F[final],
        history=tuple((b, F[idx]) for b, idx in zip(counts, fronts, strict=True)),
        n_evals_used=log.n,
        archive_X=X if keep_archive else None,
        archive_F=F if keep_archive else None,
        archive_cv=cv if keep_archive else None,
    )
