"""Validation of a SALib problem dict into an :class:`InputSpace`.

A problem dict, as in SALib::

    {"num_vars": 2, "names": ["k1", "Jp"], "bounds": [[12732.0, 1273.2], [0.2, 3.6]],
     "dists": ["norm", "unif"]}

``dists`` is optional (all ``unif``, as in SALib); the ``bounds`` rows are the distribution
parameters listed in :mod:`tvaopt.sensitivity.distributions`. Unknown keys are errors; SALib's
own bookkeeping keys ``outputs`` and ``sample_scaled`` are accepted and ignored, ``groups`` only
when ``None``.
"""

from __future__ import annotations

import copy
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tvaopt.errors import InputError, unknown_name
from tvaopt.sensitivity.distributions import DISTRIBUTIONS, MAX_NODES, Distribution

__all__ = ["InputSpace", "check_nodes", "parse_problem"]

_KEYS = ("num_vars", "names", "bounds", "dists", "groups", "outputs", "sample_scaled")


@dataclass(frozen=True)
class InputSpace:
    """Independent random inputs of a sensitivity problem (validated SALib problem dict).

    Attributes
    ----------
    names : tuple of str
        Input names, in column order.
    dists : tuple of Distribution
        The distribution of each input.
    problem : dict
        A private copy of the validated SALib problem dict (SALib's samplers mutate theirs).
    """

    names: tuple[str, ...]
    dists: tuple[Distribution, ...]
    problem: dict[str, Any]

    @property
    def m(self) -> int:
        """Number of inputs."""
        return len(self.names)

    def means(self) -> np.ndarray:
        """Means of the inputs, shape (m,)."""
        return np.array([d.mean() for d in self.dists])

    def gauss(self, N: int) -> tuple[np.ndarray, np.ndarray]:
        """Gauss nodes and weights of every input, each of shape (m, N)."""
        rules = [d.gauss(N) for d in self.dists]
        return np.array([r[0] for r in rules]), np.array([r[1] for r in rules])

    def cut_point(
        self, cut_point: ArrayLike | Mapping[str, float] | None, *, where: str
    ) -> np.ndarray:
        """The cut point :math:`\\mathbf{c}` (paper Eq. 7) as an array of shape (m,).

        ``None`` gives the means of the inputs; a mapping must name every input.
        """
        if cut_point is None:
            return self.means()
        if isinstance(cut_point, Mapping):
            extra = sorted(set(cut_point) - set(self.names))
            if extra:
                raise unknown_name("cut_point key", extra[0], self.names, where=where)
            missing = [n for n in self.names if n not in cut_point]
            if missing:
                raise InputError("cut_point", dict(cut_point), f"a value for {missing[0]!r}",
                                 where=where)
            cut_point = [cut_point[n] for n in self.names]
        try:
            c = np.asarray(cut_point, dtype=float)
        except (TypeError, ValueError):
            raise InputError("cut_point", cut_point, f"{self.m} numbers", where=where) from None
        if c.shape != (self.m,) or not np.all(np.isfinite(c)):
            raise InputError("cut_point", cut_point, f"{self.m} finite numbers", where=where)
        return c

    def salib_problem(self) -> dict[str, Any]:
        """A fresh copy of the problem dict to hand to SALib (which mutates it)."""
        return copy.deepcopy(self.problem)


def check_nodes(N: Any, *, where: str, field: str = "N") -> int:
    """Validate a number of Gauss nodes: an int with ``2 <= N <= MAX_NODES``."""
    if isinstance(N, bool) or not isinstance(N, numbers.Integral) or not 2 <= N <= MAX_NODES:
        raise InputError(field, N, f"an integer with 2 <= {field} <= {MAX_NODES}", where=where)
    return int(N)


def parse_problem(problem: Any, *, where: str) -> InputSpace:
    """Validate a SALib problem dict.

    Parameters
    ----------
    problem : Mapping
        ``num_vars``, ``names``, ``bounds`` and optional ``dists`` (default all ``"unif"``).
    where : str
        Context for error messages.

    Returns
    -------
    InputSpace

    Raises
    ------
    InputError
        Missing or unknown keys, ``num_vars`` not matching ``names``/``bounds``/``dists``,
        duplicate names, unknown distributions, wrong number of distribution parameters,
        ``sd <= 0``, ``lower >= upper``.
    """
    if not isinstance(problem, Mapping):
        raise InputError("problem", type(problem).__name__, "a SALib problem dict", where=where)
    extra = sorted(set(problem) - set(_KEYS))
    if extra:
        raise unknown_name("problem key", extra[0], _KEYS, where=where)
    for key in ("num_vars", "names", "bounds"):
        if key not in problem:
            raise InputError("problem", sorted(problem), f"a dict with key {key!r}", where=where)
    if problem.get("groups") is not None:
        raise InputError("problem['groups']", problem["groups"], "None (groups are not supported)",
                         where=where)

    m = problem["num_vars"]
    if isinstance(m, bool) or not isinstance(m, numbers.Integral) or m < 1:
        raise InputError("num_vars", m, "an integer >= 1", where=where)
    names = problem["names"]
    if isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise InputError("names", names, "a list of strings", where=where)
    names = tuple(names)
    if len(names) != m:
        raise InputError("names", list(names), f"num_vars = {m} names", where=where)
    if len(set(names)) != m:
        raise InputError("names", list(names), "unique names", where=where)
    bounds = problem["bounds"]
    if isinstance(bounds, str | bytes) or len(bounds) != m:
        raise InputError("bounds", bounds, f"num_vars = {m} rows", where=where)
    dists = problem.get("dists")
    if dists is None:
        dists = ["unif"] * m
    if isinstance(dists, str) or len(dists) != m:
        raise InputError("dists", dists, f"num_vars = {m} distribution names", where=where)

    parsed = []
    for name, dist, row in zip(names, dists, bounds, strict=True):
        if not isinstance(dist, str) or dist not in DISTRIBUTIONS:
            raise unknown_name(f"dists[{name!r}]", dist, DISTRIBUTIONS, where=where)
        if isinstance(row, str | bytes) or not hasattr(row, "__len__"):
            raise InputError(f"bounds[{name!r}]", row, "a list of numbers", where=where)
        parsed.append(DISTRIBUTIONS[dist].from_params(row, field=f"bounds[{name!r}]", where=where))

    clean = {
        "num_vars": int(m),
        "names": list(names),
        "bounds": [[float(v) for v in row] for row in bounds],
        "dists": [str(d) for d in dists],
    }
    return InputSpace(names=names, dists=tuple(parsed), problem=clean)
