"""Quality indicators of fronts (hypervolume, IGD+) in one fixed, normalised objective space.

Normalisation policy
--------------------
All runs of one problem in a study are scored in the same :class:`ObjectiveSpace`, fixed once
from the union of all their fronts (:func:`build_space`):

- reference front :math:`R` = the non-dominated set of the union of the final fronts of all
  runs of that problem (or a front the user gives, e.g. ``problem.pareto_front()``);
- ideal :math:`z^*` and nadir :math:`z^{\\mathrm{nad}}` = component-wise min and max of
  :math:`R` [objective units], recorded in the space (:meth:`ObjectiveSpace.to_dict`);
- objectives are normalised as :math:`\\tilde f = (f - z^*) / (z^{\\mathrm{nad}} - z^*)`
  (a degenerate range is replaced by 1), so the reference front spans :math:`[0, 1]^m`;
- the hypervolume reference point is :math:`1 + \\text{margin}` in every normalised objective
  (the nadir plus 10 % of the range by default), or a point the user gives in objective units.

Points that do not dominate the reference point add no hypervolume. IGD+ is measured in the
normalised space against :math:`R`. Adding runs changes :math:`R`, so indicators of a study must
be recomputed from one space built after all runs.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import moocore
import numpy as np

from tvaopt.errors import InputError, unknown_name

INDICATORS = ("hv", "igd_plus")
#: Default hypervolume reference point margin: the nadir plus 10 % of the range.
DEFAULT_MARGIN = 0.1


def _as_points(F: Any, field: str, n_obj: int | None = None, *, where: str) -> np.ndarray:
    F = np.asarray(F, dtype=float)
    if F.ndim == 1 and F.size == 0:
        F = F.reshape(0, n_obj or 0)
    if F.ndim != 2 or (n_obj is not None and F.shape[1] != n_obj) or np.isnan(F).any():
        allowed = f"a (k, {n_obj if n_obj is not None else 'n_obj'}) array without NaN"
        raise InputError(field, f"array of shape {F.shape}", allowed, where=where)
    return F


def nondominated(F: np.ndarray) -> np.ndarray:
    """The non-dominated rows of ``F`` (minimisation; duplicates kept once)."""
    return F[moocore.is_nondominated(F)] if len(F) else F


def reference_front(fronts: Iterable[Any]) -> np.ndarray:
    """Non-dominated union of ``fronts`` (arrays ``(k_i, n_obj)``), shape ``(k, n_obj)``."""
    arrays = [_as_points(F, "front", where="reference_front") for F in fronts]
    if not arrays or sum(len(F) for F in arrays) == 0:
        raise InputError("fronts", len(arrays), "at least one non-empty front",
                         where="reference_front")
    n_obj = {F.shape[1] for F in arrays if len(F)}
    if len(n_obj) != 1:
        raise InputError("fronts", sorted(n_obj), "fronts with one number of objectives",
                         where="reference_front")
    return nondominated(np.vstack([F for F in arrays if len(F)]))


def hypervolume(F: Any, ref_point: Any) -> float:
    """Hypervolume dominated by ``F`` and bounded by ``ref_point`` (minimisation).

    .. math:: \\mathrm{HV}(F) = \\lambda\\Big(\\bigcup_{f \\in F} [f, r]\\Big)

    An empty ``F`` has hypervolume 0.
    """
    r = np.asarray(ref_point, dtype=float)
    F = _as_points(F, "F", len(r), where="hypervolume")
    return float(moocore.hypervolume(F, ref=r)) if len(F) else 0.0


def igd_plus(F: Any, reference: Any) -> float:
    """IGD+ of ``F`` to the reference set (minimisation); ``inf`` for an empty ``F``.

    .. math::

        \\mathrm{IGD^+}(F) = \\frac{1}{|R|} \\sum_{r \\in R} \\min_{f \\in F}
        \\sqrt{\\textstyle\\sum_i \\max(0, f_i - r_i)^2}
    """
    R = _as_points(reference, "reference", where="igd_plus")
    F = _as_points(F, "F", R.shape[1], where="igd_plus")
    return float(moocore.igd_plus(F, ref=R)) if len(F) else float("inf")


@dataclass(frozen=True)
class ObjectiveSpace:
    """The fixed frame in which all runs of one problem are scored.

    Attributes
    ----------
    ideal, nadir : numpy.ndarray
        Of the reference front, shape ``(n_obj,)`` [objective units].
    ref_point : numpy.ndarray
        Hypervolume reference point in normalised coordinates, shape ``(n_obj,)``.
    reference_front : numpy.ndarray
        Non-dominated reference set ``(k, n_obj)`` [objective units].
    policy : str
        How ``ref_point`` was chosen (``"nadir + margin * range"`` or ``"user"``).
    """

    ideal: np.ndarray
    nadir: np.ndarray
    ref_point: np.ndarray
    reference_front: np.ndarray
    policy: str

    @property
    def span(self) -> np.ndarray:
        """Normalisation scale ``nadir - ideal``, 1 where the range is degenerate."""
        span = self.nadir - self.ideal
        return np.where(span > 0.0, span, 1.0)

    def normalise(self, F: Any) -> np.ndarray:
        """:math:`(f - z^*) / (z^{nad} - z^*)` row-wise."""
        F = _as_points(F, "F", len(self.ideal), where="ObjectiveSpace.normalise")
        return (F - self.ideal) / self.span

    def hypervolume(self, F: Any) -> float:
        """Hypervolume of ``F`` in the normalised space."""
        return hypervolume(self.normalise(F), self.ref_point)

    def igd_plus(self, F: Any) -> float:
        """IGD+ of ``F`` to the reference front, in the normalised space."""
        return igd_plus(self.normalise(F), self.normalise(self.reference_front))

    def indicator(self, name: str, F: Any) -> float:
        """Indicator ``name`` (``"hv"`` or ``"igd_plus"``) of ``F``."""
        if name not in INDICATORS:
            raise unknown_name("indicator", name, INDICATORS, where="ObjectiveSpace")
        return self.hypervolume(F) if name == "hv" else self.igd_plus(F)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record of the space (for a sidecar file)."""
        return {"ideal": self.ideal.tolist(), "nadir": self.nadir.tolist(),
                "ref_point_normalised": self.ref_point.tolist(),
                "ref_point": (self.ideal + self.ref_point * self.span).tolist(),
                "policy": self.policy, "reference_front_size": len(self.reference_front)}


def build_space(fronts: Iterable[Any], *, margin: float = DEFAULT_MARGIN,
                ref_point: Any = None, reference: Any = None) -> ObjectiveSpace:
    """Fix the scoring space of one problem from the fronts of all its runs.

    Parameters
    ----------
    fronts : iterable of array_like
        Final fronts ``(k_i, n_obj)`` of all runs of the problem [objective units].
    margin : float
        Reference point at ``1 + margin`` per normalised objective, >= 0.
    ref_point : array_like or None
        User reference point ``(n_obj,)`` [objective units]; overrides ``margin``.
    reference : array_like or None
        Reference front to use instead of the union of ``fronts`` (e.g. the true front).

    Returns
    -------
    ObjectiveSpace
    """
    where = "build_space"
    fronts = list(fronts)
    R = reference_front(fronts if reference is None else [reference])
    ideal, nadir = R.min(axis=0), R.max(axis=0)
    space = ObjectiveSpace(ideal, nadir, np.empty(0), R, "")
    if ref_point is None:
        if not (isinstance(margin, int | float) and np.isfinite(margin) and margin >= 0):
            raise InputError("margin", margin, "a finite real number >= 0", where=where)
        r = np.full(len(ideal), 1.0 + margin)
        policy = f"nadir + {margin:g} * range of the reference front"
    else:
        raw = np.asarray(ref_point, dtype=float)
        if raw.shape != ideal.shape or not np.all(np.isfinite(raw)):
            raise InputError("ref_point", ref_point, f"{len(ideal)} finite numbers", where=where)
        r = (raw - ideal) / space.span
        policy = "user"
    return ObjectiveSpace(ideal, nadir, r, R, policy)


def indicator_trace(history: Sequence[tuple[int, Any]], space: ObjectiveSpace,
                    indicator: str = "hv") -> tuple[np.ndarray, np.ndarray]:
    """Indicator of the front at each checkpoint of a run's ``history``.

    Returns ``(n_eval, values)``, two arrays of the length of ``history``.
    """
    if indicator not in INDICATORS:
        raise unknown_name("indicator", indicator, INDICATORS, where="indicator_trace")
    n_eval = np.array([n for n, _ in history], dtype=int)
    values = np.array([space.indicator(indicator, F) for _, F in history], dtype=float)
    return n_eval, values


def on_grid(n_eval: Any, values: Any, grid: Any) -> np.ndarray:
    """Step-interpolate a trace onto ``grid`` [evaluations]: the value at the last checkpoint.

    Between checkpoints the archive front only improves, so the value at the previous
    checkpoint is a conservative estimate (lower hypervolume, higher IGD+). NaN before the
    first checkpoint.
    """
    n_eval, values, grid = (np.asarray(a) for a in (n_eval, values, grid))
    idx = np.searchsorted(n_eval, grid, side="right") - 1
    out = np.full(grid.shape, np.nan)
    ok = idx >= 0
    out[ok] = values[idx[ok]]
    return out
