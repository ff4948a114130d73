"""Absorber design problems: problem files -> pymoo Problems (:func:`load_problem`).

Problem files are TOML (:mod:`.spec`). A problem given by path is read from that file; a
problem given by name is looked up in the folders of the ``TVAOPT_PROBLEMS`` environment
variable (``os.pathsep``-separated), then among the problem files that ship inside the package
(``tvaopt/problem_files``, the repository's ``problems/`` folder), so a plain ``pip install``
finds them from any working directory.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from tvaopt._validate import check_number, check_speed_value, is_number
from tvaopt.errors import InputError, pop_options
from tvaopt.problems.absorber import FAILED_OBJECTIVE, AbsorberProblem
from tvaopt.problems.robust import parse_robust
from tvaopt.problems.spec import (
    ProblemSpec,
    Variable,
    constraint_from_dict,
    load_spec,
    parse_speeds,
)
from tvaopt.scenario import Scenario

__all__ = ["FAILED_OBJECTIVE", "OVERRIDES", "AbsorberProblem", "ProblemSpec", "list_problems",
           "load_problem", "package_problem_dir", "problem_dirs", "problem_source",
           "resolve_problem_path"]

OVERRIDES = ("speed", "speeds", "objectives", "response", "t_end", "t_start", "solver",
             "bounds", "constraints", "solver_options", "elementwise_runner", "scenario",
             "quadrature", "parameters", "robust")


def package_problem_dir() -> Path:
    """The folder of the problem files shipped inside the package."""
    return Path(str(resources.files("tvaopt") / "problem_files"))


def problem_dirs() -> list[Path]:
    """Folders searched for problem files by name, in order: ``TVAOPT_PROBLEMS``, then the
    package's own."""
    dirs = [Path(p) for p in os.environ.get("TVAOPT_PROBLEMS", "").split(os.pathsep) if p]
    return [*dirs, package_problem_dir()]


def list_problems() -> dict[str, Path]:
    """Problem names and files in the search path (first found wins)."""
    found: dict[str, Path] = {}
    for d in problem_dirs():
        if d.is_dir():
            for f in sorted(d.glob("*.toml")):
                found.setdefault(f.stem, f)
    return found


def problem_source(path: Path) -> str:
    """Where a problem file comes from: ``"package"``, ``"TVAOPT_PROBLEMS"`` or ``"path"``."""
    resolved = path.resolve()
    if resolved.parent == package_problem_dir().resolve():
        return "package"
    env = [Path(p).resolve() for p in os.environ.get("TVAOPT_PROBLEMS", "").split(os.pathsep)
           if p]
    return "TVAOPT_PROBLEMS" if resolved.parent in env else "path"


def resolve_problem_path(name_or_path: str | os.PathLike[str]) -> Path:
    """The file of a problem given by name or path (an explicit path wins)."""
    if not isinstance(name_or_path, str | os.PathLike):
        raise InputError("problem", name_or_path, "a problem name or the path of a .toml "
                         "problem file")
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists() or os.sep in str(name_or_path):
        if not p.is_file():
            raise InputError("problem file", str(p), "an existing .toml file")
        return p
    known = list_problems()
    if str(name_or_path) not in known:
        raise InputError("problem", str(name_or_path), "a problem file path or one of "
                         + ", ".join(sorted(known)))
    return known[str(name_or_path)]


def load_problem(name_or_path: str | os.PathLike[str] | ProblemSpec, **overrides: Any
                 ) -> AbsorberProblem:
    """A pymoo Problem for an absorber design problem.

    Parameters
    ----------
    name_or_path : str, path or ProblemSpec
        ``"dmf"``, ``"dmf_tmd"``, ``"dmf_range"``, ``"dmf_tmd_range"``, or a problem file.
    **overrides
        ``speed`` [rpm] (prescribed-speed problems; required when the file gives none),
        ``speeds`` (range problems: a list or ``{start, stop, step}``), ``objectives`` (any
        measure names), ``response`` ("transient" | "steady"), ``t_end``, ``t_start`` [s],
        ``scenario`` (a table of :class:`~tvaopt.scenario.Scenario` fields), ``solver``
        ("exact" | "compiled" | "ivp" | "steady"), ``solver_options`` (e.g. rtol),
        ``elementwise_runner`` (pymoo runner for the ivp path), ``bounds``
        (``{name: (lower, upper)}``), ``constraints`` (list of ``{name, sum | measure, max,
        min, statistic}``, added to the file's), ``parameters`` (fixed model parameters),
        ``quadrature``, ``robust`` (a ``[robust]`` table of :mod:`tvaopt.problems.robust`,
        replacing the file's; ``False`` removes it).

    Returns
    -------
    AbsorberProblem
    """
    opts = dict(overrides)
    pop_options(opts, OVERRIDES, where="load_problem")
    if isinstance(name_or_path, ProblemSpec):
        spec = name_or_path
    else:
        spec = load_spec(resolve_problem_path(name_or_path))
    where = f"{spec.name} overrides"
    changes: dict[str, Any] = {}
    if "speed" in opts:
        changes["speed"] = _speed(opts["speed"], where)
    if "speeds" in opts:
        changes["speeds"] = parse_speeds(opts["speeds"], where)
    if "objectives" in opts:
        obj = opts["objectives"]
        if isinstance(obj, str) or not isinstance(obj, Sequence):
            raise InputError("objectives", obj, "a list of measure names", where=where)
        changes["objectives"] = tuple(obj)
    scen = spec.scenario.to_dict()
    if "scenario" in opts:
        if not isinstance(opts["scenario"], Mapping):
            raise InputError("scenario", opts["scenario"], "a table of scenario fields",
                             where=where)
        scen.update(opts["scenario"])
    for k in ("response", "t_end", "t_start"):
        if k in opts:
            scen[k] = opts[k]
    changes["scenario"] = Scenario.from_dict(scen, where=f"{where}: scenario")
    for k in ("solver", "quadrature"):
        if k in opts:
            changes[k] = opts[k]
    if "parameters" in opts:
        if not isinstance(opts["parameters"], Mapping):
            raise InputError("parameters", opts["parameters"], "a table {name = value}",
                             where=where)
        changes["parameters"] = {**spec.parameters, **opts["parameters"]}
    if "robust" in opts:
        rob = opts["robust"]
        n_obj = len(changes.get("objectives", spec.objectives))
        changes["robust"] = None if rob is False else parse_robust(rob, spec.model, n_obj, where)
    if "bounds" in opts:
        changes["variables"] = _bounds(spec, opts["bounds"], where)
    if "constraints" in opts:
        extra = opts["constraints"]
        if not isinstance(extra, Sequence) or isinstance(extra, str):
            raise InputError("constraints", extra, "a list of constraint tables", where=where)
        changes["constraints"] = spec.constraints + tuple(
            constraint_from_dict(c, f"{where}: constraints[{i}]") for i, c in enumerate(extra))
    spec = spec.with_overrides(where, **changes)
    if spec.kind == "prescribed" and spec.speed is None:
        raise InputError("speed", None, "an engine speed [rpm] for the prescribed-speed problem "
                         f"{spec.name!r}, e.g. load_problem({spec.name!r}, speed=1400)")
    return AbsorberProblem(spec, solver_options=_solver_options(opts.get("solver_options"),
                                                                spec.solver, where),
                           elementwise_runner=opts.get("elementwise_runner"))


def _speed(value: Any, where: str) -> float:
    return check_speed_value(value, "speed", where=where)


SOLVER_OPTIONS = {"ivp": ("method", "rtol", "atol", "max_step"),
                  "compiled": ("rtol", "atol", "max_step", "max_steps")}
"""Options a problem passes to its solver (the closed-form solvers take none; the failure
policy ``errors`` is the problem's own, :mod:`tvaopt.problems.absorber`)."""


def _solver_options(options: Any, solver: str, where: str) -> dict[str, Any]:
    """Check ``solver_options`` now, with the solver's own rules, so a bad value fails at
    load time rather than at the first evaluation."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise InputError("solver_options", options, "a table of solver options", where=where)
    opts = dict(options)
    allowed = SOLVER_OPTIONS.get(solver, ())
    extra = sorted(set(opts) - set(allowed))
    if extra:
        raise InputError(f"solver_options.{extra[0]}", opts[extra[0]],
                         f"an option of solver {solver!r}: " + (", ".join(allowed) or "none "
                         "(only solvers 'ivp' and 'compiled' take options)"), where=where)
    if solver == "compiled":
        from tvaopt.solvers import compiled as c
        try:
            c.check_options(opts.get("rtol", c.DEFAULT_RTOL), opts.get("atol", c.DEFAULT_ATOL),
                          opts.get("max_step", np.inf), opts.get("max_steps", c.DEFAULT_MAX_STEPS))
        except InputError as exc:
            raise InputError(f"solver_options.{exc.field}", exc.value, exc.allowed,
                             where=where) from None
    if solver == "ivp":
        from tvaopt.solvers.ivp import METHODS
        if "method" in opts and opts["method"] not in METHODS:
            raise InputError("solver_options.method", opts["method"],
                             "one of " + ", ".join(METHODS), where=where)
        for key in ("rtol", "atol"):
            if key in opts:
                check_number(opts[key], f"solver_options.{key}", positive=True, where=where)
        if "max_step" in opts and not (is_number(opts["max_step"]) and opts["max_step"] > 0):
            raise InputError("solver_options.max_step", opts["max_step"], "a number > 0 [s] "
                             "(inf: no limit)", where=where)
    return opts


def _bounds(spec: ProblemSpec, bounds: Any, where: str) -> tuple[Variable, ...]:
    if not isinstance(bounds, Mapping):
        raise InputError("bounds", bounds, "{variable: (lower, upper)}", where=where)
    names = spec.var_names
    for k in bounds:
        if k not in names:
            raise InputError("bounds", k, "one of " + ", ".join(names), where=where)
    out = []
    for v in spec.variables:
        if v.name in bounds:
            b = bounds[v.name]
            if isinstance(b, str) or not isinstance(b, Sequence) or len(b) != 2 \
                    or not all(is_number(x) and np.isfinite(float(x)) for x in b):
                raise InputError(f"bounds.{v.name}", b, "(lower, upper): two finite numbers "
                                 f"[{v.unit}]", where=where)
            v = Variable(v.name, v.unit, float(b[0]), float(b[1]), v.nominal, v.description)
        out.append(v)
    return tuple(out)
