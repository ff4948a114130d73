"""Exception types of tvaopt.

Every error caused by bad input (a value, a name, a file) is an :class:`InputError`, whose
message names the field, the value and what is allowed; the CLI turns it into one line and
exit code 2. Numerical failures (an integrator that gives up, a defective eigenbasis) are a
:class:`SimulationError`, carrying the solver's own message.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

FAILED_OBJECTIVE = 1e30
"""Objective value of a design whose simulation failed (worse than any real design); the
problems set it, and Pareto files never keep a row holding it."""


class TvaoptError(Exception):
    """Base class of all tvaopt errors."""


class InputError(TvaoptError, ValueError):
    """Bad input: the message names the field, the value and what is allowed."""

    def __init__(self, field: str, value: Any, allowed: str, *, where: str | None = None):
        self.field = field
        self.value = value
        self.allowed = allowed
        self.where = where
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}{field} = {value!r} is invalid; allowed: {allowed}")

    def __reduce__(self) -> tuple[Any, ...]:
        # picklable (a worker process raises it, the run reports it): rebuilt from its fields
        return (_input_error, (self.field, self.value, self.allowed, self.where))


def _input_error(field: str, value: Any, allowed: str, where: str | None) -> InputError:
    return InputError(field, value, allowed, where=where)


class SimulationError(TvaoptError, RuntimeError):
    """A simulation failed numerically (the message carries the solver's own message)."""


def unknown_name(field: str, value: Any, allowed: Iterable[str], *,
                 where: str | None = None) -> InputError:
    """Build the :class:`InputError` for a name that is not among ``allowed``."""
    return InputError(field, value, "one of " + ", ".join(sorted(map(str, allowed))), where=where)


def pop_options(options: dict[str, Any], known: Iterable[str], *, where: str) -> None:
    """Raise on any key of ``options`` that is not in ``known`` (unknown options are errors)."""
    known = set(known)
    extra = sorted(set(options) - known)
    if extra:
        raise InputError(
            "option", extra[0], "one of " + ", ".join(sorted(known)), where=where
        )
