"""Sobol' indices by SALib (Saltelli sampling, Jansen/Saltelli estimators), and a comparison
with MDR (paper Eqs. 8-10) on the same problem dict and function.

SALib's own seed handling is not inherited: its Sobol analysis bootstraps with
``np.random.randint`` (the global generator) whenever ``seed`` is falsy (``if seed:``), so
``seed=0`` would silently be no seed. Here a seed (``int``, ``0`` included, a
``numpy.random.Generator`` or ``None``) is normalised once with ``np.random.default_rng`` and two
integers >= 1 are drawn from it: the first scrambles SALib's Sobol' sequence, the second seeds
the bootstrap of the confidence intervals. The same int seed therefore gives identical samples
and intervals, in :func:`run` or in :func:`sample` + :func:`analyze` called separately.

Non-uniform inputs (``norm``, ``truncnorm``, ``lognorm``) go through SALib's ``dists`` key: the
uniform Sobol' points are mapped by the inverse CDFs, with the same parametrisation as MDR.
Only first-order and total indices are computed (``calc_second_order=False``), so a Sobol'
analysis costs :math:`N (m + 2)` model evaluations.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike
from SALib.analyze import sobol as salib_analyze
from SALib.sample import sobol as salib_sample

from tvaopt.errors import InputError
from tvaopt.sensitivity import mdr
from tvaopt.sensitivity.convergence import _aligned, _csv_text
from tvaopt.sensitivity.outputs import Func, as_output_matrix, evaluate
from tvaopt.sensitivity.outputs import output_names as resolve_output_names
from tvaopt.sensitivity.problem import InputSpace, check_nodes, parse_problem

__all__ = [
    "Comparison",
    "SeedLike",
    "SobolResult",
    "analyze",
    "compare",
    "evaluations",
    "run",
    "sample",
]

SeedLike = int | np.integer | np.random.Generator | None

#: A column whose range is at most this times its largest magnitude is constant (zero variance):
#: its indices are reported as 0 and flagged, as for MDR (SALib would divide 0 by 0).
CONSTANT_RTOL = mdr.CONSTANT_RTOL


class SobolResult(dict[str, Any]):
    """Sobol' indices, keyed as SALib's: ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` (shape (m,) for
    one output, else (m, k)), ``names``, ``output_names``, ``constant``, ``evaluations``, ``N``,
    ``seeds`` (the sampler's and the bootstrap's)."""

    def to_df(self) -> Any:
        """A pandas DataFrame (index: input names), or a list of them, one per output."""
        import pandas as pd  # SALib's dependency; only needed here

        cols = ("S1", "S1_conf", "ST", "ST_conf")
        if np.ndim(self["S1"]) == 1:
            return pd.DataFrame({c: self[c] for c in cols}, index=list(self["names"]))
        return [
            pd.DataFrame({c: self[c][:, j] for c in cols}, index=list(self["names"]))
            for j in range(len(self["output_names"]))
        ]


def _rng(seed: SeedLike, *, where: str) -> np.random.Generator:
    if seed is None or isinstance(seed, np.random.Generator):
        return np.random.default_rng(seed)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InputError("seed", seed, "None, an integer >= 0 or a numpy.random.Generator",
                         where=where)
    return np.random.default_rng(int(seed))


def _salib_seeds(seed: SeedLike, *, where: str) -> tuple[int, int]:
    """(sampler seed, bootstrap seed), both >= 1 so that SALib's ``if seed:`` always holds."""
    s = _rng(seed, where=where).integers(1, 2**62, size=2)
    return int(s[0]), int(s[1])


def _check_base(N: Any, *, where: str, field: str = "N") -> int:
    if (isinstance(N, bool) or not isinstance(N, numbers.Integral) or N < 2
            or N & (N - 1)):
        raise InputError(field, N, "a power of 2, >= 2 (Sobol' balance properties)",
                         where=where)
    return int(N)


def evaluations(m: int, N: int) -> int:
    """Model evaluations of a Sobol' analysis without second order: :math:`N (m + 2)`."""
    return N * (m + 2)


def _sample(space: InputSpace, N: int, sample_seed: int) -> np.ndarray:
    return salib_sample.sample(space.salib_problem(), N, calc_second_order=False,
                               seed=sample_seed)


def sample(problem: Mapping[str, Any], N: int = 2**12, *, seed: SeedLike = None) -> np.ndarray:
    """Saltelli's sample of SALib for first-order and total indices.

    Parameters
    ----------
    problem : dict
        SALib problem dict (see :mod:`tvaopt.sensitivity.problem`).
    N : int, default 4096
        Base sample size, a power of 2.
    seed : int, numpy.random.Generator or None
        Seed of the scrambling; 0 is a seed. See the module docstring.

    Returns
    -------
    X : ndarray, shape (N (m + 2), m)
    """
    where = "sobol.sample"
    space = parse_problem(problem, where=where)
    N = _check_base(N, where=where)
    return _sample(space, N, _salib_seeds(seed, where=where)[0])


def _analyze(space: InputSpace, Y2: np.ndarray, one_d: bool, names: tuple[str, ...], *,
             boot_seed: int, num_resamples: int, conf_level: float) -> SobolResult:
    m, k = space.m, Y2.shape[1]
    out = {key: np.zeros((m, k)) for key in ("S1", "S1_conf", "ST", "ST_conf")}
    constant = np.zeros(k, dtype=bool)
    for j in range(k):
        col = np.ascontiguousarray(Y2[:, j])
        if np.ptp(col) <= CONSTANT_RTOL * np.max(np.abs(col)):
            constant[j] = True
            continue
        S = salib_analyze.analyze(space.salib_problem(), col, calc_second_order=False,
                                  num_resamples=num_resamples, conf_level=conf_level,
                                  seed=boot_seed)
        for key in out:
            out[key][:, j] = S[key]
    N = Y2.shape[0] // (m + 2)
    result = SobolResult(names=list(space.names), output_names=list(names), **out,
                         constant=constant, evaluations=evaluations(m, N), N=N)
    if one_d:
        for key in out:
            result[key] = result[key][:, 0]
        result["constant"] = bool(constant[0])
    return result


def _check_bootstrap(num_resamples: Any, conf_level: Any, *, where: str) -> None:
    if (isinstance(num_resamples, bool) or not isinstance(num_resamples, numbers.Integral)
            or num_resamples < 2):
        raise InputError("num_resamples", num_resamples, "an integer >= 2", where=where)
    if not isinstance(conf_level, numbers.Real) or not 0 < conf_level < 1:
        raise InputError("conf_level", conf_level, "a number in (0, 1)", where=where)


def analyze(
    problem: Mapping[str, Any],
    Y: ArrayLike,
    *,
    seed: SeedLike = None,
    num_resamples: int = 100,
    conf_level: float = 0.95,
    output_names: Sequence[str] | None = None,
) -> SobolResult:
    """SALib's Sobol' analysis (first-order and total indices with bootstrap intervals).

    Parameters
    ----------
    problem : dict
        The problem dict given to :func:`sample`.
    Y : array_like, shape (N (m + 2),) or (N (m + 2), k)
        Model outputs at :func:`sample`'s rows, one column per output.
    seed : int, numpy.random.Generator or None
        The seed given to :func:`sample` (its second draw seeds the bootstrap).
    num_resamples : int, default 100
        Bootstrap resamples for the confidence intervals.
    conf_level : float, default 0.95
        Confidence level of ``S1_conf`` and ``ST_conf`` (half-widths).
    output_names : sequence of str, optional
        Names of the output columns.

    Returns
    -------
    SobolResult
        A constant output column gets zeros and ``constant = True``.
    """
    where = "sobol.analyze"
    space = parse_problem(problem, where=where)
    n = np.shape(Y)[0] if np.ndim(Y) else 0
    if n % (space.m + 2):
        raise InputError("Y.shape", np.shape(Y), f"(N (m + 2), ...) rows with m = {space.m}",
                         where=where)
    _check_base(n // (space.m + 2), where=where, field="N = rows / (m + 2)")
    Y2, one_d = as_output_matrix(Y, n, where=where)
    _check_bootstrap(num_resamples, conf_level, where=where)
    names = resolve_output_names(output_names, Y2.shape[1], where=where)
    seeds = _salib_seeds(seed, where=where)
    result = _analyze(space, Y2, one_d, names, boot_seed=seeds[1],
                      num_resamples=num_resamples, conf_level=conf_level)
    result["seeds"] = seeds
    return result


def run(
    problem: Mapping[str, Any],
    func: Func,
    N: int = 2**12,
    *,
    seed: SeedLike = None,
    num_resamples: int = 100,
    conf_level: float = 0.95,
    output_names: Sequence[str] | None = None,
) -> SobolResult:
    """Sample, evaluate ``func`` on the whole sample in one call, analyse.

    Parameters are those of :func:`sample` and :func:`analyze`; ``func`` maps X (n, m) to
    Y (n,) or (n, k).
    """
    where = "sobol.run"
    space = parse_problem(problem, where=where)
    N = _check_base(N, where=where)
    _check_bootstrap(num_resamples, conf_level, where=where)
    seeds = _salib_seeds(seed, where=where)
    X = _sample(space, N, seeds[0])
    Y2, one_d = evaluate(func, X, where=where)
    names = resolve_output_names(output_names, Y2.shape[1], where=where)
    result = _analyze(space, Y2, one_d, names, boot_seed=seeds[1],
                      num_resamples=num_resamples, conf_level=conf_level)
    result["seeds"] = seeds
    return result


@dataclass(frozen=True)
class Comparison:
    """MDR beside Sobol' indices, one row per (output, input).

    Attributes
    ----------
    rows : list of dict
        Keys :attr:`COLUMNS`.
    mdr : MDRResult
    sobol : SobolResult
    """

    rows: list[dict[str, Any]]
    mdr: mdr.MDRResult
    sobol: SobolResult
    COLUMNS: ClassVar[tuple[str, ...]] = (
        "output", "input", "mdr_S1", "mdr_ST", "sobol_S1", "sobol_S1_conf", "sobol_ST",
        "sobol_ST_conf", "mdr_evaluations", "sobol_evaluations",
    )

    def to_csv(self) -> str:
        """The rows as CSV text (header :attr:`COLUMNS`, floats in full precision)."""
        return _csv_text(self.rows, self.COLUMNS)

    def format(self, digits: int = 3) -> str:
        """The rows as an aligned plain-text table."""
        head = ("output", "input", "MDR S1", "MDR ST", "Sobol S1", "+-", "Sobol ST", "+-")
        body = [
            (r["output"], r["input"], *(f"{r[c]:.{digits}f}" for c in self.COLUMNS[2:8]))
            for r in self.rows
        ]
        lines = _aligned(head, body)
        first = self.rows[0]
        lines.append(f"evaluations: MDR {first['mdr_evaluations']}, "
                     f"Sobol {first['sobol_evaluations']}")
        return "\n".join(lines)


def compare(
    problem: Mapping[str, Any],
    func: Func,
    N_mdr: int = 10,
    N_sobol: int = 2**12,
    *,
    seed: SeedLike = None,
    cut_point: ArrayLike | Mapping[str, float] | None = None,
    output_names: Sequence[str] | None = None,
    num_resamples: int = 100,
    conf_level: float = 0.95,
    zero_tol: float = mdr.ZERO_TOL,
    on_constant: mdr.OnConstant = "zero",
) -> Comparison:
    """MDR (Eqs. 8-10) and SALib Sobol' indices of the same function and inputs.

    ``func`` is called once, on the MDR design stacked on the Sobol' sample.

    Parameters
    ----------
    problem : dict
        SALib problem dict.
    func : callable
        Vectorised model X (n, m) -> Y (n,) or (n, k).
    N_mdr : int, default 10
        Gauss nodes per input of MDR (:math:`m N + 1` evaluations).
    N_sobol : int, default 4096
        Sobol' base sample, a power of 2 (:math:`N (m + 2)` evaluations).
    seed, num_resamples, conf_level
        As in :func:`run`.
    cut_point, zero_tol, on_constant
        As in :func:`tvaopt.sensitivity.mdr.analyze`.
    output_names : sequence of str, optional
        Names of the output columns.

    Returns
    -------
    Comparison
    """
    where = "sobol.compare"
    space = parse_problem(problem, where=where)
    N_mdr = check_nodes(N_mdr, where=where, field="N_mdr")
    N_sobol = _check_base(N_sobol, where=where, field="N_sobol")
    _check_bootstrap(num_resamples, conf_level, where=where)
    c = space.cut_point(cut_point, where=where)
    nodes, weights = space.gauss(N_mdr)
    X_mdr = mdr.design(c, nodes)
    seeds = _salib_seeds(seed, where=where)
    X_sobol = _sample(space, N_sobol, seeds[0])
    Y2, _ = evaluate(func, np.vstack([X_mdr, X_sobol]), where=where)
    names = resolve_output_names(output_names, Y2.shape[1], where=where)
    n_mdr = X_mdr.shape[0]
    res_mdr = mdr.indices(space, c, weights, Y2[:n_mdr], one_d=False, output_names=names,
                          higher_order=None, zero_tol=zero_tol, on_constant=on_constant,
                          where=where)
    res_sobol = _analyze(space, Y2[n_mdr:], False, names, boot_seed=seeds[1],
                         num_resamples=num_resamples, conf_level=conf_level)
    res_sobol["seeds"] = seeds
    rows = [
        {
            "output": out, "input": name,
            "mdr_S1": float(res_mdr["S1"][i, j]), "mdr_ST": float(res_mdr["ST"][i, j]),
            "sobol_S1": float(res_sobol["S1"][i, j]),
            "sobol_S1_conf": float(res_sobol["S1_conf"][i, j]),
            "sobol_ST": float(res_sobol["ST"][i, j]),
            "sobol_ST_conf": float(res_sobol["ST_conf"][i, j]),
            "mdr_evaluations": res_mdr["evaluations"],
            "sobol_evaluations": res_sobol["evaluations"],
        }
        for j, out in enumerate(names)
        for i, name in enumerate(space.names)
    ]
    return Comparison(rows=rows, mdr=res_mdr, sobol=res_sobol)
