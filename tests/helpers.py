"""Shared test data: the paper's bounds and designs (Tables 1-4, Eqs. 40-43)."""

from __future__ import annotations

import numpy as np
import pytest

# the paper's numbers live in the package (tvaopt.paper, checked against the paper's text by
# tests/test_paper_data.py); the tests read them from there
from tvaopt import paper
from tvaopt.paper import NOMINAL_DMF as NOMINAL  # noqa: F401
from tvaopt.paper import TABLE2  # noqa: F401


def bounds_of(table: dict[str, dict[str, float]]) -> dict[str, tuple[float, float]]:
    """``{name: (lower, upper)}`` of a settings table of :mod:`tvaopt.paper`."""
    return {k: (lo, table["upper"][k]) for k, lo in table["lower"].items()}


COMPILED_KERNELS = pytest.mark.xdist_group("compiled-kernels")
"""Mark of the tests that run the compiled solver's batch or time-series kernel
(:func:`tvaopt.solvers.compiled.kernels`). A fresh process compiles them in about 40 s (or
loads them from numba's cache in about 1 s); with ``--dist loadgroup`` (pyproject's addopts)
these tests share one xdist worker, so the suite's other worker never compiles them. An
unmarked test that runs them is still right, only slower in a cold run."""

TABLE1_BOUNDS = bounds_of(paper.TABLE1)
TABLE3_BOUNDS = bounds_of(paper.TABLE3)


def random_designs(bounds: dict[str, tuple[float, float]], n: int, seed: int
                   ) -> dict[str, np.ndarray]:
    """``n`` designs uniform in ``bounds``."""
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(lo, hi, n) for k, (lo, hi) in bounds.items()}


def tvaopt_modules() -> list:
    """Every module of the tvaopt package, imported (for tests of rules that hold for all)."""
    import importlib
    import pkgutil

    import tvaopt
    return [tvaopt] + [importlib.import_module(m.name)
                       for m in pkgutil.walk_packages(tvaopt.__path__, "tvaopt.")]


def count_measure_rows(problem, monkeypatch) -> list[int]:
    """Record the batch size of every ``problem.measure`` call (one-batch assertions)."""
    rows: list[int] = []
    measure = problem.measure

    def counting(X, measures):
        rows.append(len(X))
        return measure(X, measures)

    monkeypatch.setattr(problem, "measure", counting)
    return rows


def chain(n: int, road: bool = False) -> dict:
    """A chain of ``n`` inertias ending at the drive (or at a road load), as a network table."""
    names = [f"j{i}" for i in range(n)]
    table = {"name": f"chain{n}", "engine": "j0",
             "inertias": [{"name": m, "J": f"J{i}"} for i, m in enumerate(names)],
             "couplings": [{"name": f"T{i}", "between": [names[i], names[i + 1]],
                            "k": f"k{i}", "c": f"c{i}"} for i in range(n - 1)]}
    if road:
        table["road_load"] = {"on": names[-1], "c": "c_road"}
    else:
        table["couplings"].append({"name": "Tg", "between": [names[-1], "drive"],
                                   "k": "kv", "c": "cv"})
        table["defaults"] = {"kv": 1e5, "cv": 0.1}
    return table


def chain_designs(n: int, B: int, seed: int, c_max: float = 50.0) -> dict[str, np.ndarray]:
    """``B`` random designs of :func:`chain` (inertias, stiffnesses, damping up to ``c_max``)."""
    rng = np.random.default_rng(seed)
    d = {f"J{i}": rng.uniform(0.05, 2.0, B) for i in range(n)}
    d |= {f"k{i}": rng.uniform(5e3, 5e4, B) for i in range(n - 1)}
    d |= {f"c{i}": rng.uniform(0.0, c_max, B) for i in range(n - 1)}
    return d


def one_line(exc: pytest.ExceptionInfo, *parts: str) -> str:
    """The error message is one line, in the InputError format (``allowed:``), and holds
    every one of ``parts``; returns it."""
    msg = str(exc.value)
    assert "\n" not in msg and "allowed:" in msg, msg
    for p in parts:
        assert p in msg, (p, msg)
    return msg
