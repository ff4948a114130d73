"""Indicator values of every run of a study, in one fixed space per problem: :func:`score_runs`."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from tvaopt.compare._checks import check_fraction
from tvaopt.compare.indicators import (
    DEFAULT_MARGIN,
    INDICATORS,
    ObjectiveSpace,
    build_space,
    indicator_trace,
)
from tvaopt.compare.runner import RunRecord
from tvaopt.errors import InputError, unknown_name

#: Fraction of the best final hypervolume of a problem that a run must reach.
DEFAULT_TARGET_FRACTION = 0.99


@dataclass(frozen=True)
class RunScore:
    """Indicators of one run.

    Attributes
    ----------
    problem, algorithm : str
    seed : int
    hv, igd_plus : float
        Final hypervolume and IGD+ in the problem's normalised space (0 and inf for a run
        without a feasible point).
    evals_to_target : float
        First checkpoint [evaluations] at which the hypervolume reached the problem's target
        (``target_fraction`` x the best final hypervolume of any run of that problem); ``inf``
        if the run did not reach it within its budget; NaN if the target is undefined (the
        best final hypervolume is 0). Resolution: the run's checkpoints.
    n_eval, hv_trace, igd_plus_trace : numpy.ndarray
        Checkpoints [evaluations] and the indicators there.
    """

    problem: str
    algorithm: str
    seed: int
    hv: float
    igd_plus: float
    evals_to_target: float
    n_eval: np.ndarray
    hv_trace: np.ndarray
    igd_plus_trace: np.ndarray

    def value(self, indicator: str) -> float:
        """Final value of ``indicator`` (``"hv"`` or ``"igd_plus"``)."""
        if indicator not in INDICATORS:
            raise unknown_name("indicator", indicator, INDICATORS, where="RunScore.value")
        return self.hv if indicator == "hv" else self.igd_plus

    def trace(self, indicator: str) -> tuple[np.ndarray, np.ndarray]:
        """``(n_eval, values)`` of ``indicator`` over the run."""
        if indicator not in INDICATORS:
            raise unknown_name("indicator", indicator, INDICATORS, where="RunScore.trace")
        return self.n_eval, self.hv_trace if indicator == "hv" else self.igd_plus_trace


@dataclass(frozen=True)
class ScoreTable:
    """Scores of all runs, with the space and hypervolume target of each problem.

    Attributes
    ----------
    scores : tuple of RunScore
        In the order of the records.
    spaces : dict of str to ObjectiveSpace
        The scoring space of each problem (record these: they define the numbers).
    targets : dict of str to float
        Hypervolume each run had to reach for ``evals_to_target``.
    target_fraction : float
    """

    scores: tuple[RunScore, ...]
    spaces: dict[str, ObjectiveSpace]
    targets: dict[str, float]
    target_fraction: float

    def problems(self) -> list[str]:
        """Problem names in order of first appearance."""
        return list(dict.fromkeys(s.problem for s in self.scores))

    def groups(self, problem: str) -> dict[str, list[RunScore]]:
        """Runs of ``problem`` by algorithm, algorithms in order of first appearance."""
        if problem not in self.spaces:
            raise unknown_name("problem", problem, self.spaces, where="ScoreTable.groups")
        out: dict[str, list[RunScore]] = {}
        for s in self.scores:
            if s.problem == problem:
                out.setdefault(s.algorithm, []).append(s)
        return out

    def traces(self, problem: str, indicator: str = "hv"
               ) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
        """Per algorithm, the ``(n_eval, values)`` trace of each run (for convergence plots)."""
        return {alg: [s.trace(indicator) for s in runs]
                for alg, runs in self.groups(problem).items()}


def score_runs(records: Iterable[RunRecord], *,
               spaces: Mapping[str, ObjectiveSpace] | None = None,
               margin: float = DEFAULT_MARGIN,
               target_fraction: float = DEFAULT_TARGET_FRACTION) -> ScoreTable:
    """Score every run in the space of its problem.

    Parameters
    ----------
    records : iterable of RunRecord
        All runs of the study (any mix of problems, algorithms and seeds).
    spaces : mapping of str to ObjectiveSpace, optional
        Spaces per problem name; problems not given get :func:`build_space` of the final
        fronts of all their runs with ``margin``.
    margin : float
        Reference point margin for the spaces built here.
    target_fraction : float
        In (0, 1]: ``evals_to_target`` is the evaluations to reach that fraction of the best
        final hypervolume of any run of the problem.

    Returns
    -------
    ScoreTable
    """
    where = "score_runs"
    records = list(records)
    if not records:
        raise InputError("records", 0, "at least one RunRecord", where=where)
    target_fraction = check_fraction(target_fraction, "target_fraction", where=where)
    by_problem: dict[str, list[RunRecord]] = {}
    for r in records:
        by_problem.setdefault(r.problem, []).append(r)
    all_spaces = dict(spaces or {})
    for problem, runs in by_problem.items():
        if problem not in all_spaces:
            all_spaces[problem] = build_space([r.F for r in runs], margin=margin)

    partial = []
    for r in records:
        space = all_spaces[r.problem]
        n_eval, hv = indicator_trace(r.history, space, "hv")
        _, igd = indicator_trace(r.history, space, "igd_plus")
        partial.append((r, n_eval, hv, igd))
    targets = {p: target_fraction * max(hv[-1] if len(hv) else 0.0
                                         for r, _, hv, _ in partial if r.problem == p)
               for p in by_problem}

    scores = []
    for r, n_eval, hv, igd in partial:
        target = targets[r.problem]
        if target <= 0.0:
            evals = float("nan")
        else:
            hit = np.flatnonzero(hv >= target)
            evals = float(n_eval[hit[0]]) if len(hit) else float("inf")
        scores.append(RunScore(
            problem=r.problem, algorithm=r.algorithm, seed=r.seed,
            hv=float(hv[-1]) if len(hv) else 0.0,
            igd_plus=float(igd[-1]) if len(igd) else float("inf"),
            evals_to_target=evals, n_eval=n_eval, hv_trace=hv, igd_plus_trace=igd))
    return ScoreTable(tuple(scores), {p: all_spaces[p] for p in by_problem}, targets,
                      target_fraction)
