"""Small pymoo problems for the comparison tests (a counting ZDT1, a constrained plane)."""

from __future__ import annotations

import numpy as np
from pymoo.core.problem import Problem


class CountingZDT1(Problem):
    """ZDT1 that counts the designs it evaluates (an oracle for the budget)."""

    def __init__(self, n_var: int = 6) -> None:
        super().__init__(n_var=n_var, n_obj=2, xl=0.0, xu=1.0)
        self.count = 0

    def _evaluate(self, X, out, *args, **kwargs):
        self.count += len(X)
        f1 = X[:, 0]
        g = 1.0 + 9.0 * X[:, 1:].mean(axis=1)
        out["F"] = np.column_stack([f1, g * (1.0 - np.sqrt(f1 / g))])


class HalfPlane(Problem):
    """min (x1, x2) subject to x1 + x2 >= 0.5 on [0, 1]^2: the front is x1 + x2 = 0.5."""

    def __init__(self) -> None:
        super().__init__(n_var=2, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

    def _evaluate(self, X, out, *args, **kwargs):
        out["F"] = X.copy()
        out["G"] = 0.5 - X.sum(axis=1, keepdims=True)


class Unbounded(Problem):
    """A problem without bounds (the baselines need a box)."""

    def __init__(self) -> None:
        super().__init__(n_var=2, n_obj=2)

    def _evaluate(self, X, out, *args, **kwargs):
        out["F"] = X.copy()
