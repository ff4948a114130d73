"""Pieces shared by the study kinds: problem options, speeds, design lists."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from tvaopt._validate import check_speed_value
from tvaopt.errors import InputError
from tvaopt.measures import parse_measure
from tvaopt.problems import AbsorberProblem, load_problem, resolve_problem_path
from tvaopt.problems.spec import load_spec, parse_speeds
from tvaopt.solvers import evaluate
from tvaopt.studies.config import Checker
from tvaopt.studies.designs import REF_SCHEMA, DesignRef, check_named, parse_ref, resolve
from tvaopt.studies.schema import REQUIRED, Computed, Key, names

PROBLEM_OPTIONS = (
    Key("objectives", "list of measure names", Computed("the problem file's"),
        "objectives, e.g. [\"std_Tg\", \"ptp_twist\"] (tvaopt list shows the measures)"),
    Key("response", "\"transient\" | \"steady\"", Computed("the problem file's"),
        "start-up from static equilibrium, or the periodic steady state"),
    Key("t_end", "number > 0 [s]", Computed("the problem file's"), "end of the window"),
    Key("t_start", "number >= 0 [s]", Computed("the problem file's"), "start of the window"),
    Key("solver", "\"exact\" | \"compiled\" | \"ivp\" | \"steady\"", Computed("the problem file's"),
        "the solver"),
    Key("bounds", "table {variable = [lower, upper]}", Computed("the problem file's"),
        "bounds of design variables [their units]"),
    Key("constraints", "list of tables {name, sum | measure, max, min}", Computed("none"),
        "constraints added to the file's (e.g. {name = \"inertia\", sum = [\"Jp\", \"Js\"], "
        "max = 2.7})"),
    Key("solver_options", "table", Computed("{}"), "ivp options: method, rtol, atol, max_step"),
    Key("scenario", "table of scenario fields", Computed("the problem file's"),
        "engine excitation, drive, response, window, sample_rate"),
    Key("quadrature", "string", Computed("the problem file's"),
        "speed-integral rule of range problems (Eq. 44)"),
    Key("parameters", "table {name = value}", Computed("the problem file's"),
        "fixed model parameters, e.g. {kv = 6e4} [their units]"),
    Key("speeds", "list of speeds [rpm] or {start, stop, step}", Computed("the problem file's"),
        "speed grid of range problems"),
    Key("robust", "table {scatter, nodes, objectives}", Computed("the problem file's"),
        "robust design: scatter of parameters and a statistic per objective (see "
        "tvaopt.problems.robust), e.g. {scatter = {k1 = \"5%\"}, objectives = \"mean+2std\"}"),
)
"""The ``[problem_options]`` table: :func:`tvaopt.load_problem` overrides."""
PROBLEM_OPTION_KEYS = names(PROBLEM_OPTIONS)
PROBLEM = Key("problem", "string", REQUIRED, "problem name or file (tvaopt list shows the names)")
PROBLEM_OPTIONS_KEY = Key("problem_options", "table", {}, "load_problem overrides",
                          children=PROBLEM_OPTIONS)
DESIGNS = Key("designs", "list of design references", REQUIRED,
              "\"nominal\" (a named design), {design, problem}, {values = {...}} or "
              "{from = STUDY, best = OBJECTIVE, speed, seed}", children=REF_SCHEMA)


@dataclass(frozen=True)
class Task:
    """One independent unit of work: ``func(*args)``, picklable (runs in any process)."""

    func: Callable[..., Any]
    args: tuple[Any, ...]
    label: str
    total: int | None = None
    """Work units for a progress bar (evaluations of an optimisation run)."""


def problem_and_options(ck: Checker) -> tuple[str, dict[str, Any]]:
    """``problem = NAME`` and the optional ``[problem_options]`` table (load_problem
    overrides), checked by loading the problem once."""
    name = ck.str("problem")
    try:
        resolve_problem_path(name)
    except InputError as exc:
        raise InputError("problem", name, exc.allowed, where=ck.where) from None
    opts = ck.table("problem_options")
    for k in opts:
        if k not in PROBLEM_OPTION_KEYS:
            raise InputError("problem_options", k, "one of " + ", ".join(PROBLEM_OPTION_KEYS),
                             where=ck.where)
    return name, opts


def problem_kind(name: str) -> str:
    """``"prescribed"`` or ``"range"``."""
    return load_spec(resolve_problem_path(name)).kind


def check_problem(name: str, opts: dict[str, Any], speed: float | None, where: str
                  ) -> AbsorberProblem:
    """Load the problem as the study will, turning its errors into config errors."""
    try:
        return build_problem(name, opts, speed)
    except InputError as exc:
        raise InputError(f"problem_options.{exc.field}", exc.value, exc.allowed,
                         where=where) from None


def check_any_speed(name: str, opts: dict[str, Any], where: str) -> AbsorberProblem:
    """:func:`check_problem` for the kinds that load their problem for its model, designs and
    scenario and give the speeds to the solver themselves (sweep, timeseries, modal)."""
    from tvaopt.studies.designs import load_any_speed
    try:
        return load_any_speed(name, opts)
    except InputError as exc:
        raise InputError(f"problem_options.{exc.field}", exc.value, exc.allowed,
                         where=where) from None


def build_problem(name: str, opts: dict[str, Any], speed: float | None) -> AbsorberProblem:
    """The problem of a study (``speed`` for prescribed-speed problems)."""
    kw = dict(opts)
    if speed is not None:
        kw["speed"] = speed
    return load_problem(name, **kw)


def speeds(ck: Checker, key: str = "speeds", default: Any = ...) -> list[float] | None:
    """A list of speeds [rpm] or ``{start, stop, step}`` (default: the schema's)."""
    v = ck.raw(key, default)
    if v is None:
        return None
    if isinstance(v, list) and len(v) == 1:
        try:
            return [check_speed_value(v[0], key)]
        except InputError as exc:
            raise InputError(key, v, exc.allowed, where=ck.where) from None
    try:
        return list(parse_speeds(v, ck.where, key))
    except InputError as exc:
        raise InputError(key, v, exc.allowed, where=ck.where) from None


def check_responds(p: AbsorberProblem, designs: list[tuple[str, Any]], speeds_rpm: Any,
                   where: str, *, problem: str | None = None,
                   opts: dict[str, Any] | None = None) -> None:
    """Each design ``(label, values)`` of ``p`` must have a response at every speed [rpm]:
    evaluated now (one batch, the std of the first objective's signal) with the problem's
    solver (closed-form or ``compiled``), so a design without one (no static equilibrium, an
    undamped resonance, a defective eigenbasis, an eigenvalue spread the closed form cannot
    resolve, e.g. ``parameters = {kv = 0}``; a step-size collapse of the compiled
    integrator) is a config error here, not a failure after the study computed. With solver
    ``ivp`` nothing is evaluated (too slow for validation): such a failure is a numerical
    failure of the run.

    With ``problem`` (a pareto study's nominal design) the error names the problem and its
    options, which are then the cause; otherwise the design ``label``."""
    if p.spec.solver == "ivp" or not designs:
        return
    X = np.array([p.design_vector(v) for _, v in designs])
    signal = parse_measure(p.objective_measures[0], p.model).signal
    _, ok = evaluate(p.model, p.decode(X), speeds_rpm, [f"std_{signal}"],
                     scenario=p.spec.scenario, solver=p.spec.solver, errors="nan",
                     **p.solver_options)
    if ok.all():
        return
    label = designs[int(np.flatnonzero(~ok)[0])][0]
    why = (f"{p.spec.solver} solver: no trusted response: no static equilibrium, an undamped "
           "resonance, a defective eigenbasis, eigenvalues spread too far for the closed "
           "form, or a failed integration")
    if problem is not None:
        opts = opts or {}
        field, value = (("problem_options.parameters", opts["parameters"]) if "parameters"
                        in opts else ("problem_options", opts) if opts else ("problem", problem))
        raise InputError(field, value, f"a problem whose {label} design has a response at "
                         f"every speed of the study ({why})", where=where)
    raise InputError("designs", label, f"a design with a response at every speed of the study "
                     f"({why})", where=where)


def probe_designs(refs: list[DesignRef], problem: str, opts: dict[str, Any], speeds_rpm: Any,
                  where: str) -> None:
    """:func:`check_responds` for the named and explicit designs of a list (``from`` designs
    are checked when read), each on its own problem."""
    from tvaopt.studies.designs import load_any_speed
    groups: dict[str, list[DesignRef]] = {}
    for r in refs:
        if r.from_study is None:
            groups.setdefault(r.problem or problem, []).append(r)
    for name, group in groups.items():
        p = load_any_speed(name, opts if name == problem else {})
        check_responds(p, [(r.label, r.completed(r.values if r.values is not None else
                                                  p.named_designs[str(r.design)]))
                           for r in group], speeds_rpm, where)


def designs(ck: Checker, problem: str, key: str = "designs") -> list[DesignRef]:
    """A non-empty list of design references, named ones checked now."""
    raw = ck.list(key)
    refs = [parse_ref(r, ck.where, f"{key}[{i}]") for i, r in enumerate(raw)]
    for i, r in enumerate(refs):
        check_named(r, problem, ck.where, f"{key}[{i}]")
    labels = [r.label for r in refs]
    if len(set(labels)) != len(labels):
        raise InputError(key, labels, "designs with distinct labels", where=ck.where)
    return refs


def speed_tag(speed: float | None) -> str:
    """File-name tag of a speed."""
    return "range" if speed is None else f"{speed:g}rpm"


def rel(path: Path, root: Path) -> str:
    """Path relative to the study folder, POSIX style."""
    return path.relative_to(root).as_posix()


def resolved_designs(data: dict[str, Any], out_root: Path, speed: float | None = None
                     ) -> list[tuple[DesignRef, str, dict[str, Any], dict[str, float]]]:
    """``(ref, problem, problem_options, values)`` for each design of a study's ``designs``.

    A design of another problem gets that problem's defaults (not this study's options).
    ``speed`` fills in ``from`` references that give none (designs optimised per speed).
    """
    out = []
    for ref_d in data["designs"]:
        ref = DesignRef.from_dict(ref_d)
        if speed is not None and ref.from_study is not None and ref.speed is None:
            ref = replace(ref, speed=speed)
        problem, values = resolve(ref, data["problem"], out_root)
        opts = data["problem_options"] if problem == data["problem"] else {}
        out.append((ref, problem, opts, values))
    return out
