"""Non-evolutionary baselines run at exactly the same evaluation budget as the algorithms.

Design: each baseline is a small object with a public :meth:`Baseline.run` (checks the
arguments, owns the budget) and a private ``_run`` hook (spends it), plus the function
:func:`run_baseline`. They are *not* pymoo ``Algorithm`` subclasses: a multi-start
``scipy.optimize.minimize`` drives its own loop and calls the objective itself, which does not
fit pymoo's ask/tell (``infill``/``advance``) protocol without threads or coroutines, and
pymoo's ``("n_eval", n)`` termination is only checked between generations. Here every
evaluation goes through one :class:`~tvaopt.compare._archive.BudgetedEvaluator`, which cuts the
last batch so that exactly ``n_evals`` evaluations are made, and the result is the same
:class:`~tvaopt.compare._archive.Trajectory` a pymoo run gives in
:func:`tvaopt.compare.runner.run_one`, so both kinds are scored by one code path.

Both baselines need finite box bounds and continuous variables; they search in the unit cube
:math:`u \\in [0, 1]^n`, :math:`x = x_l + u (x_u - x_l)`.
"""

from __future__ import annotations

import abc
from math import ceil
from typing import Any, ClassVar

import moocore
import numpy as np
from scipy.optimize import minimize

from tvaopt.compare._archive import (
    BudgetedEvaluator,
    BudgetExhausted,
    EvaluationLog,
    Trajectory,
    trajectory,
)
from tvaopt.compare._checks import check_bounds, check_int, check_rng
from tvaopt.compare._refdirs import simplex_points
from tvaopt.errors import InputError, unknown_name

#: The result of a baseline run (the same type a pymoo run is cut into).
BaselineResult = Trajectory

#: scipy methods that take bounds; the first three get a batched finite-difference gradient.
GRADIENT_METHODS = ("L-BFGS-B", "TNC", "SLSQP")
DERIVATIVE_FREE_METHODS = ("Powell", "Nelder-Mead")
SCALARIZATIONS = ("weighted_sum", "tchebycheff")

#: Weight of the augmentation term of the augmented Tchebycheff scalarisation.
TCHEBYCHEFF_RHO = 1e-3


class Baseline(abc.ABC):
    """An optimiser that spends an exact budget of evaluations on a pymoo problem."""

    name: ClassVar[str]

    def run(self, problem: Any, n_evals: int, seed: int | np.random.Generator, *,
            record_every: int | None = None, keep_archive: bool = False) -> Trajectory:
        """Run on ``problem`` for exactly ``n_evals`` evaluations.

        Parameters
        ----------
        problem : pymoo.core.problem.Problem
            Box-bounded continuous problem (objectives minimised, constraints ``g <= 0``).
        n_evals : int
            Budget [evaluations], >= 1; exactly this many are made.
        seed : int or numpy.random.Generator
            An integer >= 0 (0 is a seed) or a Generator.
        record_every : int or None
            Record the front every that many evaluations; ``None``: at each batch or local run.
        keep_archive : bool
            Keep every evaluation in the result (``archive_X``, ``archive_F``, ``archive_cv``).

        Returns
        -------
        Trajectory
            Final non-dominated feasible set, history ``(n_eval, F_nd)``, evaluation count.
        """
        where = f"{self.name}.run"
        n_evals = check_int(n_evals, "n_evals", minimum=1, where=where)
        if record_every is not None:
            record_every = check_int(record_every, "record_every", minimum=1, where=where)
        rng = check_rng(seed, where=where)
        xl, xu = check_bounds(problem, where=where)
        log = EvaluationLog(problem.n_var, problem.n_obj)
        evaluator = BudgetedEvaluator(problem, n_evals, log)
        try:
            self._run(evaluator, xl, xu, rng)
        except BudgetExhausted:
            pass
        log.mark_boundary()
        return trajectory(log, n_evals, record_every, keep_archive)

    @abc.abstractmethod
    def _run(self, evaluator: BudgetedEvaluator, xl: np.ndarray, xu: np.ndarray,
             rng: np.random.Generator) -> None:
        """Evaluate until the evaluator raises :class:`BudgetExhausted` (never return earlier)."""


class RandomSearch(Baseline):
    """Uniform random sampling in the bounds, evaluated in vectorised batches.

    Parameters
    ----------
    batch_size : int
        Designs per batch (one batch is one "generation" of the history), >= 1.
    """

    name = "random"

    def __init__(self, batch_size: int = 100) -> None:
        self.batch_size = check_int(batch_size, "batch_size", minimum=1, where="random")

    def _run(self, evaluator: BudgetedEvaluator, xl: np.ndarray, xu: np.ndarray,
             rng: np.random.Generator) -> None:
        while True:
            evaluator.evaluate(xl + rng.random((self.batch_size, len(xl))) * (xu - xl))
            evaluator.log.mark_boundary()


class WeightedMultistart(Baseline):
    """Scalarised multi-start local search sweeping weights over the simplex.

    First ``n_init`` uniform random designs estimate the ranges of the objectives. Then, for
    each weight vector :math:`w` (``n_weights`` points spread over the unit simplex) in turn,
    a local optimiser (``scipy.optimize.minimize`` with bounds) starts from a uniform random
    point and minimises the scalarised normalised objectives

    .. math::

        \\tilde f_i = \\frac{f_i - z_i^{\\min}}{z_i^{\\max} - z_i^{\\min}}, \\qquad
        s_{\\mathrm{ws}} = \\sum_i w_i \\tilde f_i, \\qquad
        s_{\\mathrm{tch}} = \\max_i w_i \\tilde f_i + \\rho \\sum_i w_i \\tilde f_i,

    plus ``penalty`` times the constraint violation. :math:`z^{\\min}, z^{\\max}` are the ideal
    and nadir of the feasible front found so far, updated before each local run and fixed
    during it. Each local run may use an equal share of the remaining budget; the weights are
    swept again from new random starts until exactly the budget is spent. Every evaluation,
    including those of the finite-difference gradients, enters the archive.

    The weighted sum finds only the convex hull of a front (e.g. not the interior of ZDT2's
    concave front); the augmented Tchebycheff form reaches non-convex parts but is not smooth,
    so pair it with ``"Powell"`` or ``"Nelder-Mead"``.

    Parameters
    ----------
    n_weights : int
        Number of weight vectors (local runs per sweep), >= 1.
    method : str
        ``"L-BFGS-B"``, ``"TNC"``, ``"SLSQP"`` (forward-difference gradient, the ``n_var + 1``
        points evaluated as one batch) or ``"Powell"``, ``"Nelder-Mead"``.
    scalarization : str
        ``"weighted_sum"`` or ``"tchebycheff"`` (augmented, :math:`\\rho` = 1e-3).
    n_init : int or None
        Initial random designs [evaluations]; ``None``: ``max(n_obj + 1, n_evals // 10)``.
    fd_step : float
        Finite-difference step in the unit cube, in (0, 0.1].
    penalty : float
        Multiplier of the constraint violation added to the scalarised objective, >= 0.
    """

    name = "weighted_multistart"

    def __init__(self, n_weights: int = 10, method: str = "L-BFGS-B",
                 scalarization: str = "weighted_sum", n_init: int | None = None,
                 fd_step: float = 1e-6, penalty: float = 1e3) -> None:
        where = "weighted_multistart"
        self.n_weights = check_int(n_weights, "n_weights", minimum=1, where=where)
        methods = GRADIENT_METHODS + DERIVATIVE_FREE_METHODS
        if method not in methods:
            raise unknown_name("method", method, methods, where=where)
        if scalarization not in SCALARIZATIONS:
            raise unknown_name("scalarization", scalarization, SCALARIZATIONS, where=where)
        if isinstance(fd_step, bool) or not (isinstance(fd_step, float | int)
                                             and 0.0 < fd_step <= 0.1):
            raise InputError("fd_step", fd_step, "a real number in (0, 0.1]", where=where)
        if isinstance(penalty, bool) or not (isinstance(penalty, float | int)
                                             and np.isfinite(penalty) and penalty >= 0):
            raise InputError("penalty", penalty, "a finite real number >= 0", where=where)
        self.method = method
        self.scalarization = scalarization
        self.n_init = None if n_init is None else check_int(n_init, "n_init", minimum=1,
                                                            where=where)
        self.fd_step = float(fd_step)
        self.penalty = float(penalty)

    def _run(self, evaluator: BudgetedEvaluator, xl: np.ndarray, xu: np.ndarray,
             rng: np.random.Generator) -> None:
        log, n_var = evaluator.log, len(xl)
        n_init = self.n_init
        if n_init is None:
            n_init = max(log.n_obj + 1, evaluator.n_evals // 10)
        evaluator.evaluate(xl + rng.random((n_init, n_var)) * (xu - xl))
        log.mark_boundary()
        weights = simplex_points(log.n_obj, self.n_weights)
        while True:
            for k, w in enumerate(weights):
                share = ceil(evaluator.remaining / (len(weights) - k))
                evaluator.cap = log.n + share
                ideal, span = _front_range(log)
                try:
                    self._local(evaluator, w, ideal, span, rng.random(n_var), xl, xu)
                except BudgetExhausted:
                    if evaluator.remaining <= 0:
                        raise
                log.mark_boundary()

    def _local(self, evaluator: BudgetedEvaluator, w: np.ndarray, ideal: np.ndarray,
               span: np.ndarray, u0: np.ndarray, xl: np.ndarray, xu: np.ndarray) -> None:
        """One bounded local run from ``u0`` (unit cube) until convergence or the cap."""

        def scalar(U: np.ndarray) -> np.ndarray:
            F, cv = evaluator.evaluate(xl + np.clip(U, 0.0, 1.0) * (xu - xl))
            Fn = (F - ideal) / span * w
            s = Fn.max(axis=1) + TCHEBYCHEFF_RHO * Fn.sum(axis=1) \
                if self.scalarization == "tchebycheff" else Fn.sum(axis=1)
            return s + self.penalty * cv

        bounds = [(0.0, 1.0)] * len(u0)
        if self.method in GRADIENT_METHODS:
            def fun_and_grad(u: np.ndarray) -> tuple[float, np.ndarray]:
                u = np.clip(u, 0.0, 1.0)
                # forward step, backward where the forward one would leave the cube
                h = np.where(u + self.fd_step <= 1.0, self.fd_step, -self.fd_step)
                s = scalar(np.vstack([u, u + np.diag(h)]))
                return float(s[0]), (s[1:] - s[0]) / h

            minimize(fun_and_grad, u0, jac=True, method=self.method, bounds=bounds)
        else:
            minimize(lambda u: float(scalar(u[None, :])[0]), u0, method=self.method,
                     bounds=bounds)


def _front_range(log: EvaluationLog) -> tuple[np.ndarray, np.ndarray]:
    """Ideal and span (nadir - ideal, 1 where degenerate) of the feasible front so far."""
    _, F, cv = log.arrays()
    pool = F[cv <= 0.0] if np.any(cv <= 0.0) else F
    front = pool[moocore.is_nondominated(pool)]
    ideal = front.min(axis=0)
    span = front.max(axis=0) - ideal
    return ideal, np.where(span > 0.0, span, 1.0)


#: The baselines by name (the same names are in :data:`tvaopt.compare.algorithms.ALGORITHMS`).
BASELINES: dict[str, type[Baseline]] = {
    "random": RandomSearch,
    "weighted_multistart": WeightedMultistart,
}


def run_baseline(name: str, problem: Any, n_evals: int, seed: int | np.random.Generator,
                 *, record_every: int | None = None, keep_archive: bool = False,
                 **params: Any) -> Trajectory:
    """Run the baseline ``name`` with constructor ``params`` for exactly ``n_evals`` evaluations.

    Returns a :class:`~tvaopt.compare._archive.Trajectory` (``X``, ``F``: final front;
    ``history``: ``(n_eval, F_nd)`` per batch or local run). Unknown names and parameters
    raise :class:`~tvaopt.errors.InputError` listing the allowed ones.
    """
    if name not in BASELINES:
        raise unknown_name("baseline", name, BASELINES, where="run_baseline")
    from tvaopt.compare.algorithms import make_algorithm  # algorithms imports this module

    baseline = make_algorithm(name, problem.n_obj, **params)
    return baseline.run(problem, n_evals, seed, record_every=record_every,
                        keep_archive=keep_archive)
