"""Read and validate study configs: the one validation pass of ``tvaopt validate`` and
``tvaopt run``.

Each config is checked by its kind's ``validate`` function (keys, values, problems, designs,
sizes, solver options, optimiser), then the references between studies are checked at once
(:mod:`tvaopt.studies.references`) and the studies are ordered so that each runs after the
ones it reads. Nothing is computed beyond what a check needs (loading problems, evaluating a
named design with a closed-form solver).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from tvaopt.errors import InputError, unknown_name
from tvaopt.problems.spec import reading_once
from tvaopt.studies.config import (
    COMMON_KEYS,
    CONFIG_VERSION,
    Checker,
    StudyConfig,
    check_study_name,
    config_files,
    read_toml,
)
from tvaopt.studies.kinds import KINDS, kind_module
from tvaopt.studies.references import Reference, check_references
from tvaopt.studies.schema import COMMON


def load_config(path: str | Path) -> StudyConfig:
    """Read and validate one study config (nothing is computed)."""
    path = Path(path)
    data = read_toml(path)
    where = str(path)
    if "version" not in data:
        raise InputError("version", None, f"version = {CONFIG_VERSION} (required)", where=where)
    version = data["version"]
    if isinstance(version, bool) or not isinstance(version, int) or version != CONFIG_VERSION:
        raise InputError("version", version, f"the integer {CONFIG_VERSION}", where=where)
    if "kind" not in data:
        raise InputError("kind", None, "one of " + ", ".join(KINDS), where=where)
    kind = data["kind"]
    if not isinstance(kind, str) or kind not in KINDS:
        raise unknown_name("kind", kind, KINDS, where=where)
    mod = kind_module(kind)
    Checker(data, where, schema=COMMON + mod.SCHEMA)  # unknown keys first, before missing ones
    ck = Checker({k: v for k, v in data.items() if k not in COMMON_KEYS}, where,
                 schema=mod.SCHEMA)
    name = check_study_name(data.get("name", path.stem), where)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise InputError("description", description, "a string", where=where)
    report = Checker(data.get("report", {}), where, prefix="report.",
                     schema=COMMON[-1].children)
    paper = report.str("paper", None)
    from tvaopt.studies.report import PAPER_RESULTS
    if paper in PAPER_RESULTS and kind != "pareto":
        raise InputError("report.paper", paper, f"a pareto study for {paper!r} (the report reads "
                         "its best designs); any other text for other kinds", where=where)
    body, deps = mod.validate(ck)
    refs = tuple(d if isinstance(d, Reference) else Reference("from", d) for d in deps)
    return StudyConfig(name=name, kind=kind, path=where, data=body, description=description,
                       report=dict(report.t), depends_on=tuple(dict.fromkeys(
                           r.study for r in refs)), references=refs)


def _check_names(configs: Sequence[StudyConfig]) -> dict[str, StudyConfig]:
    by_name: dict[str, StudyConfig] = {}
    for c in configs:
        if c.name in by_name:
            raise InputError("name", c.name, f"a study name not already used by "
                             f"{by_name[c.name].path}", where=c.path)
        # study folders must stay distinct on case-insensitive file systems too
        clash = [o for o in by_name if o.lower() == c.name.lower()]
        if clash:
            raise InputError("name", c.name, f"a name differing from {clash[0]!r} (of "
                             f"{by_name[clash[0]].path}) in more than letter case",
                             where=c.path)
        by_name[c.name] = c
    return by_name


def load_configs(paths: str | Path | Sequence[str | Path], out: str | Path | None = None
                 ) -> list[StudyConfig]:
    """Validate every config (files and folders), check names and the references between
    studies (against the studies finished in ``out`` too, if given), and order them so that
    each study runs after the studies it reads."""
    with reading_once():  # the configs name the same problem files again and again
        configs = [load_config(p) for p in config_files(paths)]
        by_name = _check_names(configs)
        check_references(configs, None if out is None else Path(out))
    ordered: list[StudyConfig] = []
    state: dict[str, int] = {}

    def visit(c: StudyConfig, stack: tuple[str, ...]) -> None:
        if state.get(c.name) == 2:
            return
        if state.get(c.name) == 1:
            raise InputError("from", c.name, "no circular study dependencies: "
                             + " -> ".join((*stack, c.name)), where=c.path)
        state[c.name] = 1
        for dep in c.depends_on:
            if dep in by_name:
                visit(by_name[dep], (*stack, c.name))
        state[c.name] = 2
        ordered.append(c)

    for c in configs:
        visit(c, ())
    return ordered

