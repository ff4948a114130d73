"""Fill numba's disk cache before the fast suite's workers start (see ``conftest.py``).

Each pytest-xdist worker compiles the numba kernels it calls first and writes them to
numba's on-disk cache; on a cold cache (a fresh clone, or after an edit of a kernel's source)
both workers compile the same kernels at the same time, one of them in vain. Run as
``python tests/warm_numba.py PART`` in two processes at once, this compiles each kernel once:
the exact solver's (``exact``: the moments, extrema and eigenvalue kernels) and the compiled
solver's (``compiled``: the batch and time-series integrators, each kernel kind) through the
public entry points, so the compiled signatures are the ones the tests call; the ``exact``
part also runs AGE-MOEA-II for three generations, whose numba helpers pymoo compiles
(``tvaopt.compare.algorithms.cache_numba_functions`` caches them). The two parts take about
the same time (each about 40 s of compiling on this machine). On a warm cache each part only
loads; ``conftest.py`` skips the warm-up when it has already filled the cache for these
sources.
"""

from __future__ import annotations

import sys

import numpy as np

PARTS = ("exact", "compiled")


def _problems(names: tuple[str, ...], **overrides):
    from tvaopt.errors import InputError
    from tvaopt.problems import load_problem
    for name in names:
        try:
            yield load_problem(name, **overrides)
        except InputError:  # a prescribed-speed problem whose file gives no speed
            yield load_problem(name, speed=1200.0, **overrides)


def _design(problem, n: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """``n`` designs in the problem's box, as pymoo's rows and as model parameters."""
    X = problem.xl + np.random.default_rng(0).random((n, problem.n_var)) * (
        problem.xu - problem.xl)
    params = {**problem.spec.parameters, **dict(zip(problem.var_names, X.T, strict=True))}
    return X, params


def exact() -> None:
    from tvaopt import evaluate
    for p in _problems(("dmf", "dmf_tmd", "dmf_range", "dmf_cpva", "truck_driveline")):
        X, params = _design(p, 4)
        p.evaluate(X)
        evaluate(p.model, params, [800.0, 1200.0], ["std_Tg", "ptp_Tg"], p.spec.scenario)
    agemoea2()


def agemoea2() -> None:
    from pymoo.optimize import minimize
    from pymoo.problems import get_problem

    from tvaopt.compare.algorithms import make_algorithm
    minimize(get_problem("zdt1", n_var=4), make_algorithm("agemoea2", 2), ("n_gen", 3),
             seed=1)


def compiled() -> None:
    from tvaopt import simulate
    for p in _problems(("dmf_arc_spring", "dmf_two_stage", "dmf_cpva"), solver="compiled"):
        X, params = _design(p, 2)
        p.evaluate(X)
        simulate(p.model, {k: np.atleast_1d(v)[0] for k, v in params.items()}, 1200.0,
                 p.spec.scenario, solver="compiled")


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in PARTS:
        sys.exit(f"usage: python {sys.argv[0]} {{{','.join(PARTS)}}}")
    {"exact": exact, "compiled": compiled}[sys.argv[1]]()
