"""Small validation helpers shared by the layers (one place for the error wording)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from tvaopt.errors import InputError


def as_finite_array(value: Any, field: str, *, where: str | None = None) -> np.ndarray:
    """Return ``value`` as a float array, raising :class:`InputError` on NaN, inf or non-numbers.

    Strings and booleans are not numbers here, even where numpy would convert them.
    """
    items = value if isinstance(value, list | tuple) else [value]
    if any(isinstance(v, str | bool | np.bool_) for v in items) or (
            isinstance(value, np.ndarray) and value.dtype.kind not in "iuf"):
        raise InputError(field, value, "a finite real number (or array of them)", where=where)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, value, "a finite real number (or array of them)",
                         where=where) from None
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)].ravel()[0]
        raise InputError(field, float(bad), "a finite real number (NaN and inf are not)",
                         where=where)
    return arr


def check_positive(value: Any, field: str, *, where: str | None = None) -> np.ndarray:
    """Finite and strictly positive."""
    arr = as_finite_array(value, field, where=where)
    if np.any(arr <= 0):
        raise InputError(field, float(arr[arr <= 0].ravel()[0]), "a value > 0", where=where)
    return arr


def check_nonnegative(value: Any, field: str, *, where: str | None = None) -> np.ndarray:
    """Finite and >= 0."""
    arr = as_finite_array(value, field, where=where)
    if np.any(arr < 0):
        raise InputError(field, float(arr[arr < 0].ravel()[0]), "a value >= 0", where=where)
    return arr


def check_choice(value: Any, field: str, allowed: Mapping[str, Any] | tuple[str, ...] | list[str],
                 *, where: str | None = None) -> str:
    """``value`` must be one of ``allowed`` (a mapping's keys or a sequence of names)."""
    names = list(allowed)
    if not isinstance(value, str) or value not in names:
        raise InputError(field, value, "one of " + ", ".join(map(str, names)), where=where)
    return value
