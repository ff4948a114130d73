"""Problem definitions: TOML files (``problems/``), parsed and validated into a spec.

A file names the model (a registered model, or an inline ``[model]`` network table in the schema
of :mod:`tvaopt.model.schema`), the design variables (units, bounds, nominal values from the
paper's tables), the speed setting (``kind = "prescribed"``: one speed given at load time;
``kind = "range"``: a speed grid, objectives integrated over it, Eq. 44), the scenario,
objectives, constraints and named designs. A new absorber or new bounds is a new file, no
code::

    version = 1
    name = "dmf"
    model = "dmf"                # or an inline [model] table (a network of your own)
    kind = "prescribed"
    objectives = ["std_Tg", "std_Tf"]

    [[variables]]
    name = "k1"
    unit = "N m/rad"
    lower = 10312.0
    upper = 26242.0
    nominal = 12732.0        # the variables' nominal values make the design "nominal"

    [[constraints]]          # optional: a sum of variables, or a measure, with max and/or min
    name = "total_inertia"
    sum = ["Jp", "Js"]
    max = 4.0

    [designs.nominal]        # optional named designs (overrides the variables' nominal values)
    k1 = 12732.0
"""

from __future__ import annotations

import contextlib
import tomllib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from tvaopt._validate import (
    MAX_SPEEDS,
    check_speed_value,
    check_window,
    is_integer,
    is_number,
)
from tvaopt.errors import InputError, unknown_name
from tvaopt.measures import QUADRATURES, measure_names, parse_measure
from tvaopt.model import get_model, model_names
from tvaopt.model.network import Drivetrain, check_value
from tvaopt.model.schema import from_dict
from tvaopt.problems.robust import Robust, check_statistic, parse_robust
from tvaopt.scenario import Scenario
from tvaopt.solvers import NONLINEAR_SOLVERS, SOLVERS

SPEC_VERSION = 1
KINDS = ("prescribed", "range")
TOP_KEYS = ("version", "name", "description", "model", "kind", "speed", "speeds",
            "quadrature", "scenario", "solver", "objectives", "parameters", "variables",
            "constraints", "designs", "robust")
VARIABLE_KEYS = ("name", "unit", "lower", "upper", "nominal", "description")
CONSTRAINT_KEYS = ("name", "sum", "measure", "max", "min", "unit", "statistic")


@dataclass(frozen=True)
class Variable:
    """A design variable: a model parameter with bounds [its unit]."""

    name: str
    unit: str
    lower: float
    upper: float
    nominal: float | None = None
    description: str = ""


@dataclass(frozen=True)
class Constraint:
    """``min <= value <= max`` for a sum of variables or a measure (max over the speeds)."""

    name: str
    sum: tuple[str, ...] = ()
    measure: str | None = None
    max: float | None = None
    min: float | None = None
    unit: str = ""
    statistic: str | None = None
    """Robust problems: the statistic of the measure under the scatter (default: the
    design's own value)."""

    @property
    def n_rows(self) -> int:
        """Number of pymoo inequality rows (one per given limit)."""
        return int(self.max is not None) + int(self.min is not None)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (metadata)."""
        d: dict[str, Any] = {"name": self.name}
        if self.sum:
            d["sum"] = list(self.sum)
        if self.measure:
            d["measure"] = self.measure
        for k in ("max", "min", "statistic"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k)
        return d


@dataclass(frozen=True)
class ProblemSpec:
    """A validated problem definition (see the module docstring)."""

    name: str
    model_name: str
    kind: str
    variables: tuple[Variable, ...]
    model: Drivetrain
    objectives: tuple[str, ...] = ("std_Tg", "std_Tf")
    scenario: Scenario = field(default_factory=Scenario)
    speed: float | None = None
    speeds: tuple[float, ...] | None = None
    quadrature: str = "trapezoid"
    solver: str = "exact"
    parameters: Mapping[str, float] = field(default_factory=dict)
    constraints: tuple[Constraint, ...] = ()
    designs: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    description: str = ""
    source: str = ""
    files: tuple[str, ...] = ()
    """Every file this problem was read from (the problem file, a model file)."""
    robust: Robust | None = None
    """Scatter and statistics for robust design (:mod:`tvaopt.problems.robust`)."""

    @property
    def var_names(self) -> list[str]:
        """Design variable names, in column order."""
        return [v.name for v in self.variables]

    def with_overrides(self, where: str, **changes: Any) -> ProblemSpec:
        """A copy with some fields changed, validated again."""
        spec = replace(self, **changes)
        validate(spec, where)
        return spec


def _num(value: Any, key: str, where: str) -> float:
    if not is_number(value):
        raise InputError(key, value, "a number", where=where)
    if not np.isfinite(float(value)):
        raise InputError(key, value, "a finite number", where=where)
    return float(value)


def _str(value: Any, key: str, where: str) -> str:
    if not isinstance(value, str) or not value:
        raise InputError(key, value, "a non-empty string", where=where)
    return value


def _check_keys(table: Any, allowed: Sequence[str], where: str) -> dict[str, Any]:
    if not isinstance(table, Mapping):
        raise InputError("table", table, "a TOML table", where=where)
    for key in table:
        if key not in allowed:
            raise unknown_name("key", key, allowed, where=where)
    return dict(table)


def parse_speeds(value: Any, where: str, key: str = "speeds") -> tuple[float, ...]:
    """A speed grid [rpm] from a list or ``{start, stop, step}`` (``stop`` included)."""
    if isinstance(value, Mapping):
        t = _check_keys(value, ("start", "stop", "step"), f"{where}: {key}")
        for k in ("start", "stop", "step"):
            if k not in t:
                raise InputError(f"{key}.{k}", None, "start, stop and step [rpm]", where=where)
        start, stop, step = (_num(t[k], f"{key}.{k}", where) for k in ("start", "stop", "step"))
        if step <= 0 or stop <= start:
            raise InputError(key, dict(t), "start < stop and step > 0", where=where)
        count = np.floor((stop - start) / step + 1e-9) + 1  # a float: no overflow, no array
        off_grid = count <= MAX_SPEEDS and not np.isclose(start + step * (count - 1), stop)
        if count + off_grid > MAX_SPEEDS:  # a stop off the grid is appended, and counts
            n = count + off_grid
            raise InputError(key, dict(t), f"a grid of at most {MAX_SPEEDS:,} speeds (this "
                             f"one: {f'{n:,.0f}' if n < 1e6 else f'{n:.3g}'})", where=where)
        grid = start + step * np.arange(int(count))
        if off_grid:
            grid = np.append(grid, stop)
        values = [float(x) for x in grid]
    elif isinstance(value, list | tuple | np.ndarray):
        if len(value) > MAX_SPEEDS:
            raise InputError(key, f"{len(value)} speeds", f"at most {MAX_SPEEDS:,} speeds",
                             where=where)
        values = [_num(v, key, where) for v in value]
    else:
        raise InputError(key, value, "a list of speeds [rpm] or {start, stop, step}", where=where)
    arr = np.asarray(values)
    if arr.size < 2 or np.any(arr <= 0) or np.any(np.diff(arr) <= 0):
        raise InputError(key, values, "at least 2 strictly increasing speeds > 0 [rpm]",
                         where=where)
    for v in values:
        check_speed_value(v, key, where=where)
    return tuple(values)


def _check_bounds(model: Drivetrain, v: Variable, where: str) -> None:
    """Bounds of a variable against its parameter's admissible values."""
    check = model.checks[v.name]
    if check == "count":
        raise InputError(f"variables.{v.name}", v.name, "a parameter that is not a count (the "
                         "number of pendulums is fixed: set it in [parameters])", where=where)
    lower_ok = {"positive": v.lower > 0, "order": v.lower > 0,
                "nonnegative": v.lower >= 0}.get(check, True)
    if not lower_ok:
        what = {"positive": "> 0", "order": "> 0", "nonnegative": ">= 0"}[check]
        role = ("an inertia" if v.name in {i.J for i in model.inertias} else
                "a stiffness, damping or other coupling parameter" if check == "nonnegative"
                else "this parameter")
        raise InputError(f"lower bound of {v.name}", v.lower, f"a lower bound {what} ({role} "
                         f"must be {what})", where=where)
    if check == "order" and v.upper > 20:
        raise InputError(f"upper bound of {v.name}", v.upper, "a tuning order <= 20",
                         where=where)


def _check_pivot_radii(spec: ProblemSpec, where: str) -> None:
    """A pendulum tuned by its pivot radius R (order sqrt(R / r)) must keep its order within
    (0, MAX_ORDER] over the whole design box: the largest R over the smallest r."""
    from tvaopt.model.pendulums import MAX_ORDER
    box = {v.name: (v.lower, v.upper) for v in spec.variables}
    fixed = {**spec.model.defaults, **spec.parameters}
    for pend in spec.model.pendulums:
        if pend.R is None:
            continue
        R_hi = box[pend.R][1] if pend.R in box else float(np.max(fixed[pend.R]))
        r_lo = box[pend.r][0] if pend.r in box else float(np.min(fixed[pend.r]))
        order = float(pend.tuning_order({pend.R: R_hi, pend.r: r_lo}))  # the box's highest
        if order > MAX_ORDER:
            field = f"upper bound of {pend.R}" if pend.R in box else f"parameters.{pend.R}"
            raise InputError(field, R_hi, f"a pivot radius R <= {MAX_ORDER ** 2:g} r over "
                             f"the design box (pendulum {pend.name}: its tuning order "
                             f"sqrt(R / r) reaches {order:.4g} with r = "
                             f"{r_lo:g} m; orders must be in (0, {MAX_ORDER:g}])",
                             where=where)


def validate(spec: ProblemSpec, where: str) -> None:
    """Cross-field checks of a spec (names against the model, bounds, speeds)."""
    model = spec.model
    params = model.parameter_names
    seen = set()
    for v in spec.variables:
        if v.name not in params:
            raise unknown_name("variables.name", v.name, params, where=where)
        if v.name in seen:
            raise InputError("variables.name", v.name, "each variable once", where=where)
        seen.add(v.name)
        if not v.lower < v.upper:
            raise InputError(f"bounds of {v.name}", [v.lower, v.upper], "lower < upper",
                             where=where)
        _check_bounds(model, v, where)
    if not spec.variables:
        raise InputError("variables", [], "at least one design variable", where=where)
    for p in spec.parameters:
        if p not in params:
            raise unknown_name("parameters", p, params, where=where)
        check_value(spec.parameters[p], model.checks[p], f"parameters.{p}", where)
        if p in seen:
            raise InputError("parameters", p, "a parameter that is not also a variable",
                             where=where)
    missing = [p for p in params if p not in seen and p not in spec.parameters
               and p not in model.defaults]
    if missing:
        raise InputError("parameters", missing[0], "a value for every model parameter that is "
                         "not a design variable", where=where)
    _check_pivot_radii(spec, where)
    if not spec.objectives:
        raise InputError("objectives", [], "at least one measure name", where=where)
    for m in spec.objectives:
        if not isinstance(m, str) or m not in measure_names(model):
            raise unknown_name("objectives", m, measure_names(model), where=where)
    if spec.kind not in KINDS:
        raise unknown_name("kind", spec.kind, KINDS, where=where)
    if spec.solver not in SOLVERS:
        raise unknown_name("solver", spec.solver, SOLVERS, where=where)
    if not model.is_linear and spec.solver not in NONLINEAR_SOLVERS:
        raise InputError("solver", spec.solver, "one of " + ", ".join(NONLINEAR_SOLVERS)
                         + f" for the nonlinear model {model.name} (the closed-form solvers "
                         "need linear couplings)", where=where)
    if spec.solver in NONLINEAR_SOLVERS and spec.scenario.response != "transient":
        raise InputError("response", spec.scenario.response, "'transient' for solver "
                         f"'{spec.solver}' "
                         "(for a settled response use t_start > 0, or solver 'steady')",
                         where=where)
    check_window(spec.scenario.t_end, spec.scenario.sample_rate, "t_end",
                 spec.scenario.t_end, where=where)
    if spec.quadrature not in QUADRATURES:
        raise unknown_name("quadrature", spec.quadrature, QUADRATURES, where=where)
    if spec.kind == "range":
        if spec.speeds is None:
            raise InputError("speeds", None, "a speed grid for a range problem", where=where)
        if spec.speed is not None:
            raise InputError("speed", spec.speed, "no single speed for a range problem (use "
                             "speeds)", where=where)
    elif spec.speeds is not None:
        raise InputError("speeds", list(spec.speeds), "no speed grid for a prescribed-speed "
                         "problem (use speed)", where=where)
    if spec.speed is not None:
        check_speed_value(spec.speed, "speed", where=where)
    names = [c.name for c in spec.constraints]
    if len(set(names)) != len(names):
        raise InputError("constraints", names, "constraints with distinct names (each names "
                         "its rows of G)", where=where)
    for c in spec.constraints:
        if bool(c.sum) == bool(c.measure):
            raise InputError(f"constraints.{c.name}", c.to_dict(), "exactly one of sum = "
                             "[variables] or measure = name", where=where)
        for n in c.sum:
            if n not in seen:
                raise unknown_name(f"constraints.{c.name}.sum", n, sorted(seen), where=where)
        if c.measure is not None:
            parse_measure(c.measure, model)
        if c.max is None and c.min is None:
            raise InputError(f"constraints.{c.name}", c.to_dict(), "a max and/or a min",
                             where=where)
        if c.max is not None and c.min is not None and c.min > c.max:
            raise InputError(f"constraints.{c.name}", c.to_dict(), "min <= max", where=where)
        if c.statistic is not None:
            if spec.robust is None or c.measure is None:
                raise InputError(f"constraints.{c.name}.statistic", c.statistic, "a statistic "
                                 "only on a measure constraint of a robust problem (one with "
                                 "[robust])", where=where)
            check_statistic(c.statistic, where, f"constraints.{c.name}.statistic")
    if spec.robust is not None and len(spec.robust.statistics) != len(spec.objectives):
        raise InputError("robust.objectives", list(spec.robust.statistics), "one statistic per "
                         "objective (" + ", ".join(spec.objectives) + ")", where=where)
    stats = [None] * len(spec.objectives) if spec.robust is None else spec.robust.statistics
    pairs = list(zip(spec.objectives, stats, strict=True))
    if len(set(pairs)) != len(pairs):  # two equal columns of F: one objective given twice
        raise InputError("objectives", list(spec.objectives), "distinct objectives (each "
                         "measure once, or with different robust statistics)", where=where)
    for dname, d in spec.designs.items():
        for k in d:
            if k not in seen:
                raise unknown_name(f"designs.{dname}", k, sorted(seen), where=where)
        if set(d) != seen:
            raise InputError(f"designs.{dname}", sorted(d), "a value for every variable: "
                             + ", ".join(spec.var_names), where=where)
        for k, x in d.items():  # a named design must be a physical one (k1 >= 0, Jp > 0)
            check_value(x, model.checks[k], f"designs.{dname}.{k}", where)


def parse(data: Mapping[str, Any], where: str, base: Path | None = None) -> ProblemSpec:
    """Validate plain data (a parsed TOML file) into a :class:`ProblemSpec`.

    ``base`` is the folder that a ``model = "file.toml"`` reference is relative to.
    """
    d = _check_keys(data, TOP_KEYS, where)
    if "version" not in d:
        raise InputError("version", None, f"version = {SPEC_VERSION}", where=where)
    if not is_integer(d["version"]) or d["version"] != SPEC_VERSION:
        raise InputError("version", d["version"], str(SPEC_VERSION), where=where)
    for key in ("name", "model", "kind", "variables"):
        if key not in d:
            raise InputError(key, None, f"a {key} entry (required)", where=where)
    name = _str(d["name"], "name", where)
    model, model_file = _model(d["model"], where, base)
    if not isinstance(d["variables"], list):
        raise InputError("variables", d["variables"], "an array of tables [[variables]]",
                         where=where)
    variables = []
    for i, v in enumerate(d["variables"]):
        t = _check_keys(v, VARIABLE_KEYS, f"{where}: variables[{i}]")
        for key in ("name", "unit", "lower", "upper"):
            if key not in t:
                raise InputError(f"variables[{i}].{key}", None, "required", where=where)
        variables.append(Variable(
            name=_str(t["name"], f"variables[{i}].name", where),
            unit=str(t["unit"]),
            lower=_num(t["lower"], f"variables[{i}].lower", where),
            upper=_num(t["upper"], f"variables[{i}].upper", where),
            nominal=None if "nominal" not in t else _num(t["nominal"], "nominal", where),
            description=str(t.get("description", ""))))
    constraints = []
    for i, c in enumerate(d.get("constraints", [])):
        t = _check_keys(c, CONSTRAINT_KEYS, f"{where}: constraints[{i}]")
        constraints.append(constraint_from_dict(t, f"{where}: constraints[{i}]"))
    objectives = d.get("objectives", ["std_Tg", "std_Tf"])
    if not isinstance(objectives, list):
        raise InputError("objectives", objectives, "a list of measure names", where=where)
    designs = {}
    if "designs" in d:
        if not isinstance(d["designs"], Mapping):
            raise InputError("designs", d["designs"], "tables [designs.NAME]", where=where)
        for dn, dv in d["designs"].items():
            if not isinstance(dv, Mapping):
                raise InputError(f"designs.{dn}", dv, "a table of variable values", where=where)
            designs[dn] = {k: _num(x, f"designs.{dn}.{k}", where) for k, x in dv.items()}
    params = {k: _num(v, f"parameters.{k}", where)
              for k, v in _check_keys(d.get("parameters", {}), model.parameter_names,
                                      f"{where}: parameters").items()}
    if "nominal" not in designs and variables and all(v.nominal is not None
                                                       for v in variables):
        designs = {"nominal": {v.name: float(v.nominal) for v in variables}, **designs}
    if "scenario" in d and not isinstance(d["scenario"], Mapping):
        raise InputError("scenario", d["scenario"], "a table [scenario]", where=where)
    spec = ProblemSpec(
        name=name, model_name=model.name, kind=_str(d["kind"], "kind", where),
        variables=tuple(variables), model=model, objectives=tuple(objectives),
        scenario=Scenario.from_dict(d.get("scenario", {}), where=f"{where}: scenario"),
        speed=None if "speed" not in d else _num(d["speed"], "speed", where),
        speeds=None if "speeds" not in d else parse_speeds(d["speeds"], where),
        quadrature=_str(d.get("quadrature", "trapezoid"), "quadrature", where),
        solver=_str(d.get("solver", "exact" if model.is_linear else "compiled"), "solver",
                    where),
        parameters=params, constraints=tuple(constraints), designs=designs,
        robust=None if "robust" not in d else parse_robust(d["robust"], model, len(objectives),
                                                           where),
        description=str(d.get("description", "")), source=where,
        files=tuple(f for f in (where if base is not None else None, model_file) if f))
    validate(spec, where)
    return spec


def _model(value: Any, where: str, base: Path | None) -> tuple[Drivetrain, str | None]:
    """``model = "name"`` (a registered model), an inline ``[model]`` network table, or
    ``model = "file.toml"``: the ``[model]`` table of another TOML file (relative to this
    problem file's folder; e.g. another problem file with an inline network). Returns the
    network and the model file read, if any."""
    if isinstance(value, Mapping):
        return from_dict(value, where=where), None
    if not isinstance(value, str) or not value:
        raise InputError("model", value, "a registered model name, a [model] table or the "
                         "path of a TOML file with a [model] table", where=where)
    if value.endswith(".toml"):
        path = (base or Path.cwd()) / value
        if not path.is_file():
            raise InputError("model", value, f"an existing TOML file with a [model] table "
                             f"(looked for {path})", where=where)
        data = read_toml(path, "model file")
        if not isinstance(data.get("model"), Mapping):
            raise InputError("model", value, "a TOML file with a [model] table (the network)",
                             where=where)
        return from_dict(data["model"], where=str(path)), str(path)
    if value not in model_names():
        raise unknown_name("model", value, model_names(), where=where)
    return get_model(value), None


def constraint_from_dict(t: Mapping[str, Any], where: str) -> Constraint:
    """A :class:`Constraint` from a table ``{name, sum | measure, max, min}``."""
    t = _check_keys(t, CONSTRAINT_KEYS, where)
    if "name" not in t:
        raise InputError("name", None, "a constraint name", where=where)
    s = t.get("sum", [])
    if not isinstance(s, list) or not all(isinstance(x, str) for x in s):
        raise InputError("sum", s, "a list of variable names", where=where)
    return Constraint(
        name=_str(t["name"], "name", where), sum=tuple(s),
        measure=None if "measure" not in t else _str(t["measure"], "measure", where),
        max=None if "max" not in t else _num(t["max"], "max", where),
        min=None if "min" not in t else _num(t["min"], "min", where),
        unit=str(t.get("unit", "")),
        statistic=None if "statistic" not in t else _str(t["statistic"], "statistic", where))


def read_toml(path: Path, what: str = "problem file") -> dict[str, Any]:
    """A TOML file as data, with one clear :class:`InputError` for an unreadable, non-UTF-8,
    empty or invalid file (a UTF-8 byte-order mark is accepted)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(what, str(path), f"a readable file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(what, str(path), f"a UTF-8 text file (byte {exc.start} is not "
                         "UTF-8)") from None
    if not text.strip():
        raise InputError(what, str(path), "a non-empty TOML file")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("TOML", str(exc), "valid TOML", where=str(path)) from None


#: Problem files already read by :func:`load_spec` while :func:`reading_once` is active, by
#: resolved path (``None``: every call reads the file).
_read_once: dict[Path, ProblemSpec] | None = None


@contextlib.contextmanager
def reading_once() -> Iterator[None]:
    """Within this block :func:`load_spec` reads and validates each problem file once.

    For one pass over many configs that name the same files (validating the paper's 13
    configs read 11 problem files 141 times). The files are taken as they were at their first
    read: outside the block every call reads the file again, so an edit between two runs is
    always seen. Re-entrant: an inner block shares the outer one's files.
    """
    global _read_once
    if _read_once is not None:
        yield
        return
    _read_once = {}
    try:
        yield
    finally:
        _read_once = None


def load_spec(path: Path) -> ProblemSpec:
    """Read and validate a problem file (once per file within :func:`reading_once`)."""
    if _read_once is None:
        return parse(read_toml(path), str(path), base=path.parent)
    key = path.resolve()
    if key not in _read_once:
        _read_once[key] = parse(read_toml(path), str(path), base=path.parent)
    return _read_once[key]
