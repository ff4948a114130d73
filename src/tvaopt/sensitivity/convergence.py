"""Convergence of the MDR indices in the number of Gauss nodes N (paper Section 3).

The accuracy of Eqs. 8-10 depends on the Gauss rule of Eq. 9; the paper settles on N = 10
after such a study. :func:`convergence_study` computes the MDR indices for a list of N on one
batched evaluation of the model and reports, for each N, the largest change of any total
index relative to the largest N.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tvaopt.errors import InputError
from tvaopt.sensitivity import mdr
from tvaopt.sensitivity.outputs import Func, evaluate
from tvaopt.sensitivity.outputs import output_names as resolve_output_names
from tvaopt.sensitivity.problem import check_nodes, parse_problem

__all__ = ["DEFAULT_NS", "ConvergenceStudy", "convergence_study"]

#: Default numbers of Gauss nodes of a convergence study.
DEFAULT_NS: tuple[int, ...] = (2, 3, 4, 6, 8, 10, 12, 16)


def _csv_text(rows: Sequence[Mapping[str, Any]], fieldnames: Sequence[str]) -> str:
    """``rows`` as CSV text with a header, floats in full precision (``repr``); shared with
    :meth:`tvaopt.sensitivity.sobol.Comparison.to_csv`."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fieldnames, lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: repr(v) if isinstance(v, float) else v for k, v in row.items()}
                     for row in rows)
    return buf.getvalue()


def _aligned(head: Sequence[Any], body: Sequence[Sequence[Any]]) -> list[str]:
    """``head`` and ``body`` as lines of right-aligned columns, two spaces apart; shared with
    :meth:`tvaopt.sensitivity.sobol.Comparison.format`."""
    widths = [max(len(str(x)) for x in col) for col in zip(head, *body, strict=True)]
    return ["  ".join(str(x).rjust(w) for x, w in zip(line, widths, strict=True))
            for line in (head, *body)]


@dataclass(frozen=True)
class ConvergenceStudy:
    """MDR indices for several numbers of Gauss nodes.

    Attributes
    ----------
    Ns : tuple of int
        Numbers of nodes, increasing.
    names, output_names : tuple of str
        Input and output names.
    S1, ST : ndarray, shape (len(Ns), m, k)
        First-order and total indices (Eqs. 8, 10) for each N.
    evaluations : tuple of int
        Model evaluations of each analysis, :math:`m N + 1`.
    """

    Ns: tuple[int, ...]
    names: tuple[str, ...]
    output_names: tuple[str, ...]
    S1: np.ndarray
    ST: np.ndarray
    evaluations: tuple[int, ...]

    @property
    def change(self) -> np.ndarray:
        """``|ST(N) - ST(N_max)|``, shape (len(Ns), m, k)."""
        return np.abs(self.ST - self.ST[-1])

    @property
    def max_change(self) -> np.ndarray:
        """Largest ``|ST(N) - ST(N_max)|`` over inputs and outputs, shape (len(Ns),)."""
        return self.change.max(axis=(1, 2))

    def rows(self) -> list[dict[str, Any]]:
        """One row per (N, output, input): ``N``, ``evaluations``, ``output``, ``input``,
        ``S1``, ``ST``, ``change``."""
        change = self.change
        return [
            {"N": N, "evaluations": self.evaluations[a], "output": out, "input": name,
             "S1": float(self.S1[a, i, j]), "ST": float(self.ST[a, i, j]),
             "change": float(change[a, i, j])}
            for a, N in enumerate(self.Ns)
            for j, out in enumerate(self.output_names)
            for i, name in enumerate(self.names)
        ]

    def to_csv(self) -> str:
        """:meth:`rows` as CSV text."""
        rows = self.rows()
        return _csv_text(rows, list(rows[0]))

    def format(self, digits: int = 4) -> str:
        """Total indices per N as a plain-text table, with the max change to the largest N."""
        cols = [f"{out}:{name}" for out in self.output_names for name in self.names]
        head = ["N", *cols, "max change"]
        body = [
            [str(N), *(f"{v:.{digits}f}" for v in self.ST[a].T.ravel()),
             f"{self.max_change[a]:.2e}"]
            for a, N in enumerate(self.Ns)
        ]
        return "\n".join(_aligned(head, body))


def convergence_study(
    problem: Mapping[str, Any],
    func: Func,
    Ns: Sequence[int] = DEFAULT_NS,
    *,
    cut_point: ArrayLike | Mapping[str, float] | None = None,
    output_names: Sequence[str] | None = None,
    zero_tol: float = mdr.ZERO_TOL,
    on_constant: mdr.OnConstant = "zero",
) -> ConvergenceStudy:
    """MDR indices for each N in ``Ns``, from one call of ``func`` on all the designs.

    Parameters
    ----------
    problem : dict
        SALib problem dict.
    func : callable
        Vectorised model X (n, m) -> Y (n,) or (n, k).
    Ns : sequence of int, default ``DEFAULT_NS``
        Distinct numbers of Gauss nodes (each ``2 <= N <= 100``); sorted increasingly.
    cut_point, zero_tol, on_constant
        As in :func:`tvaopt.sensitivity.mdr.analyze`.
    output_names : sequence of str, optional
        Names of the output columns.

    Returns
    -------
    ConvergenceStudy
    """
    where = "convergence_study"
    space = parse_problem(problem, where=where)
    if isinstance(Ns, str) or not hasattr(Ns, "__len__") or len(Ns) < 1:
        raise InputError("Ns", Ns, "a non-empty sequence of integers >= 2", where=where)
    Ns_t = tuple(sorted(check_nodes(N, where=where, field="Ns[...]") for N in Ns))
    if len(set(Ns_t)) != len(Ns_t):
        raise InputError("Ns", list(Ns), "distinct numbers of nodes", where=where)
    c = space.cut_point(cut_point, where=where)
    rules = [space.gauss(N) for N in Ns_t]
    designs = [mdr.design(c, nodes) for nodes, _ in rules]
    Y2, _ = evaluate(func, np.vstack(designs), where=where)
    names = resolve_output_names(output_names, Y2.shape[1], where=where)
    S1, ST = [], []
    start = 0
    for X, (_, weights) in zip(designs, rules, strict=True):
        res = mdr.indices(space, c, weights, Y2[start : start + X.shape[0]], one_d=False,
                          output_names=names, higher_order=None, zero_tol=zero_tol,
                          on_constant=on_constant, where=where)
        start += X.shape[0]
        S1.append(res["S1"])
        ST.append(res["ST"])
    return ConvergenceStudy(
        Ns=Ns_t, names=space.names, output_names=names, S1=np.array(S1), ST=np.array(ST),
        evaluations=tuple(mdr.evaluations(space.m, N) for N in Ns_t),
    )
