"""Argument checks shared by the comparison modules (one place for the error wording)."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from tvaopt.errors import InputError


def check_int(value: Any, field: str, *, minimum: int, where: str) -> int:
    """Return ``value`` as an ``int`` >= ``minimum``; bools and non-integers are rejected."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise InputError(field, value, f"an integer >= {minimum}", where=where)
    return int(value)


def check_seed(seed: Any, *, where: str) -> int:
    """A run seed: an integer >= 0 (0 is a seed; ``None`` is not, runs must be reproducible)."""
    return check_int(seed, "seed", minimum=0, where=where)


def check_rng(seed: Any, *, where: str) -> np.random.Generator:
    """Normalise ``int | numpy.random.Generator`` once to a Generator (``None`` is rejected)."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(check_seed(seed, where=where))


def check_fraction(value: Any, field: str, *, where: str, open_low: bool = True) -> float:
    """A real number in ``(0, 1]`` (or ``[0, 1]`` with ``open_low=False``)."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and np.isfinite(value)
    ok = ok and (0.0 < value <= 1.0 if open_low else 0.0 <= value <= 1.0)
    if not ok:
        interval = "(0, 1]" if open_low else "[0, 1]"
        raise InputError(field, value, f"a real number in {interval}", where=where)
    return float(value)


def check_bounds(problem: Any, *, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Finite box bounds ``(xl, xu)`` of a pymoo problem, each of shape ``(n_var,)``."""
    xl, xu = problem.xl, problem.xu
    if xl is None or xu is None:
        raise InputError("problem bounds", (xl, xu), "finite xl and xu for every variable",
                         where=where)
    xl = np.broadcast_to(np.asarray(xl, dtype=float), (problem.n_var,))
    xu = np.broadcast_to(np.asarray(xu, dtype=float), (problem.n_var,))
    if not (np.all(np.isfinite(xl)) and np.all(np.isfinite(xu)) and np.all(xu > xl)):
        raise InputError("problem bounds", (xl.tolist(), xu.tolist()),
                         "finite xl < xu for every variable", where=where)
    return xl, xu
