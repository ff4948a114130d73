"""The pymoo adapter: an absorber design problem as a :class:`pymoo.core.problem.Problem`.

decode X -> model parameters -> solver -> measures -> ``out["F"]``, ``out["G"]``. With the
``exact`` (or ``steady``) solver the whole population is one vectorised call, with
``compiled`` one compiled call (ranges of rows on threads); with ``ivp`` the problem is
elementwise, so pymoo's ``elementwise_runner`` (e.g.
``StarmapParallelization``) spreads it over processes.

Failure policy
--------------
A design whose simulation fails numerically (solve_ivp gives up, a defective eigenbasis) or
gives a non-finite objective never crashes a run and never passes as a good design: its
objectives are set to :data:`FAILED_OBJECTIVE` (worse than any real design, so every real
design dominates it) and, if the problem has constraints, each of its constraint rows is
marked violated (at least 1), so constraint-handling algorithms rank it behind every feasible
design. It is never on a front that holds a real design. No extra constraint row is added, so
unconstrained problems stay usable by algorithms without constraint handling (MOEA/D). The
count is kept in :attr:`AbsorberProblem.n_failed`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from pymoo.core.problem import LoopedElementwiseEvaluation, Problem

from tvaopt.errors import FAILED_OBJECTIVE, InputError, unknown_name
from tvaopt.measures import parse_measure, speed_integral, unit
from tvaopt.model.schema import to_dict
from tvaopt.problems.spec import ProblemSpec
from tvaopt.solvers import evaluate

RANGE_PREFIX = "F_"
"""Objective names of range problems: ``F_std_Tg`` is the speed integral of ``std_Tg``
(Eq. 44) [N m rpm]."""


class ProblemName(str):
    """A problem's name: a string that pymoo can also call (``problem.name()``)."""

    __slots__ = ()

    def __call__(self) -> str:
        return str(self)


class AbsorberProblem(Problem):
    """An absorber design problem (paper Eqs. 28-30, 39, 44-46).

    Use :func:`tvaopt.load_problem` to build one from a problem file.

    Attributes
    ----------
    spec : ProblemSpec
        The validated definition (with overrides applied).
    var_names, var_units : list of str
        Design variables, in column order of X, and their units.
    objective_names, objective_units : list of str
        Objectives, in column order of F: the measure names, or for range problems their
        speed integrals ``F_<measure>`` [unit rpm] (Eq. 44).
    objective_measures : list of str
        The measure behind each objective.
    objective_statistics : list of str or None
        For robust problems the statistic of each objective under the scatter
        (:mod:`tvaopt.problems.robust`); its name is then ``<objective>@<statistic>``.
    constraint_names : list of str
        One per row of G (``<name>_max``, ``<name>_min``).
    """

    def __init__(self, spec: ProblemSpec, solver_options: Mapping[str, Any] | None = None,
                 elementwise_runner: Any = None):
        self.spec = spec
        self.model = spec.model
        self.solver_options = dict(solver_options or {})
        self.var_names = spec.var_names
        self.var_units = [v.unit for v in spec.variables]
        self.objective_measures = list(spec.objectives)
        range_kind = spec.kind == "range"
        self.objective_statistics: list[str | None] = (
            [None] * len(spec.objectives) if spec.robust is None else
            list(spec.robust.statistics))
        self.objective_names = [
            (RANGE_PREFIX + m if range_kind else m) + ("" if st is None else f"@{st}")
            for m, st in zip(self.objective_measures, self.objective_statistics, strict=True)]
        per_speed = [unit(parse_measure(m, self.model)) for m in self.objective_measures]
        self.objective_units = [u + " rpm" if range_kind else u for u in per_speed]
        self.constraint_names: list[str] = []
        for c in spec.constraints:
            self.constraint_names += [f"{c.name}_max"] * (c.max is not None)
            self.constraint_names += [f"{c.name}_min"] * (c.min is not None)
        self.n_failed = 0
        elementwise = spec.solver == "ivp"
        super().__init__(
            n_var=len(spec.variables), n_obj=len(spec.objectives),
            n_ieq_constr=len(self.constraint_names),
            xl=np.array([v.lower for v in spec.variables]),
            xu=np.array([v.upper for v in spec.variables]), vtype=float,
            elementwise=elementwise,
            elementwise_runner=elementwise_runner or LoopedElementwiseEvaluation())

    # ---- identity --------------------------------------------------------------------
    @property
    def name(self) -> ProblemName:  # type: ignore[override]
        """Problem name (a string; also callable, as pymoo's ``Problem.name()``)."""
        return ProblemName(self.spec.name)

    def __str__(self) -> str:
        where = (f"at {self.spec.speed:g} rpm" if self.spec.kind == "prescribed" else
                 f"over {self.speeds[0]:g}-{self.speeds[-1]:g} rpm")
        lines = [f"# name: {self.name} ({self.spec.model_name}, {where}, solver "
                 f"{self.spec.solver})",
                 f"# n_var: {self.n_var} ({', '.join(self.var_names)})",
                 f"# n_obj: {self.n_obj} ({', '.join(self.objective_names)})",
                 f"# n_ieq_constr: {self.n_ieq_constr}", f"# n_eq_constr: {self.n_eq_constr}"]
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        where = (f"speed={self.spec.speed:g}" if self.spec.kind == "prescribed" else
                 f"speeds={self.speeds[0]:g}..{self.speeds[-1]:g}")
        return (f"AbsorberProblem({self.spec.name!r}, {where}, n_var={self.n_var}, "
                f"n_obj={self.n_obj}, solver={self.spec.solver!r})")

    @property
    def speeds(self) -> np.ndarray:
        """The engine speed(s) this problem evaluates at [rpm]."""
        if self.spec.kind == "range":
            return np.asarray(self.spec.speeds, dtype=float)
        return np.array([self.spec.speed], dtype=float)

    @property
    def named_designs(self) -> dict[str, dict[str, float]]:
        """Named designs of the problem file (e.g. ``"nominal"``)."""
        return {k: dict(v) for k, v in self.spec.designs.items()}

    def metadata(self) -> dict[str, Any]:
        """JSON-ready description (for Pareto sidecars and reports)."""
        s = self.spec
        meta: dict[str, Any] = {
            "name": s.name, "model": s.model_name, "network": to_dict(s.model),
            "kind": s.kind, "source": s.source,
            "scenario": s.scenario.to_dict(), "solver": s.solver,
            "solver_options": self.solver_options, "objectives": self.objective_names,
            "objective_units": self.objective_units,
            "constraints": [c.to_dict() for c in s.constraints],
            "parameters": dict(s.parameters),
            "bounds": {v.name: [v.lower, v.upper] for v in s.variables},
            "failure_policy": f"failed simulation: objectives = {FAILED_OBJECTIVE:g}, "
                              "constraints violated",
        }
        if s.robust is not None:
            meta["robust"] = s.robust.to_dict()
        if s.kind == "range":
            meta["speeds"] = list(s.speeds or ())
            meta["quadrature"] = s.quadrature
        else:
            meta["speed"] = s.speed
        return meta

    # ---- evaluation ------------------------------------------------------------------
    def decode(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """Model parameters of a population X (n, n_var)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.n_var:
            raise InputError("X", X.shape, f"shape (n, {self.n_var}) with columns "
                             + ", ".join(self.var_names))
        params = {name: X[:, i] for i, name in enumerate(self.var_names)}
        params.update({k: np.full(X.shape[0], v) for k, v in self.spec.parameters.items()})
        return params

    def design_vector(self, design: str | Mapping[str, float]) -> np.ndarray:
        """X row of a named design or a mapping of variable values."""
        if isinstance(design, str):
            if design not in self.spec.designs:
                raise unknown_name("design", design, self.spec.designs, where=self.name)
            design = self.spec.designs[design]
        for k in design:
            if k not in self.var_names:
                raise unknown_name("design variable", k, self.var_names, where=self.name)
        missing = [k for k in self.var_names if k not in design]
        if missing:
            raise InputError("design", missing, "a value for every variable: "
                             + ", ".join(self.var_names) + " (missing: " + ", ".join(missing)
                             + ")", where=self.name)
        return np.array([float(design[k]) for k in self.var_names])

    def _raw(self, X: np.ndarray, measures: Sequence[str], errors: str, robust: bool = False
             ) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """Measures at every speed, (rows, S) each, and the ok mask (rows,); with ``robust``
        the rows are the MDR points of every design (``n (m N + 1)``)."""
        params = self.decode(X)
        if robust and self.spec.robust is not None:
            params = self.spec.robust.expand(params)
        return evaluate(self.model, params, self.speeds, list(measures),
                        scenario=self.spec.scenario, solver=self.spec.solver,
                        errors=errors, **self.solver_options)

    def _reduce(self, values: np.ndarray) -> np.ndarray:
        """Per-speed values (n, S) to the problem's value (n,): the speed integral for range
        problems (Eq. 44), the single speed otherwise."""
        if self.spec.kind == "range":
            return speed_integral(values, self.speeds, self.spec.quadrature)
        return values[:, 0]

    def measure(self, X: np.ndarray, measures: Sequence[str]) -> np.ndarray:
        """Measures or objectives of any physically valid designs, in one batch, ignoring the
        bounds.

        A measure name gives the design's own value (for range problems the speed integral,
        Eq. 44); an objective name gives the objective, so for a robust problem its statistic
        under the scatter. Raises :class:`~tvaopt.errors.InputError` for a non-physical design
        and :class:`~tvaopt.errors.SimulationError` for a numerical failure.

        Returns
        -------
        ndarray (n, len(measures))
        """
        X2 = np.atleast_2d(np.asarray(X, dtype=float))
        plain = [m for m in measures if m not in self.objective_names]
        cols: dict[str, np.ndarray] = {}
        if plain:
            vals, _ = self._raw(X2, plain, "raise")
            cols.update({m: self._reduce(vals[m]) for m in plain})
        if len(plain) < len(measures):
            F, _, _ = self._objectives(X2, "raise")
            cols.update({m: F[:, j] for j, m in enumerate(self.objective_names)})
        return np.stack([cols[m] for m in measures], axis=-1)

    def measure_by_speed(self, X: np.ndarray, measures: Sequence[str]) -> dict[str, np.ndarray]:
        """Measures of the designs themselves at each of the problem's speeds, (n, S) each."""
        return self._raw(X, measures, "raise")[0]

    def _objectives(self, X2: np.ndarray, errors: str
                    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """Objectives F (n, n_obj), constraint rows G (n, n_ieq) or None, and the failed mask.

        For a robust problem every measure is evaluated at the MDR points of every design in
        one solver call, and each objective (or constraint with a ``statistic``) is the
        statistic of its values there; otherwise the statistic is the design's own value.
        """
        robust = self.spec.robust
        n, P = X2.shape[0], 1 if robust is None else robust.points
        cons_measures = [c.measure for c in self.spec.constraints if c.measure]
        needed = list(dict.fromkeys(self.objective_measures + cons_measures))
        vals, ok = self._raw(X2, needed, errors, robust=True)
        failed = ~ok.reshape(n, P).all(axis=1)

        def stat(per_point: np.ndarray, statistic: str | None) -> np.ndarray:
            v = per_point.reshape(n, P)
            return v[:, 0] if statistic is None or robust is None else \
                robust.statistic(v, statistic)

        with np.errstate(invalid="ignore", divide="ignore"):  # failed rows are NaN
            F = np.stack([stat(self._reduce(vals[m]), st) for m, st in
                          zip(self.objective_measures, self.objective_statistics, strict=True)],
                         axis=-1)
            G_rows = []
            for c in self.spec.constraints:
                if c.sum:
                    hi = lo = sum(X2[:, self.var_names.index(v)] for v in c.sum)
                else:  # the worst speed: the largest value for a max, the smallest for a min
                    hi = stat(np.max(vals[c.measure], axis=1), c.statistic)
                    lo = stat(np.min(vals[c.measure], axis=1), c.statistic)
                    failed |= ~np.isfinite(hi) | ~np.isfinite(lo)
                if c.max is not None:
                    G_rows.append(hi - c.max)
                if c.min is not None:
                    G_rows.append(c.min - lo)
        failed |= ~np.all(np.isfinite(F), axis=1)
        return F, (np.stack(G_rows, axis=-1) if G_rows else None), failed

    def _evaluate(self, X: np.ndarray, out: dict[str, Any], *args: Any, **kwargs: Any) -> None:
        single = np.ndim(X) == 1
        F, G, failed = self._objectives(np.atleast_2d(X), "nan")
        F[failed] = FAILED_OBJECTIVE
        self.n_failed += int(failed.sum())
        out["F"] = F[0] if single else F
        if G is not None:
            G[failed] = np.where(np.isfinite(G[failed]), np.maximum(G[failed], 1.0), 1.0)
            out["G"] = G[0] if single else G
