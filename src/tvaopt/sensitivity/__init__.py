"""Global sensitivity analysis: MDR (paper Section 3, Eqs. 7-10) and SALib's Sobol' indices.

One module per method, in SALib's shape (``sample(problem, N, ...)``,
``analyze(problem, X, Y, ...)``, result keys ``S1``, ``ST``, ``S1_conf``, ``ST_conf``), on
SALib problem dicts:

- :mod:`~tvaopt.sensitivity.mdr`: multiplicative dimensional reduction (Zhang & Pandey 2014),
- :mod:`~tvaopt.sensitivity.sobol`: SALib Sobol' with explicit seeds, and :func:`compare`,
- :mod:`~tvaopt.sensitivity.convergence`: MDR indices against the number of Gauss nodes,
- :mod:`~tvaopt.sensitivity.gsa`: problem GSA (Eqs. 11-13) of a tvaopt optimisation problem,
- :mod:`~tvaopt.sensitivity.functionals`: the paper's functional sets (Eqs. 26-27, 35-36, 44),
- :mod:`~tvaopt.sensitivity.batched`: a problem whose ``measure`` runs in (parallel) chunks,
- :mod:`~tvaopt.sensitivity.plots`: bar charts like Figs. 4-6 and convergence plots.
"""

from __future__ import annotations

from tvaopt.sensitivity import mdr, sobol
from tvaopt.sensitivity.batched import BatchedProblem
from tvaopt.sensitivity.convergence import DEFAULT_NS, ConvergenceStudy, convergence_study
from tvaopt.sensitivity.functionals import DMF_FUNCTIONALS, RANGE_FUNCTIONALS, TMD_FUNCTIONALS
from tvaopt.sensitivity.gsa import (
    compare_on_problem,
    convergence_on_problem,
    positive_inputs,
    run_gsa,
    salib_problem_about,
)
from tvaopt.sensitivity.mdr import MDRResult, MDRUndefinedError
from tvaopt.sensitivity.sobol import Comparison, SobolResult, compare

__all__ = [
    "DEFAULT_NS",
    "DMF_FUNCTIONALS",
    "RANGE_FUNCTIONALS",
    "TMD_FUNCTIONALS",
    "BatchedProblem",
    "Comparison",
    "ConvergenceStudy",
    "MDRResult",
    "MDRUndefinedError",
    "SobolResult",
    "compare",
    "compare_on_problem",
    "convergence_on_problem",
    "convergence_study",
    "mdr",
    "positive_inputs",
    "run_gsa",
    "salib_problem_about",
    "sobol",
]
