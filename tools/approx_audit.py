"""A pytest plugin that finds ``pytest.approx`` checks made vacuous by its default tolerance.

``pytest.approx(expected)`` without ``abs=`` also accepts any value within 1e-12 of
``expected``: for an expected value of 1e-150 that passes every value below 1e-12, whatever
``rel`` says (a mutation run found such a test: seed 28). Loaded into a test run, this
plugin logs each passing comparison without ``abs=`` whose expected value has an entry below
1e-10 in modulus (where 1e-12 exceeds 1% of it), with the test's id. Usage::

    PYTHONPATH=tools .venv/bin/python -m pytest -q -n 2 -p approx_audit
    cat approx_audit.log      # absent: no such comparison ran

The log is ``approx_audit.log`` in the working directory (``APPROX_AUDIT_LOG`` to change it).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import pytest

_APPROX = pytest.approx
SMALL = 1e-10
"""Expected values below this (modulus) are where the default absolute tolerance dominates."""


class _Audited:
    """``pytest.approx(expected, rel=rel)`` that logs a passing comparison of a small value."""

    __array_ufunc__ = None  # numpy defers to __eq__, as for pytest's own approx objects
    __array_priority__ = 100

    def __init__(self, expected: Any, rel: float | None, nan_ok: bool) -> None:
        self.expected = expected
        self.approx = _APPROX(expected, rel=rel, nan_ok=nan_ok)

    def _small(self) -> bool:
        try:
            return bool(np.any(np.abs(np.asarray(self.expected, dtype=complex)) < SMALL))
        except (TypeError, ValueError):  # mappings and other containers: not audited
            return False

    def __eq__(self, actual: object) -> bool:
        ok = self.approx == actual
        if ok and self._small():
            with open(os.environ.get("APPROX_AUDIT_LOG", "approx_audit.log"), "a") as log:
                log.write(f"{os.environ.get('PYTEST_CURRENT_TEST', '?')}: expected "
                          f"{self.expected!r:.80}, actual {actual!r:.80}\n")
        return ok

    def __ne__(self, actual: object) -> bool:
        return not self.__eq__(actual)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return repr(self.approx)


def approx(expected: Any, rel: float | None = None, abs: float | None = None,
           nan_ok: bool = False) -> Any:
    """``pytest.approx``, audited where no ``abs`` is given."""
    if abs is not None:
        return _APPROX(expected, rel=rel, abs=abs, nan_ok=nan_ok)
    return _Audited(expected, rel, nan_ok)


pytest.approx = approx
