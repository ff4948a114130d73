"""One seeded run of one optimiser on one problem at an exact budget: :func:`run_one`.

Budget accounting: pymoo checks ``("n_eval", n)`` only between generations, so a generational
algorithm overshoots by up to one batch of offspring (e.g. NSGA-II with 100 offspring stopped
at 250 evaluations makes 300). Every evaluation is therefore logged in order, and the run's
front after ``b`` evaluations is the non-dominated feasible set of the first ``b`` evaluations
(the "archive" front); the final front is the one at ``n_evals``. This is exact for every
optimiser, baselines included, and it counts what was *found*, which is what a designer keeps.
pymoo's own final population may have been selected with help of the extra evaluations and is
not used. ``n_evals_used`` records how many evaluations were actually made.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from pymoo.core.callback import Callback
from pymoo.core.problem import Problem
from pymoo.optimize import minimize

from tvaopt.compare._archive import EvaluationLog, LoggingEvaluator, Trajectory, trajectory
from tvaopt.compare._checks import check_int, check_seed
from tvaopt.compare.algorithms import make_algorithm
from tvaopt.compare.baselines import Baseline
from tvaopt.errors import InputError


@dataclass(frozen=True)
class RunRecord:
    """The outcome of one run.

    Attributes
    ----------
    problem, algorithm : str
        Names (the problem's defaults to its class name).
    params : mapping
        Algorithm parameters as given (defaults not expanded).
    seed : int
        The run's seed.
    n_evals : int
        Budget [evaluations]; only the first ``n_evals`` evaluations count.
    n_evals_used : int
        Evaluations the optimiser made (>= ``n_evals`` for generational algorithms).
    X, F : numpy.ndarray
        Final front: non-dominated feasible designs ``(k, n_var)`` and objectives
        ``(k, n_obj)`` [objective units] among the first ``n_evals`` evaluations.
    history : tuple of (int, numpy.ndarray)
        ``(n_eval, F_nd)`` at each checkpoint (each generation, or every ``record_every``
        evaluations); the last entry is at ``n_evals`` and equals ``F``.
    wall_time : float
        Run time [s].
    archive_X, archive_F, archive_cv : numpy.ndarray or None
        Every counted evaluation in order, when run with ``keep_archive=True``.
    """

    problem: str
    algorithm: str
    params: Mapping[str, Any]
    seed: int
    n_evals: int
    n_evals_used: int
    X: np.ndarray
    F: np.ndarray
    history: tuple[tuple[int, np.ndarray], ...]
    wall_time: float
    archive_X: np.ndarray | None = None
    archive_F: np.ndarray | None = None
    archive_cv: np.ndarray | None = None

    @property
    def history_evals(self) -> np.ndarray:
        """Evaluation counts of the history checkpoints, shape ``(n_checkpoints,)``."""
        return np.array([n for n, _ in self.history], dtype=int)


class _BoundaryCallback(Callback):
    """Marks the end of each generation in the evaluation log (lighter than save_history)."""

    def __init__(self, log: EvaluationLog,
                 on_generation: Callable[[int], None] | None = None) -> None:
        super().__init__()
        self.log = log
        self.on_generation = on_generation

    def notify(self, algorithm: Any) -> None:
        self.log.mark_boundary()
        if self.on_generation is not None:
            self.on_generation(int(algorithm.evaluator.n_eval))


def run_one(problem: Problem, algorithm_name: str, params: Mapping[str, Any] | None,
            seed: int, n_evals: int, *, record_every: int | None = None,
            keep_archive: bool = False, problem_name: str | None = None,
            on_generation: Callable[[int], None] | None = None) -> RunRecord:
    """Run ``algorithm_name`` on ``problem`` with a fixed seed for exactly ``n_evals`` evaluations.

    Parameters
    ----------
    problem : pymoo.core.problem.Problem
        Any pymoo problem with at least two objectives.
    algorithm_name : str
        A key of :data:`tvaopt.compare.algorithms.ALGORITHMS`.
    params : mapping or None
        Algorithm parameters (checked: unknown names raise).
    seed : int
        Seed >= 0 (0 is a seed). The same seed gives the same front.
    n_evals : int
        Budget [evaluations], >= 1.
    record_every : int or None
        Checkpoints of the history: ``None`` at each generation, else every that many
        evaluations (a grid shared by all algorithms).
    keep_archive : bool
        Keep every counted evaluation in the record (memory: ``n_evals x (n_var + n_obj)``).
    problem_name : str or None
        Name stored in the record; default the problem's class name.
    on_generation : callable, optional
        Called with the evaluation count after each generation (progress bars); pymoo
        algorithms only.

    Returns
    -------
    RunRecord
    """
    where = "run_one"
    if not isinstance(problem, Problem):
        raise InputError("problem", type(problem).__name__, "a pymoo Problem", where=where)
    seed = check_seed(seed, where=where)
    n_evals = check_int(n_evals, "n_evals", minimum=1, where=where)
    if record_every is not None:
        record_every = check_int(record_every, "record_every", minimum=1, where=where)
    params = dict(params or {})
    optimiser = make_algorithm(algorithm_name, problem.n_obj, **params)

    start = time.perf_counter()
    if isinstance(optimiser, Baseline):
        traj = optimiser.run(problem, n_evals, seed, record_every=record_every,
                             keep_archive=keep_archive)
    else:
        traj = _run_pymoo(problem, optimiser, seed, n_evals, record_every, keep_archive,
                          on_generation)
    wall_time = time.perf_counter() - start
    return RunRecord(
        problem=problem_name if problem_name is not None else type(problem).__name__,
        algorithm=algorithm_name, params=params, seed=seed, n_evals=n_evals,
        n_evals_used=traj.n_evals_used, X=traj.X, F=traj.F, history=traj.history,
        wall_time=wall_time, archive_X=traj.archive_X, archive_F=traj.archive_F,
        archive_cv=traj.archive_cv,
    )


def _run_pymoo(problem: Problem, algorithm: Any, seed: int, n_evals: int,
               record_every: int | None, keep_archive: bool,
               on_generation: Callable[[int], None] | None = None) -> Trajectory:
    log = EvaluationLog(problem.n_var, problem.n_obj)
    minimize(problem, algorithm, termination=("n_eval", n_evals), seed=seed,
             callback=_BoundaryCallback(log, on_generation), evaluator=LoggingEvaluator(log),
             verbose=False)
    log.mark_boundary()
    return trajectory(log, n_evals, record_every, keep_archive)
