"""Result files: atomic writes, CSV tables with JSON sidecars, Pareto fronts.

Every file is written to a temporary file in the target's directory and moved onto the target
with :func:`os.replace`, so a reader sees either the old file or the complete new one, never a
half-written one. A CSV file ``name.csv`` may have a sidecar ``name.json`` holding its units
and metadata and the SHA-256 of the CSV bytes it describes, so that a CSV and a sidecar from
different runs are detected as a mismatched pair.

Floats are written with :func:`repr` (the shortest string that reads back to the same double),
so numbers round-trip bit for bit. JSON never contains the invalid tokens ``NaN`` or
``Infinity``: non-finite floats are written as the *strings* ``"NaN"``, ``"Infinity"`` and
``"-Infinity"`` and :func:`read_json` turns exactly these strings back into floats (so they
are reserved and cannot be used as ordinary string values in metadata).
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import datetime as _dt
import hashlib
import io as _io
import json
import math
import os
import platform
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tvaopt.errors import InputError, unknown_name

__all__ = [
    "ParetoFront",
    "atomic_path",
    "atomic_write_bytes",
    "atomic_write_text",
    "dumps_json",
    "read_json",
    "read_metadata",
    "read_pareto",
    "read_table_csv",
    "to_jsonable",
    "versions",
    "write_json",
    "write_pareto",
    "write_table_csv",
]

PARETO_FORMAT = "tvaopt-pareto"
TABLE_FORMAT = "tvaopt-table"
FORMAT_VERSION = 1

_NONFINITE = {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}

# Runtime state of a pymoo algorithm, not a setting.
_ALGORITHM_STATE = {
    "n_iter", "is_initialized", "start_time", "verbose", "save_history", "seed",
    "advance_after_initial_infill", "return_least_infeasible", "output", "display",
    "callback", "archive", "history", "pop", "off", "opt", "problem", "data",
    "random_state", "evaluator", "initialization", "repair", "mating",
}
_OPERATORS = ("selection", "crossover", "mutation")


# --------------------------------------------------------------------------- atomic writes


def _umask() -> int:
    """The process umask, read without changing it where the OS allows."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; move it onto ``path`` when the block succeeds.

    The temporary file is created (empty) in the target's directory, with the target's suffix
    so that writers which pick a format from the extension still work. On normal exit it is
    flushed to disk and :func:`os.replace`\\ d onto ``path``; on any exception (including
    ``KeyboardInterrupt``) or a failing replace it is removed and the target is left as it was.
    Missing parent directories are created. The new file gets the mode of the file it replaces,
    or the usual ``0o666 & ~umask`` for a new file.

    Parameters
    ----------
    path : str or os.PathLike
        Target file.

    Yields
    ------
    pathlib.Path
        The temporary file to write to.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=f".tmp{target.suffix}"
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        try:
            mode = target.stat().st_mode & 0o7777
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        os.chmod(tmp, mode)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_path`); return the path."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically, without newline translation; return the path."""
    return atomic_write_bytes(path, text.encode(encoding))


# --------------------------------------------------------------------------- JSON


def to_jsonable(obj: Any, *, field: str = "value") -> Any:
    """Convert ``obj`` into plain JSON types.

    numpy scalars and arrays become numbers and (nested) lists, paths become strings, tuples
    and sets become lists, dataclasses become dicts, dates become ISO strings. Non-finite
    floats become the strings ``"NaN"``, ``"Infinity"``, ``"-Infinity"`` (never ``null``).
    Anything else (complex numbers, arbitrary objects) raises :class:`InputError`.
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        value = float(obj)
        if math.isfinite(value):
            return value
        return "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind not in "biufUO":
            raise InputError(field, obj.dtype.name, "an array of numbers, booleans or strings")
        return to_jsonable(obj.tolist(), field=field)
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, (_dt.datetime, _dt.date)):
        return obj.isoformat()
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return to_jsonable(dataclasses.asdict(obj), field=field)
    if isinstance(obj, Mapping):
        out: dict[str, Any] = {}
        for key, value in obj.items():
            if isinstance(key, (np.integer, np.floating, np.bool_)):
                key = key.item()
            if not isinstance(key, (str, int, float, bool)):
                raise InputError(f"{field} key", key, "a string or number")
            out[key if isinstance(key, str) else json.dumps(key)] = to_jsonable(
                value, field=f"{field}[{key!r}]")
        return out
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, field=field) for v in obj]
    if isinstance(obj, (set, frozenset)):
        return [to_jsonable(v, field=field) for v in sorted(obj)]
    raise InputError(field, obj, "JSON data: numbers, strings, booleans, None, lists, dicts, "
                                 "numpy arrays/scalars, paths")


def dumps_json(obj: Any, *, indent: int | None = 2) -> str:
    """Serialise ``obj`` (through :func:`to_jsonable`) to strictly valid JSON text."""
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False, ensure_ascii=False) + "\n"


def _decode_nonfinite(obj: Any) -> Any:
    if isinstance(obj, str):
        return _NONFINITE.get(obj, obj)
    if isinstance(obj, list):
        return [_decode_nonfinite(v) for v in obj]
    if isinstance(obj, dict):
        return {k: _decode_nonfinite(v) for k, v in obj.items()}
    return obj


def write_json(path: str | os.PathLike[str], obj: Any) -> Path:
    """Write ``obj`` as JSON to ``path`` atomically; return the path."""
    return atomic_write_text(path, dumps_json(obj))


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read JSON written by :func:`write_json`, turning ``"NaN"``/``"Infinity"`` into floats."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("path", os.fspath(path), "an existing JSON file") from None
    try:
        return _decode_nonfinite(json.loads(text))
    except json.JSONDecodeError as exc:
        raise InputError("path", os.fspath(path), f"valid JSON ({exc})") from None


def versions() -> dict[str, str]:
    """Versions of Python, tvaopt and the numerical libraries behind a result."""
    import pymoo
    import scipy

    import tvaopt

    return {
        "python": platform.python_version(),
        "tvaopt": tvaopt.__version__,
        "pymoo": pymoo.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
    }


# --------------------------------------------------------------------------- CSV tables


def _column_kind(arr: np.ndarray, name: str) -> str:
    kind = arr.dtype.kind
    if kind == "f":
        return "float64"
    if kind in "iu":
        return "int64"
    if kind == "b":
        return "bool"
    if kind in "USO":
        return "str"
    raise InputError(f"column {name!r}", arr.dtype.name, "floats, integers, booleans or strings")


def _cells(arr: np.ndarray, kind: str) -> list[str]:
    if kind == "float64":
        return [repr(float(v)) for v in arr.tolist()]
    if kind == "int64":
        return [str(int(v)) for v in arr.tolist()]
    if kind == "bool":
        return ["True" if v else "False" for v in arr.tolist()]
    return [str(v) for v in arr.tolist()]


def _render_csv(names: Sequence[str], cells: Sequence[Sequence[str]]) -> bytes:
    buf = _io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(names)
    writer.writerows(zip(*cells, strict=True))
    return buf.getvalue().encode("utf-8")


def _normalise_columns(columns: Mapping[str, Any] | Sequence[Mapping[str, Any]],
                       where: str) -> dict[str, np.ndarray]:
    if isinstance(columns, Mapping):
        data = dict(columns)
    elif isinstance(columns, Sequence) and not isinstance(columns, (str, bytes)):
        names: list[str] = []
        for rec in columns:
            if not isinstance(rec, Mapping):
                raise InputError("columns", rec, "a dict of columns or a list of dict rows",
                                 where=where)
            names.extend(k for k in rec if k not in names)
        for i, rec in enumerate(columns):
            missing = [k for k in names if k not in rec]
            if missing:
                raise InputError(f"row {i}", sorted(rec), f"every row with keys {names}",
                                 where=where)
        data = {k: [rec[k] for rec in columns] for k in names}
    else:
        raise InputError("columns", columns, "a dict of columns or a list of dict rows",
                         where=where)
    if not data:
        raise InputError("columns", columns, "at least one column", where=where)
    out: dict[str, np.ndarray] = {}
    n_rows: int | None = None
    for name, values in data.items():
        if not isinstance(name, str) or not name:
            raise InputError("column name", name, "a non-empty string", where=where)
        arr = np.asarray(values)
        if arr.ndim != 1:
            raise InputError(f"column {name!r} shape", arr.shape, "a 1-D column", where=where)
        if n_rows is not None and arr.shape[0] != n_rows:
            raise InputError(f"column {name!r} length", arr.shape[0],
                             f"the length of the other columns ({n_rows})", where=where)
        n_rows = arr.shape[0]
        out[name] = arr
    return out


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _check_units(units: Mapping[str, str] | None, names: Sequence[str], where: str
                 ) -> dict[str, str]:
    units = dict(units or {})
    for key in units:
        if key not in names:
            raise unknown_name("units key", key, names, where=where)
    return {name: str(units.get(name, "")) for name in names}


def _sidecar_path(csv_path: Path) -> Path:
    return csv_path.with_suffix(".json")


def _csv_path(path: str | os.PathLike[str], where: str) -> Path:
    p = Path(path)
    if p.suffix == ".csv":
        return p
    if p.suffix in ("", ".json"):
        return p.with_suffix(".csv") if p.suffix else p.with_name(p.name + ".csv")
    raise InputError("path", os.fspath(path), "a path ending in .csv (or without suffix)",
                     where=where)


def write_table_csv(
    path: str | os.PathLike[str],
    columns: Mapping[str, Any] | Sequence[Mapping[str, Any]],
    units: Mapping[str, str] | None = None,
    metadata: Mapping[str, Any] | None = None,
) -> tuple[Path, Path | None]:
    """Write a table as CSV, with a JSON sidecar when ``units`` or ``metadata`` are given.

    Parameters
    ----------
    path : str or os.PathLike
        Target ``.csv`` file (a path without suffix gets ``.csv``).
    columns : dict of name -> 1-D array-like, or list of dict rows
        Columns of equal length (floats, integers, booleans or strings). Rows given as dicts
        must all have the same keys; the column order is the order of first appearance.
    units : dict of name -> str, optional
        Unit of each column (e.g. ``"N m"``, ``"rpm"``); unknown column names are an error,
        missing ones get ``""``.
    metadata : dict, optional
        Anything JSON-serialisable by :func:`to_jsonable`, stored under ``"metadata"``.

    Returns
    -------
    (csv_path, json_path or None)

    Notes
    -----
    The sidecar holds ``format`` (``"tvaopt-table"``), ``format_version``, ``columns``,
    ``units``, ``dtypes`` (``float64``/``int64``/``bool``/``str``), ``n_rows``, ``csv_sha256``,
    ``versions`` and ``metadata``. Both files are written atomically; the CSV first.
    """
    where = "write_table_csv"
    csv_path = _csv_path(path, where)
    data = _normalise_columns(columns, where)
    names = list(data)
    kinds = {name: _column_kind(arr, name) for name, arr in data.items()}
    n_rows = len(next(iter(data.values())))
    payload = _render_csv(names, [_cells(data[n], kinds[n]) for n in names])
    if units is None and metadata is None:
        atomic_write_bytes(csv_path, payload)
        return csv_path, None
    sidecar = {
        "format": TABLE_FORMAT,
        "format_version": FORMAT_VERSION,
        "columns": names,
        "units": _check_units(units, names, where),
        "dtypes": kinds,
        "n_rows": n_rows,
        "csv_sha256": _sha256(payload),
        "versions": versions(),
        "metadata": to_jsonable(dict(metadata or {}), field="metadata"),
    }
    return _write_pair(csv_path, payload, sidecar)


def _write_pair(csv_path: Path, payload: bytes, sidecar: Mapping[str, Any]
                ) -> tuple[Path, Path]:
    json_path = _sidecar_path(csv_path)
    text = dumps_json(sidecar)
    # Both temporaries are complete before either is moved into place.
    with atomic_path(json_path) as tmp_json:
        tmp_json.write_text(text, encoding="utf-8")
        with atomic_path(csv_path) as tmp_csv:
            tmp_csv.write_bytes(payload)
    return csv_path, json_path


def _read_rows(csv_path: Path, where: str) -> tuple[bytes, list[str], list[list[str]]]:
    try:
        payload = csv_path.read_bytes()
    except FileNotFoundError:
        raise InputError("path", os.fspath(csv_path), "an existing CSV file", where=where) from None
    reader = csv.reader(_io.StringIO(payload.decode("utf-8"), newline=""))
    rows = list(reader)
    if not rows:
        raise InputError("path", os.fspath(csv_path), "a CSV file with a header line",
                         where=where)
    header, body = rows[0], rows[1:]
    for i, row in enumerate(body):
        if len(row) != len(header):
            raise InputError(f"line {i + 2} of {csv_path.name}", len(row),
                             f"{len(header)} fields as in the header", where=where)
    return payload, header, body


def read_metadata(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The JSON sidecar of a CSV file written here (``None`` if it has none)."""
    json_path = _sidecar_path(_csv_path(path, "read_metadata"))
    if not json_path.exists():
        return None
    meta = read_json(json_path)
    if not isinstance(meta, dict):
        raise InputError("sidecar", os.fspath(json_path), "a JSON object", where="read_metadata")
    return meta


def _check_sidecar(meta: Mapping[str, Any], fmt: str, header: list[str], payload: bytes,
                   json_path: Path, where: str) -> None:
    if meta.get("format") != fmt:
        raise InputError("sidecar format", meta.get("format"), repr(fmt), where=where)
    if meta.get("format_version") != FORMAT_VERSION:
        raise InputError("sidecar format_version", meta.get("format_version"),
                         str(FORMAT_VERSION), where=where)
    if meta.get("columns") != header:
        raise InputError("CSV header", header, f"the sidecar's columns {meta.get('columns')}",
                         where=where)
    if meta.get("csv_sha256") != _sha256(payload):
        raise InputError("CSV file", os.fspath(json_path.with_suffix(".csv")),
                         f"the file described by {json_path.name} (its SHA-256 differs: "
                         "edited, or from another run)", where=where)


def _parse_column(values: list[str], kind: str | None, name: str, where: str) -> np.ndarray:
    try:
        if kind == "float64":
            return np.array([float(v) for v in values], dtype=np.float64)
        if kind == "int64":
            return np.array([int(v) for v in values], dtype=np.int64)
        if kind == "bool":
            if not set(values) <= {"True", "False"}:
                raise ValueError(name)
            return np.array([v == "True" for v in values], dtype=bool)
        if kind == "str":
            return np.array(values, dtype=str)
    except ValueError:
        raise InputError(f"column {name!r}", values[:3], f"values of type {kind}",
                         where=where) from None
    for guess in ("int64", "float64", "bool"):
        with contextlib.suppress(InputError):
            return _parse_column(values, guess, name, where)
    return np.array(values, dtype=str)


def read_table_csv(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """Read a CSV table into a dict of 1-D numpy arrays (keys in column order).

    With a sidecar the column types are the recorded ones and the CSV's SHA-256 must match the
    sidecar's; without one, each column is read as int64, else float64, else bool
    (``True``/``False``), else str. Units and metadata: :func:`read_metadata`.
    """
    where = "read_table_csv"
    csv_path = _csv_path(path, where)
    payload, header, body = _read_rows(csv_path, where)
    meta = read_metadata(csv_path)
    dtypes: Mapping[str, str] = {}
    if meta is not None:
        _check_sidecar(meta, TABLE_FORMAT, header, payload, _sidecar_path(csv_path), where)
        dtypes = meta.get("dtypes", {})
    cols = list(zip(*body, strict=True)) if body else [() for _ in header]
    return {name: _parse_column(list(vals), dtypes.get(name, "float64" if not body else None),
                                name, where)
            for name, vals in zip(header, cols, strict=True)}


# --------------------------------------------------------------------------- Pareto fronts


@dataclasses.dataclass(frozen=True, eq=False)
class ParetoFront:
    """A Pareto front read back by :func:`read_pareto`.

    Attributes
    ----------
    X : ndarray, shape (n, n_var)
        Designs, in the design variables' SI units (see ``units``).
    F : ndarray, shape (n, n_obj)
        Objective values of each design.
    var_names, objective_names : list of str
        Column names of ``X`` and ``F``.
    metadata : dict
        The JSON sidecar (schema in :func:`write_pareto`).
    """

    X: np.ndarray
    F: np.ndarray
    var_names: list[str]
    objective_names: list[str]
    metadata: dict[str, Any]

    def __len__(self) -> int:
        return int(self.X.shape[0])

    @property
    def units(self) -> dict[str, str]:
        """Unit of every column, ``{name: unit}``."""
        return dict(self.metadata.get("units", {}))

    def column(self, name: str) -> np.ndarray:
        """A copy of the column ``name`` (a design variable or an objective)."""
        if name in self.var_names:
            return self.X[:, self.var_names.index(name)].copy()
        if name in self.objective_names:
            return self.F[:, self.objective_names.index(name)].copy()
        raise unknown_name("column", name, self.var_names + self.objective_names,
                           where="ParetoFront.column")

    def best(self, objective_name: str) -> dict[str, float]:
        """The design ``{var: value}`` minimising ``objective_name`` (the first one on ties)."""
        where = "ParetoFront.best"
        if objective_name not in self.objective_names:
            raise unknown_name("objective", objective_name, self.objective_names, where=where)
        if len(self) == 0:
            raise InputError("front", "empty", "a front with at least one design", where=where)
        row = int(np.argmin(self.F[:, self.objective_names.index(objective_name)]))
        return {name: float(v) for name, v in zip(self.var_names, self.X[row], strict=True)}


def _names(problem: Any, attr: str, n: int, prefix: str, where: str) -> list[str]:
    names = getattr(problem, attr, None)
    if names is None:
        return [f"{prefix}{i}" for i in range(n)]
    names = [str(v) for v in names]
    if len(names) != n:
        raise InputError(f"problem.{attr}", names, f"{n} names (one per column)", where=where)
    return names


def _problem_info(problem: Any, n_var: int, n_obj: int, where: str) -> tuple[
        list[str], list[str], dict[str, str], dict[str, Any]]:
    var_names = _names(problem, "var_names", n_var, "x", where)
    obj_names = _names(problem, "objective_names", n_obj, "f", where)
    columns = var_names + obj_names
    if len(set(columns)) != len(columns):
        raise InputError("column names", columns, "unique names", where=where)
    var_units = _names(problem, "var_units", n_var, "", where) if getattr(
        problem, "var_units", None) is not None else [""] * n_var
    obj_units = _names(problem, "objective_units", n_obj, "", where) if getattr(
        problem, "objective_units", None) is not None else [""] * n_obj
    units = dict(zip(columns, var_units + obj_units, strict=True))
    name = getattr(problem, "name", None)
    if callable(name):  # a plain pymoo Problem has a name() method
        name = name()
    info: dict[str, Any] = {}
    if problem is not None:
        meta = getattr(problem, "metadata", None)
        meta = meta() if callable(meta) else (meta if isinstance(meta, Mapping) else {})
        info.update(to_jsonable(meta, field="problem.metadata()"))
        info["class"] = f"{type(problem).__module__}.{type(problem).__qualname__}"
        for attr in ("n_ieq_constr", "n_eq_constr"):
            if isinstance(getattr(problem, attr, None), (int, np.integer)):
                info[attr] = int(getattr(problem, attr))
        xl, xu = getattr(problem, "xl", None), getattr(problem, "xu", None)
        if xl is not None and xu is not None:
            lo = np.broadcast_to(np.asarray(xl, dtype=float), (n_var,))
            hi = np.broadcast_to(np.asarray(xu, dtype=float), (n_var,))
            info["bounds"] = {v: [float(a), float(b)] for v, a, b in zip(var_names, lo, hi,
                                                                         strict=True)}
    info["name"] = None if name is None else str(name)
    return var_names, obj_names, units, info


def _describe(obj: Any) -> Any:
    """Class name and scalar settings of a pymoo operator or termination object."""
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    out: dict[str, Any] = {"type": type(obj).__name__}
    for key, value in vars(obj).items():
        value = getattr(value, "value", value)  # pymoo wraps tunables in Variable objects
        if key.startswith("_") or key in ("name", "force_termination", "perc"):
            continue
        if isinstance(value, (bool, int, float, str, np.integer, np.floating)):
            out[key] = to_jsonable(value)
    return out


def algorithm_info(algorithm: Any) -> dict[str, Any] | None:
    if algorithm is None:
        return None
    settings: dict[str, Any] = {}
    for key, value in vars(algorithm).items():
        if key.startswith("_") or key in _ALGORITHM_STATE:
            continue
        if isinstance(value, (bool, int, float, str, np.integer, np.floating)):
            settings[key] = to_jsonable(value)
        elif key in ("termination", "survival", "eliminate_duplicates"):
            settings[key] = _describe(value)
    mating = getattr(algorithm, "mating", None)
    for op in _OPERATORS:
        if getattr(mating, op, None) is not None:
            settings[op] = _describe(getattr(mating, op))
    # pymoo's n_iter starts at 1 and counts the generation about to run.
    n_iter = getattr(algorithm, "n_iter", None)
    return {"name": type(algorithm).__name__, "settings": settings,
            "n_gen": int(n_iter) - 1 if isinstance(n_iter, (int, np.integer)) else None}


def _as_rows(result: Any, n_var: int | None, n_obj: int | None, where: str
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    for attr in ("X", "F"):
        if not hasattr(result, attr):
            raise InputError("result", type(result).__name__, "an object with X and F",
                             where=where)
    X, F, G = result.X, result.F, getattr(result, "G", None)
    if X is None or F is None:  # pymoo found no feasible design
        if n_var is None or n_obj is None:
            raise InputError("result.X", None, "designs, or a problem giving n_var and n_obj",
                             where=where)
        return np.empty((0, n_var)), np.empty((0, n_obj)), None
    try:
        X, F = np.asarray(X, dtype=float), np.asarray(F, dtype=float)
    except (TypeError, ValueError):
        raise InputError("result.X", type(result.X).__name__, "a numeric array (mixed-variable "
                         "designs are not supported)", where=where) from None
    if X.ndim == 1:  # pymoo returns a single optimum unbatched
        X, F = X[None, :], F.reshape(1, -1)
    if X.ndim != 2 or F.ndim != 2 or X.shape[0] != F.shape[0]:
        raise InputError("result X/F shapes", (X.shape, F.shape), "(n, n_var) and (n, n_obj)",
                         where=where)
    if G is not None:
        G = np.asarray(G, dtype=float)
        G = G.reshape(X.shape[0], -1) if G.size else None
    return X, F, G


def write_pareto(
    result: Any,
    path: str | os.PathLike[str],
    *,
    problem: Any = None,
    algorithm: Any = None,
    seed: int | np.random.Generator | None = None,
    extra_metadata: Mapping[str, Any] | None = None,
) -> tuple[Path, Path]:
    """Write the feasible non-dominated designs of ``result`` as CSV with a JSON sidecar.

    Rows with a non-finite design or objective, or with any constraint ``G > 0`` (or NaN),
    are dropped, then exact duplicates, then the dominated ones (pymoo's
    ``NonDominatedSorting``, minimisation). The rows are sorted by the objectives in order,
    then by the design variables, so the file does not depend on the population order.

    Parameters
    ----------
    result : pymoo.core.result.Result or object with ``X`` (n, n_var) and ``F`` (n, n_obj)
        Optional ``G`` (n, n_ieq), ``problem``, ``algorithm``, ``exec_time`` [s].
    path : str or os.PathLike
        Target ``.csv``; the sidecar is the same path with ``.json``.
    problem : object, optional
        Overrides ``result.problem``. Read through ``getattr``: ``name``, ``var_names``,
        ``var_units``, ``objective_names``, ``objective_units``, ``metadata()``, ``xl``,
        ``xu``; defaults ``x0, x1, ...``, ``f0, f1, ...`` and unit ``""``.
    algorithm : pymoo Algorithm, optional
        Overrides ``result.algorithm``.
    seed : int or None, optional
        Overrides ``algorithm.seed``. A Generator is recorded as ``null`` (its state says
        nothing about how the run started) with ``seed_type = "Generator"``.
    extra_metadata : dict, optional
        Stored under ``"extra"``.

    Returns
    -------
    (csv_path, json_path)

    Notes
    -----
    Sidecar keys: ``format`` (``"tvaopt-pareto"``), ``format_version`` (1), ``created_utc``,
    ``problem`` (``name``, ``class``, bounds, constraint counts, and every key of
    ``problem.metadata()`` such as speed(s), scenario, solver, constraints), ``algorithm``
    (``name``, ``settings``, ``n_gen`` done) or ``null``, ``seed``, ``seed_type``, ``n_evals``,
    ``wall_time_s``, ``n_rows``, ``filtering`` (row counts dropped at each step), ``columns``,
    ``var_names``, ``objective_names``, ``units``, ``csv_sha256``, ``versions``, ``extra``.
    """
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    where = "write_pareto"
    csv_path = _csv_path(path, where)
    problem = problem if problem is not None else getattr(result, "problem", None)
    algorithm = algorithm if algorithm is not None else getattr(result, "algorithm", None)
    n_var = getattr(problem, "n_var", None)
    n_obj = getattr(problem, "n_obj", None)
    X, F, G = _as_rows(result, n_var, n_obj, where)
    n_in = X.shape[0]

    finite = np.isfinite(X).all(axis=1) & np.isfinite(F).all(axis=1)
    feasible = np.ones(n_in, dtype=bool) if G is None else (G <= 0).all(axis=1)
    X, F = X[finite & feasible], F[finite & feasible]
    n_ok = X.shape[0]
    _, first = np.unique(np.hstack([X, F]), axis=0, return_index=True)
    X, F = X[np.sort(first)], F[np.sort(first)]
    n_unique = X.shape[0]
    if n_unique > 1:
        nd = NonDominatedSorting().do(F, only_non_dominated_front=True)
        X, F = X[nd], F[nd]
    keys = [F[:, j] for j in range(F.shape[1])] + [X[:, j] for j in range(X.shape[1])]
    order = np.lexsort(keys[::-1])
    X, F = X[order], F[order]

    var_names, obj_names, units, problem_meta = _problem_info(problem, X.shape[1], F.shape[1],
                                                              where)
    columns = var_names + obj_names
    payload = _render_csv(columns, [_cells(X[:, j], "float64") for j in range(X.shape[1])]
                          + [_cells(F[:, j], "float64") for j in range(F.shape[1])])

    if seed is None:
        seed = getattr(algorithm, "seed", None)
    evaluator = getattr(algorithm, "evaluator", None)
    n_evals = getattr(evaluator, "n_eval", None)
    wall = getattr(result, "exec_time", None)
    sidecar = {
        "format": PARETO_FORMAT,
        "format_version": FORMAT_VERSION,
        "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "problem": problem_meta,
        "algorithm": algorithm_info(algorithm),
        "seed": int(seed) if isinstance(seed, (int, np.integer)) else None,
        "seed_type": type(seed).__name__ if seed is not None else None,
        "n_evals": int(n_evals) if isinstance(n_evals, (int, np.integer)) else None,
        "wall_time_s": float(wall) if isinstance(wall, (int, float, np.floating)) else None,
        "n_rows": int(X.shape[0]),
        "filtering": {
            "n_input": int(n_in),
            "n_non_finite": int((~finite).sum()),
            "n_infeasible": int((finite & ~feasible).sum()),
            "n_duplicate": int(n_ok - n_unique),
            "n_dominated": int(n_unique - X.shape[0]),
        },
        "columns": columns,
        "var_names": var_names,
        "objective_names": obj_names,
        "units": units,
        "csv_sha256": _sha256(payload),
        "versions": versions(),
        "extra": to_jsonable(dict(extra_metadata or {}), field="extra_metadata"),
    }
    return _write_pair(csv_path, payload, sidecar)


def read_pareto(path: str | os.PathLike[str]) -> ParetoFront:
    """Read a front written by :func:`write_pareto` (``path``: the ``.csv`` or the ``.json``).

    The floats are bitwise those written. Raises :class:`InputError` if the sidecar is missing
    or does not describe this CSV (another run's file, or an edited one).
    """
    where = "read_pareto"
    csv_path = _csv_path(path, where)
    payload, header, body = _read_rows(csv_path, where)
    meta = read_metadata(csv_path)
    if meta is None:
        raise InputError("sidecar", os.fspath(_sidecar_path(csv_path)),
                         "the JSON file written with the front", where=where)
    _check_sidecar(meta, PARETO_FORMAT, header, payload, _sidecar_path(csv_path), where)
    var_names, obj_names = list(meta["var_names"]), list(meta["objective_names"])
    try:
        values = np.array([[float(v) for v in row] for row in body], dtype=np.float64)
    except ValueError:
        raise InputError("CSV file", os.fspath(csv_path), "numbers only", where=where) from None
    values = values.reshape(len(body), len(header))
    n_var = len(var_names)
    return ParetoFront(X=values[:, :n_var], F=values[:, n_var:], var_names=var_names,
                       objective_names=obj_names, metadata=meta)
