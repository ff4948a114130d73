"""Design references in study configs, resolved to variable values.

A design is given as

* ``"nominal"``: a named design of the study's problem file (Eqs. 40-43, 47-49, Tables 2, 4);
* ``{design = "eq49_min_F1", problem = "dmf_tmd_range", label = "..."}``: a named design of
  another problem (its model is used for that curve);
* ``{values = {k1 = 1.1e4, ...}, label = "..."}``: explicit values;
* ``{from = "dmf_range_pareto", best = "std_Tg", speed = 800, seed = 1, label = "..."}``: the
  design of an earlier ``pareto`` study's front that minimises an objective (``speed`` for
  prescribed-speed fronts; ``seed`` optional: the best over the seeds).

Any of them may add ``set = {T_fr = 15.0, ...}``: values of variables that the design lacks
or that replace its own, e.g. the linear DMF's optimum (k1, c1, Jp, Js) re-scored in the
arc-spring DMF with given friction, stages and stops (``problem = "dmf_arc_spring_range"``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from tvaopt._validate import check_number, check_speed_value
from tvaopt.errors import InputError
from tvaopt.io import read_json, read_pareto
from tvaopt.problems import load_problem, resolve_problem_path
from tvaopt.studies.config import Checker
from tvaopt.studies.references import Reference
from tvaopt.studies.schema import Computed, Key, names

REF_SCHEMA = (
    Key("design", "string", Computed("one of design, values, from"),
        "a named design of the problem file"),
    Key("problem", "string", Computed("the study's problem"), "the problem of that design"),
    Key("label", "string", Computed("the design's name"), "legend and column label"),
    Key("values", "table {variable = value}", Computed("one of design, values, from"),
        "explicit values [the variables' units]"),
    Key("from", "string", Computed("one of design, values, from"),
        "an earlier pareto study, whose front gives the design"),
    Key("best", "string", Computed("with from: required"), "the objective it minimises"),
    Key("speed", "number > 0 [rpm]", Computed("each speed's own front"),
        "the front of that speed (prescribed-speed studies)"),
    Key("seed", "integer >= 0", Computed("the best over the seeds"), "the front of that seed"),
    Key("set", "table {variable = value}", Computed("nothing set"),
        "values of variables the design lacks or that replace its own [their units]"),
)
"""Keys of a design reference table."""
REF_KEYS = names(REF_SCHEMA)


@dataclass(frozen=True)
class DesignRef:
    """A parsed design reference (see the module docstring)."""

    label: str
    problem: str | None = None
    design: str | None = None
    values: Mapping[str, float] | None = None
    from_study: str | None = None
    best: str | None = None
    speed: float | None = None
    seed: int | None = None
    set_values: Mapping[str, float] | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> DesignRef:
        """Inverse of :meth:`to_dict` (resolved configs store references this way)."""
        return cls(**{k: v for k, v in d.items() if k in cls.__dataclass_fields__})

    def completed(self, values: Mapping[str, float]) -> dict[str, float]:
        """``values`` with this reference's ``set`` values added (they win)."""
        return {**values, **(self.set_values or {})}

    def to_dict(self) -> dict[str, Any]:
        d = {"label": self.label}
        for k in ("problem", "design", "from_study", "best", "speed", "seed"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k)
        if self.values is not None:
            d["values"] = dict(self.values)
        if self.set_values is not None:
            d["set_values"] = dict(self.set_values)
        return d


def parse_ref(value: Any, where: str, key: str) -> DesignRef:
    """Validate one design reference."""
    if isinstance(value, str):
        return DesignRef(label=value, design=value)
    ck = Checker(value, where, prefix=f"{key}.", schema=REF_SCHEMA)
    label = ck.str("label", None)
    problem = ck.str("problem", None)
    if problem is not None:
        resolve_problem_path(problem)
    kinds = [k for k in ("design", "values", "from") if ck.has(k)]
    if len(kinds) != 1:
        raise InputError(key, dict(value), "exactly one of design = NAME, values = {...} or "
                         "from = STUDY", where=where)
    if kinds[0] == "design":
        name = ck.str("design")
        ref = DesignRef(label=label or name, problem=problem, design=name)
    elif kinds[0] == "values":
        vals = ck.table("values")
        for k, v in vals.items():
            check_number(v, f"{key}.values.{k}", where=where)
        ref = DesignRef(label=label or "design", problem=problem,
                        values={k: float(v) for k, v in vals.items()})
    else:
        study = ck.str("from")
        best = ck.str("best")
        speed = ck.raw("speed", None)
        if speed is not None:
            check_speed_value(speed, f"{key}.speed", where=where)
        seed = ck.num("seed", None, integer=True, minimum=0)
        ref = DesignRef(label=label or f"{study} min {best}", problem=problem,
                        from_study=study, best=best,
                        speed=None if speed is None else float(speed), seed=seed)
    if ck.has("set"):
        extra = ck.table("set")
        for k, v in extra.items():
            check_number(v, f"{key}.set.{k}", where=where)
        ref = replace(ref, set_values={k: float(v) for k, v in extra.items()})
    ck.finish(REF_KEYS)
    return ref


def check_design_values(values: Mapping[str, float], var_names: list[str], field: str,
                        where: str | None = None) -> None:
    """Every variable given once and nothing else: an unknown name, or every missing variable
    at once, is one :class:`~tvaopt.errors.InputError`."""
    unknown = [k for k in values if k not in var_names]
    if unknown:
        raise InputError(field, unknown[0] if len(unknown) == 1 else unknown,
                         "design variables of the problem: " + ", ".join(var_names),
                         where=where)
    missing = [k for k in var_names if k not in values]
    if missing:
        raise InputError(field, dict(values), "a value for every variable; missing: "
                         + ", ".join(missing), where=where)


def check_named(ref: DesignRef, default_problem: str, where: str, key: str) -> None:
    """Check a named design exists, or explicit values fit, before anything runs."""
    name = ref.problem or default_problem
    p = load_any_speed(name)
    for k in ref.set_values or {}:
        if k not in p.var_names:
            raise InputError(f"{key}.set", k, "design variables of the problem "
                             f"{p.name}: " + ", ".join(p.var_names), where=where)
    if ref.design is None and ref.values is None:
        return
    if ref.design is not None and ref.design not in p.named_designs:
        raise InputError(key, ref.design, "a named design of problem "
                         f"{p.name}: " + ", ".join(p.named_designs), where=where)
    if ref.values is not None:
        values = ref.completed(ref.values)
        check_design_values(values, p.var_names, f"{key}.values", where)
        try:  # a physical design: stiffness and damping >= 0, inertias > 0
            p.model.resolve(p.decode(p.design_vector(values)[None]))
        except InputError as exc:
            raise InputError(f"{key}.values.{exc.field}", exc.value, exc.allowed,
                             where=where) from None


def design_references(refs: list[DesignRef], key: str, *, speeds: tuple[float, ...] = (),
                      measures: tuple[str, ...] = (), signals: tuple[str, ...] = (),
                      var_names: tuple[str, ...] | None = None) -> list[Reference]:
    """The :class:`~tvaopt.studies.references.Reference` of each ``from`` design of a list
    (``key[i]``). ``speeds``: the speeds at which a reference without its own speed is read
    (designs optimised per speed); ``var_names``: the variables the designs are evaluated
    with, when not on the referenced study's own problem."""
    out = []
    for i, r in enumerate(refs):
        if r.from_study is None:
            continue
        named = var_names
        if named is None and r.problem is not None:
            named = tuple(load_any_speed(r.problem).var_names)
        if named is not None and r.set_values:  # the front gives the others
            named = tuple(v for v in named if v not in r.set_values)
        out.append(Reference(f"{key}[{i}].from" if key != "design" else "design.from",
                             r.from_study, best=r.best,
                             speeds=(r.speed,) if r.speed is not None else speeds,
                             seed=r.seed, var_names=named, measures=measures,
                             signals=signals))
    return out


def load_any_speed(problem: str, options: Mapping[str, Any] | None = None) -> Any:
    """Load a problem for its model, scenario, names, bounds and designs.

    Prescribed-speed problems need a speed to load; a placeholder is given when the file
    has none (callers that evaluate pass their speeds to the solver themselves).
    """
    from tvaopt.problems.spec import load_spec
    spec = load_spec(resolve_problem_path(problem))
    stub = {"speed": 1000.0} if spec.kind == "prescribed" and spec.speed is None else {}
    return load_problem(problem, **{**stub, **(options or {})})


def resolve(ref: DesignRef, default_problem: str, out_dir: Path) -> tuple[str, dict[str, float]]:
    """The problem name and the variable values of a design reference (with its ``set``
    values).

    ``from`` references read the earlier study's outputs under ``out_dir``.
    """
    problem, values = _resolve(ref, default_problem, out_dir)
    return problem, ref.completed(values)


def _resolve(ref: DesignRef, default_problem: str, out_dir: Path
             ) -> tuple[str, dict[str, float]]:
    problem = ref.problem or default_problem
    if ref.values is not None:
        return problem, dict(ref.values)
    if ref.design is not None:
        p = load_any_speed(problem)
        return problem, {k: float(v) for k, v in p.named_designs[ref.design].items()}
    index_path = out_dir / str(ref.from_study) / "fronts.json"
    if not index_path.is_file():
        raise InputError("from", ref.from_study, f"a finished pareto study (no {index_path})")
    index = read_json(index_path)
    rows = [r for r in index["fronts"]
            if (ref.speed is None or r.get("speed") is None or
                np.isclose(r["speed"], ref.speed))
            and (ref.seed is None or r["seed"] == ref.seed)]
    if not rows:
        raise InputError("from", ref.to_dict(), "a speed/seed present in study "
                         f"{ref.from_study}: " + ", ".join(
                             f"speed {r.get('speed')} seed {r['seed']}" for r in index["fronts"]))
    best_val, best_design = np.inf, None
    for r in rows:
        front = read_pareto(out_dir / str(ref.from_study) / r["file"])
        if ref.best not in front.objective_names:
            raise InputError("best", ref.best, "an objective of that front: "
                             + ", ".join(front.objective_names))
        if len(front) == 0:  # no feasible design on this front (see its fronts.json note)
            continue
        j = front.objective_names.index(str(ref.best))
        v = float(front.F[:, j].min())
        if v < best_val:
            best_val, best_design = v, front.best(str(ref.best))
    if best_design is None:
        raise InputError("from", ref.to_dict(), f"a front with at least one feasible design: "
                         f"every front of study {ref.from_study} read here is empty ("
                         + ", ".join(r["file"] for r in rows) + ")")
    return index.get("problem", problem) if ref.problem is None else problem, best_design
