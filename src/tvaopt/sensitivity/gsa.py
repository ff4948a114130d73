"""Global sensitivity analysis of a tvaopt optimisation problem around a design (problem GSA,
paper Eqs. 11-13; Section 4.1: normal inputs, coefficient of variation 0.1, MDR with N = 10).

The problem is any object with (the problems layer's batch interface):

- ``var_names: list[str]``, ``xl``, ``xu`` (arrays, the optimisation bounds),
- ``measure(X, measures) -> (n, len(measures))``: evaluates a batch of physically valid designs
  (it ignores the optimisation bounds),
- ``named_designs: dict[str, dict[str, float]]`` (e.g. ``"nominal"``).

and optionally ``model`` (a :class:`~tvaopt.model.Drivetrain`, as on
:class:`~tvaopt.problems.AbsorberProblem`), whose inertia parameters must be strictly positive.

A whole analysis is one ``measure`` call (wrap the problem in
:class:`~tvaopt.sensitivity.batched.BatchedProblem` to split or parallelise it). Normal
Gauss-Hermite nodes may lie outside the optimisation bounds (at N = 10 the outer nodes are
4.86 sd from the mean), which is intended; a point outside an input's physical range (default:
stiffnesses and dampings >= 0, the model's inertias > 0) is an :class:`InputError` naming the
input, raised before anything is evaluated.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike

from tvaopt.errors import InputError, unknown_name
from tvaopt.sensitivity import mdr, sobol
from tvaopt.sensitivity.convergence import DEFAULT_NS, ConvergenceStudy, convergence_study
from tvaopt.sensitivity.outputs import as_output_matrix
from tvaopt.sensitivity.problem import check_nodes, parse_problem

__all__ = [
    "DISTS",
    "METHODS",
    "MeasurableProblem",
    "compare_on_problem",
    "convergence_on_problem",
    "positive_inputs",
    "run_gsa",
    "salib_problem_about",
]

DistName = Literal["norm", "unif", "truncnorm"]
#: Input distributions about a design.
DISTS: tuple[str, ...] = ("norm", "unif", "truncnorm")
Method = Literal["mdr", "sobol"]
#: Sensitivity methods of :func:`run_gsa`.
METHODS: tuple[str, ...] = ("mdr", "sobol")


class MeasurableProblem(Protocol):
    """What the GSA needs of an optimisation problem."""

    var_names: list[str]
    xl: np.ndarray
    xu: np.ndarray
    named_designs: dict[str, dict[str, float]]

    def measure(self, X: np.ndarray, measures: Sequence[str]) -> np.ndarray:
        """Measures of a batch of designs X (n, n_var), shape (n, len(measures))."""
        ...


def _design_vector(problem: MeasurableProblem, design: Any, *, where: str) -> np.ndarray:
    names = list(problem.var_names)
    if isinstance(design, str):
        if design not in problem.named_designs:
            raise unknown_name("design", design, problem.named_designs, where=where)
        design = problem.named_designs[design]
    if isinstance(design, Mapping):
        extra = sorted(set(design) - set(names))
        if extra:
            raise unknown_name("design key", extra[0], names, where=where)
        missing = [n for n in names if n not in design]
        if missing:
            raise InputError("design", dict(design), f"a value for {missing[0]!r}", where=where)
        design = [design[n] for n in names]
    try:
        d = np.asarray(design, dtype=float)
    except (TypeError, ValueError):
        raise InputError("design", design, f"{len(names)} numbers", where=where) from None
    if d.shape != (len(names),) or not np.all(np.isfinite(d)):
        raise InputError("design", design, f"{len(names)} finite numbers ({', '.join(names)})",
                         where=where)
    return d


def _per_input(values: Mapping[str, float] | None, names: Sequence[str], default: float, *,
               field: str, where: str) -> np.ndarray:
    out = np.full(len(names), float(default))
    if values is None:
        return out
    if not isinstance(values, Mapping):
        raise InputError(field, values, "a mapping input name -> number", where=where)
    for key, v in values.items():
        if key not in names:
            raise unknown_name(f"{field} key", key, names, where=where)
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or math.isnan(v):
            raise InputError(f"{field}[{key!r}]", v, "a number", where=where)
        out[names.index(key)] = float(v)
    return out


def salib_problem_about(
    problem: MeasurableProblem,
    design: str | Mapping[str, float] | ArrayLike,
    cov: float = 0.1,
    dist: DistName = "norm",
    *,
    sd: Mapping[str, float] | None = None,
    lower_limits: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """SALib problem dict of the design parameters varying about ``design``.

    Parameters
    ----------
    problem : MeasurableProblem
        Supplies ``var_names``, ``xl``, ``xu``, ``named_designs``.
    design : str, mapping name -> value, or array (n_var,)
        The design [SI units of each parameter]; a name looks up ``problem.named_designs``.
    cov : float, default 0.1
        Coefficient of variation of ``norm``/``truncnorm`` inputs: ``sd = cov |design|``
        (the paper's Section 4.1 setting).
    dist : {"norm", "unif", "truncnorm"}
        ``"norm"``: ``N(design, sd)``; ``"unif"``: uniform on the optimisation bounds
        ``[xl, xu]``; ``"truncnorm"``: ``N(design, sd)`` truncated to
        ``[lower limit, +inf)`` (the physical limits).
    sd : mapping name -> float, optional
        Absolute standard deviations [units of the input] overriding ``cov |design|``; needed
        for a parameter whose design value is 0.
    lower_limits : mapping name -> float, optional
        Physical lower limits [units of the input] (default 0 for every parameter; the
        inertias of ``problem.model`` must moreover be > 0, see :func:`positive_inputs`).

    Returns
    -------
    dict
        ``num_vars``, ``names``, ``bounds``, ``dists``.

    Raises
    ------
    InputError
        Bad design or options; a zero standard deviation (zero design value with
        ``cov``-based sd), naming the input.
    """
    where = "salib_problem_about"
    if dist not in DISTS:
        raise unknown_name("dist", dist, DISTS, where=where)
    names = list(problem.var_names)
    d = _design_vector(problem, design, where=where)
    if dist == "unif":
        if sd is not None:
            raise InputError("sd", dict(sd), "None for dist='unif' (the bounds are xl, xu)",
                             where=where)
        xl, xu = np.asarray(problem.xl, dtype=float), np.asarray(problem.xu, dtype=float)
        bounds = [[float(lo), float(hi)] for lo, hi in zip(xl, xu, strict=True)]
    else:
        if isinstance(cov, bool) or not isinstance(cov, numbers.Real) or not 0 < cov < math.inf:
            raise InputError("cov", cov, "a finite number > 0", where=where)
        sds = _per_input(sd, names, math.nan, field="sd", where=where)
        sds = np.where(np.isnan(sds), cov * np.abs(d), sds)
        for name, mean, s in zip(names, d, sds, strict=True):
            if not s > 0:
                raise InputError(
                    f"sd[{name!r}]", float(s),
                    f"> 0; the design value of {name!r} is {mean:g}, so cov * |mean| = 0: give "
                    f"an absolute sd={{{name!r}: ...}} or use dist='unif'", where=where)
        if dist == "norm":
            bounds = [[float(mean), float(s)] for mean, s in zip(d, sds, strict=True)]
        else:
            lower = _per_input(lower_limits, names, 0.0, field="lower_limits", where=where)
            bounds = [[float(lo), math.inf, float(mean), float(s)]
                      for lo, mean, s in zip(lower, d, sds, strict=True)]
    salib = {"num_vars": len(names), "names": names, "bounds": bounds, "dists": [dist] * len(names)}
    parse_problem(salib, where=where)  # e.g. xl >= xu is reported here
    return salib


def positive_inputs(problem: MeasurableProblem) -> np.ndarray:
    """Which design parameters must be strictly positive: the inertias of ``problem.model``.

    Returns a bool array over ``problem.var_names``; all False if the problem has no ``model``.
    """
    model = getattr(problem, "model", None)
    inertia_params = {i.J for i in getattr(model, "inertias", ())}
    return np.array([n in inertia_params for n in problem.var_names], dtype=bool)


def _checked_measure(problem: MeasurableProblem, X: np.ndarray, measures: Sequence[str],
                     lower: np.ndarray, *, where: str) -> np.ndarray:
    """One ``problem.measure`` call, after checking every point against the physical limits
    (``>= lower``; ``> 0`` as well for the inertias, see :func:`positive_inputs`)."""
    names = list(problem.var_names)
    positive = positive_inputs(problem)
    for i, name in enumerate(names):
        low = X[:, i].min()
        if low < lower[i] or (positive[i] and not low > 0):
            limit = (f"> 0 ({name!r} is an inertia)" if positive[i] and lower[i] <= 0
                     else f">= the physical lower limit {lower[i]:g} of {name!r}")
            raise InputError(
                f"{name} sample point", float(low),
                f"{limit}: the input's spread reaches non-physical values; reduce cov/sd or "
                "use dist='truncnorm' or 'unif'",
                where=where)
    Y = problem.measure(X, list(measures))
    return as_output_matrix(Y, X.shape[0], where=f"{where}: problem.measure")[0]


def _check_measures(measures: Sequence[str], *, where: str) -> list[str]:
    if isinstance(measures, str) or not measures or not all(isinstance(m, str) for m in measures):
        raise InputError("measures", measures, "a non-empty list of measure names", where=where)
    return list(measures)


def _about(
    problem: MeasurableProblem,
    design: str | Mapping[str, float] | ArrayLike,
    measures: Sequence[str],
    cov: float,
    dist: DistName,
    sd: Mapping[str, float] | None,
    lower_limits: Mapping[str, float] | None,
    *,
    where: str,
) -> tuple[list[str], dict[str, Any], np.ndarray, Callable[[np.ndarray], np.ndarray]]:
    """The checked measures, the SALib problem about ``design``, the design vector and the
    model X (n, m) -> Y (n, len(measures)), which checks each point's physical range first."""
    measures = _check_measures(measures, where=where)
    salib = salib_problem_about(problem, design, cov, dist, sd=sd, lower_limits=lower_limits)
    d = _design_vector(problem, design, where=where)
    lower = _per_input(lower_limits, salib["names"], 0.0, field="lower_limits", where=where)

    def func(X: np.ndarray) -> np.ndarray:
        return _checked_measure(problem, X, measures, lower, where=where)

    return measures, salib, d, func


def run_gsa(
    problem: MeasurableProblem,
    design: str | Mapping[str, float] | ArrayLike,
    measures: Sequence[str],
    method: Method = "mdr",
    N: int = 10,
    cov: float = 0.1,
    dist: DistName = "norm",
    sobol_N: int = 2**12,
    seed: sobol.SeedLike = None,
    *,
    sd: Mapping[str, float] | None = None,
    lower_limits: Mapping[str, float] | None = None,
    cut_point: Literal["design", "mean"] = "design",
    num_resamples: int = 100,
) -> dict[str, Any]:
    """Sensitivity indices of ``measures`` to the design parameters about ``design``.

    Parameters
    ----------
    problem : MeasurableProblem
    design : str, mapping or array
        See :func:`salib_problem_about`.
    measures : sequence of str
        Measure names understood by ``problem.measure`` (the functionals, Eq. 11).
    method : {"mdr", "sobol"}
        MDR (Eqs. 8-10; :math:`m N + 1` evaluations) or SALib Sobol'
        (:math:`N_{sobol} (m + 2)` evaluations).
    N : int, default 10
        Gauss nodes per input (MDR).
    cov, dist, sd, lower_limits
        See :func:`salib_problem_about`.
    sobol_N : int, default 4096
        Sobol' base sample (a power of 2).
    seed : int, Generator or None
        Sobol' seed (0 is a seed); unused by MDR.
    cut_point : {"design", "mean"}
        MDR cut point: the design itself, or the inputs' means (equal for ``"norm"``).
    num_resamples : int, default 100
        Sobol' bootstrap resamples.

    Returns
    -------
    MDRResult or SobolResult
        With ``output_names = measures`` and, added, ``method``, ``problem`` (the SALib dict)
        and ``design`` (name -> value).
    """
    where = "run_gsa"
    if method not in METHODS:
        raise unknown_name("method", method, METHODS, where=where)
    if cut_point not in ("design", "mean"):
        raise unknown_name("cut_point", cut_point, ("design", "mean"), where=where)
    measures, salib, d, func = _about(problem, design, measures, cov, dist, sd, lower_limits,
                                      where=where)
    space = parse_problem(salib, where=where)
    if method == "mdr":
        N = check_nodes(N, where=where)
        c = d if cut_point == "design" else space.means()
        X = mdr.sample(salib, N, cut_point=c)
        Y = func(X)
        result: dict[str, Any] = mdr.analyze(salib, X, Y, N, cut_point=c,
                                             output_names=measures)
    else:
        X = sobol.sample(salib, sobol_N, seed=seed)
        Y = func(X)
        result = sobol.analyze(salib, Y, seed=seed, num_resamples=num_resamples,
                               output_names=measures)
    result.update(method=method, problem=salib,
                  design=dict(zip(salib["names"], d.tolist(), strict=True)))
    return result


def compare_on_problem(
    problem: MeasurableProblem,
    design: str | Mapping[str, float] | ArrayLike,
    measures: Sequence[str],
    N_mdr: int = 10,
    N_sobol: int = 2**12,
    cov: float = 0.1,
    dist: DistName = "norm",
    seed: sobol.SeedLike = None,
    *,
    sd: Mapping[str, float] | None = None,
    lower_limits: Mapping[str, float] | None = None,
    num_resamples: int = 100,
) -> sobol.Comparison:
    """MDR and Sobol' indices of ``measures`` about ``design``, side by side.

    Both designs are evaluated in one ``problem.measure`` call (see
    :func:`tvaopt.sensitivity.sobol.compare`); the MDR cut point is the design.
    Parameters as in :func:`run_gsa`.
    """
    where = "compare_on_problem"
    measures, salib, d, func = _about(problem, design, measures, cov, dist, sd, lower_limits,
                                      where=where)
    return sobol.compare(salib, func, N_mdr, N_sobol, seed=seed, cut_point=d,
                         output_names=measures, num_resamples=num_resamples)


def convergence_on_problem(
    problem: MeasurableProblem,
    design: str | Mapping[str, float] | ArrayLike,
    measures: Sequence[str],
    Ns: Sequence[int] = DEFAULT_NS,
    cov: float = 0.1,
    dist: DistName = "norm",
    *,
    sd: Mapping[str, float] | None = None,
    lower_limits: Mapping[str, float] | None = None,
) -> ConvergenceStudy:
    """MDR total indices of ``measures`` about ``design`` against the number of Gauss nodes.

    The paper's convergence study (Section 3, which settled on N = 10), on one
    ``problem.measure`` call for all the ``Ns``; the cut point is the design. Parameters as
    in :func:`run_gsa`; see :func:`tvaopt.sensitivity.convergence.convergence_study`.
    """
    where = "convergence_on_problem"
    measures, salib, d, func = _about(problem, design, measures, cov, dist, sd, lower_limits,
                                      where=where)
    return convergence_study(salib, func, Ns, cut_point=d, output_names=measures)
