"""Study configs: TOML files with a ``version`` key, one study per file, validated up front.

Common keys of every study::

    version = 1
    kind = "pareto"            # gsa | pareto | sweep | timeseries | modal | compare
    name = "dmf_pareto"        # default: the file's stem; names the output folder
    description = "..."
    [report]                   # optional: which paper result this study reproduces
    paper = "table2"

The kind's own keys are checked by its ``validate`` function (:mod:`tvaopt.studies.kinds`);
unknown keys are errors. No code is ever evaluated from a config. A bad config raises one
:class:`~tvaopt.errors.InputError` naming file, key, value and what is allowed.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

from tvaopt._validate import check_number
from tvaopt.errors import InputError, unknown_name
from tvaopt.studies.schema import COMMON, Key, names

CONFIG_VERSION = 1
COMMON_KEYS = names(COMMON)
REPORT_KEYS = names(COMMON[-1].children)


@dataclass(frozen=True)
class StudyConfig:
    """A validated study config.

    Attributes
    ----------
    name, kind : str
        Study name (output folder) and kind.
    path : str
        The file it came from.
    data : dict
        The kind's validated settings (plain data, defaults filled in).
    report : dict
        Report hints (``paper``: which table/equation it reproduces).
    depends_on : tuple of str
        Names of studies whose outputs this one reads.
    """

    name: str
    kind: str
    path: str
    data: dict[str, Any]
    description: str = ""
    report: dict[str, Any] = field(default_factory=dict)
    depends_on: tuple[str, ...] = ()
    references: tuple[Any, ...] = ()
    """What it reads of other studies (:class:`tvaopt.studies.references.Reference`)."""

    def resolved(self) -> dict[str, Any]:
        """The resolved config as plain data (written beside the results)."""
        return {"version": CONFIG_VERSION, "kind": self.kind, "name": self.name,
                "description": self.description, "report": self.report, **self.data}

    @property
    def digest(self) -> str:
        """Hash of the resolved config: a finished study is reused only if it matches."""
        text = json.dumps(self.resolved(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def unknown_key(key: str, allowed: Sequence[str], where: str, prefix: str = "") -> InputError:
    """The error for a key no schema declares, with the closest allowed key if any."""
    close = difflib.get_close_matches(key, list(allowed), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return InputError(f"{prefix}key", key, "one of " + ", ".join(sorted(allowed)) + hint,
                      where=where)


class Checker:
    """Typed access to a config table that names file and key in every error.

    With a ``schema`` (:mod:`tvaopt.studies.schema`), a key the schema does not declare is an
    error at once (before any missing key is), reading an undeclared key is a programming
    error, and a key read without a default gets the schema's literal default.
    """

    def __init__(self, table: Any, where: str, prefix: str = "",
                 schema: Sequence[Key] | None = None, also_allowed: Sequence[str] = ()):
        if not isinstance(table, Mapping):
            raise InputError(prefix.rstrip(".") or "config", table, "a TOML table", where=where)
        self.t = dict(table)
        self.where = where
        self.prefix = prefix
        self.used: set[str] = set()
        self.schema = None if schema is None else {k.name: k for k in schema}
        if self.schema is not None:
            allowed = [*self.schema, *also_allowed]
            for key in self.t:
                if key not in allowed:
                    raise unknown_key(key, allowed, where, prefix)

    def _key(self, key: str) -> str:
        return f"{self.prefix}{key}"

    def has(self, key: str) -> bool:
        return key in self.t

    def raw(self, key: str, default: Any = ..., *, required: bool = False) -> Any:
        if self.schema is not None:
            if key not in self.schema:
                raise AssertionError(f"{self.prefix}{key} is read but not in the schema")
            decl = self.schema[key]
            if default is ... and decl.literal:
                default = copy.deepcopy(decl.default)
        self.used.add(key)
        if key not in self.t:
            if required or default is ...:
                raise InputError(self._key(key), None, "a value (required)", where=self.where)
            return default
        return self.t[key]

    def str(self, key: str, default: Any = ..., choices: Sequence[str] | None = None) -> Any:
        v = self.raw(key, default)
        if key not in self.t:  # the default (raw raised if there is none)
            return v
        if not isinstance(v, str) or not v:
            raise InputError(self._key(key), v, "a non-empty string", where=self.where)
        if choices is not None and v not in choices:
            raise unknown_name(self._key(key), v, choices, where=self.where)
        return v

    def num(self, key: str, default: Any = ..., *, positive: bool = False,
            integer: bool = False, minimum: float | None = None,
            maximum: float | None = None) -> Any:
        v = self.raw(key, default)
        if key not in self.t:  # the default (raw raised if there is none)
            return v
        check_number(v, self._key(key), where=self.where, integer=integer, minimum=minimum,
                     maximum=maximum, positive=positive)
        return v  # as given (the resolved config, and so its digest, keeps the TOML type)

    def bool(self, key: str, default: Any = ...) -> Any:
        v = self.raw(key, default)
        if key in self.t and not isinstance(v, bool):
            raise InputError(self._key(key), v, "true or false", where=self.where)
        return v

    def list(self, key: str, default: Any = ..., item: str = "str") -> Any:
        v = self.raw(key, default)
        if key not in self.t:  # the default (raw raised if there is none)
            return v
        if not isinstance(v, list) or not v:
            raise InputError(self._key(key), v, f"a non-empty list of {item}s",
                             where=self.where)
        return v

    def table(self, key: str, default: Any = ...) -> Any:
        v = self.raw(key, default)
        if key not in self.t:  # the default (raw raised if there is none)
            return v
        if not isinstance(v, Mapping):
            raise InputError(self._key(key), v, "a table", where=self.where)
        return dict(v)

    def finish(self, allowed: Sequence[str] = ()) -> None:
        """Reject keys that are neither ``allowed`` (or in the schema) nor read."""
        known = sorted(set(allowed) | self.used | set(self.schema or ()))
        for key in self.t:
            if key not in known:
                raise unknown_key(key, known, self.where, self.prefix)


def read_toml(path: Path) -> dict[str, Any]:
    """Read a config file, with one clear error for a missing, unreadable, non-UTF-8, empty
    or non-TOML file (read as UTF-8; a byte-order mark is accepted)."""
    from tvaopt.problems.spec import read_toml as read_any
    if not path.is_file():
        raise InputError("config file", str(path), "an existing .toml file")
    return read_any(path, "config file")


NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,99}$")
RESERVED_NAMES = ("report.md", "explorer.html")
"""Files a run writes beside the study folders: no study may be named like them."""


def check_study_name(name: Any, where: str) -> str:
    """A study name names its output folder: 1-100 letters, digits, '_', '.', '-' (starting
    with a letter or digit), and none of the run's own files."""
    if not isinstance(name, str) or not NAME_PATTERN.match(name) or name in RESERVED_NAMES:
        raise InputError("name", name, "a folder name of 1-100 letters, digits, '_', '.', '-' "
                         "starting with a letter or digit, other than "
                         + ", ".join(RESERVED_NAMES), where=where)
    return name


def config_files(paths: str | Path | Sequence[str | Path]) -> list[Path]:
    """Expand files and folders (every ``*.toml`` inside, sorted) into config files.

    ``paths`` is one path (a str or Path) or a sequence of them; a single str is one path,
    never its characters."""
    if isinstance(paths, str | PathLike):
        paths = [paths]
    if not isinstance(paths, Sequence) or not all(isinstance(q, str | PathLike) for q in paths):
        raise InputError("paths", paths, "a config file or folder (str or Path), or a "
                         "list of them")
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(p.rglob("*.toml"))
            if not found:
                raise InputError("config folder", str(p), "a folder with *.toml configs")
            out += found
        else:
            out.append(p)
    return out
