"""Model outputs of a sensitivity analysis: validation of ``Y`` and batched evaluation.

Every method evaluates its whole design in one call ``func(X)`` (habit: vectorise the hot
path), with ``X`` of shape (n, m) and the result of shape (n,) (one output) or (n, k).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tvaopt.errors import InputError

__all__ = ["Func", "as_input_matrix", "as_output_matrix", "evaluate", "output_names"]

#: A vectorised model: X (n, m) -> Y (n,) or (n, k).
Func = Callable[[np.ndarray], ArrayLike]


def as_input_matrix(X: ArrayLike, m: int, *, where: str) -> np.ndarray:
    """``X`` as a float array of shape (n, m), finite."""
    try:
        Xa = np.asarray(X, dtype=float)
    except (TypeError, ValueError):
        raise InputError("X", type(X).__name__, f"an array of shape (n, {m})",
                         where=where) from None
    if Xa.ndim != 2 or Xa.shape[1] != m:
        raise InputError("X.shape", Xa.shape, f"(n, {m})", where=where)
    if not np.all(np.isfinite(Xa)):
        raise InputError("X", "non-finite values", "finite numbers", where=where)
    return Xa


def as_output_matrix(Y: ArrayLike, n: int, *, where: str) -> tuple[np.ndarray, bool]:
    """``Y`` as a float array of shape (n, k).

    Returns
    -------
    Y2 : ndarray, shape (n, k)
    one_d : bool
        Whether ``Y`` was one-dimensional (results are then returned without the output axis).

    Raises
    ------
    InputError
        ``Y`` not of shape (n,) or (n, k), or with a non-finite value (named by row and column).
    """
    try:
        Ya = np.asarray(Y, dtype=float)
    except (TypeError, ValueError):
        raise InputError("Y", type(Y).__name__, f"an array of shape ({n},) or ({n}, k)",
                         where=where) from None
    one_d = Ya.ndim == 1
    if one_d:
        Ya = Ya[:, None]
    if Ya.ndim != 2 or Ya.shape[0] != n or Ya.shape[1] < 1:
        raise InputError("Y.shape", np.shape(Y), f"({n},) or ({n}, k) to match X's {n} rows",
                         where=where)
    bad = np.argwhere(~np.isfinite(Ya))
    if bad.size:
        row, col = (int(v) for v in bad[0])
        raise InputError(f"Y[{row}, {col}]", float(Ya[row, col]), "finite model outputs",
                         where=where)
    return Ya, one_d


def output_names(names: Sequence[str] | None, k: int, *, where: str) -> tuple[str, ...]:
    """Output names: given (k unique strings) or ``Y0, Y1, ...``."""
    if names is None:
        return tuple(f"Y{j}" for j in range(k))
    if isinstance(names, str) or len(names) != k or not all(isinstance(n, str) for n in names):
        raise InputError("output_names", names, f"{k} strings, one per output column",
                         where=where)
    if len(set(names)) != k:
        raise InputError("output_names", list(names), "unique names", where=where)
    return tuple(names)


def evaluate(func: Func, X: np.ndarray, *, where: str) -> tuple[np.ndarray, bool]:
    """Evaluate ``func`` on the whole batch ``X`` in one call, validating its output."""
    if not callable(func):
        raise InputError("func", type(func).__name__, "a callable X (n, m) -> Y", where=where)
    Y: Any = func(X)
    return as_output_matrix(Y, X.shape[0], where=f"{where}: output of func")
