"""Run studies: validate every config first, order by dependency, skip finished studies,
write each study's folder atomically.

Output layout::

    OUT/
      report.md                  tables beside the paper's numbers, figures embedded
      <study>/
        manifest.json            written last: the study is finished (config digest, files)
        config.toml, config.json the config as given and as resolved
        ...                      the kind's CSVs (+ JSON sidecars) and PNG figures

A study's files are written into ``OUT/.<study>.partial-<pid>/`` and the folder is renamed to
``OUT/<study>/`` only when complete, so an interrupted run (Ctrl-C, a kill) leaves no
half-written study; re-running the same command skips the finished ones (same config
digest) and completes the rest, and removes what a killed run left (its partial folders and
temporary files, :mod:`tvaopt.studies.folders`). ``force`` recomputes everything.

Before anything computes, :func:`run` validates every config exactly as ``tvaopt validate``
does (:func:`tvaopt.studies.loading.load_configs`, against the studies finished in ``OUT``
too), then checks that ``OUT`` is a writable folder and that the executor can start (a Dask
scheduler is reachable).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
import time
from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tvaopt._collector import collector_paused
from tvaopt._validate import check_number
from tvaopt.errors import InputError
from tvaopt.io import read_json, versions, write_json
from tvaopt.studies.config import StudyConfig
from tvaopt.studies.executors import DaskExecutor, ProcessExecutor, SerialExecutor
from tvaopt.studies.folders import check_output_folder, remove_stale, study_folder
from tvaopt.studies.kinds import kind_module
from tvaopt.studies.kinds._common import Task
from tvaopt.studies.loading import load_config, load_configs

__all__ = ["StudyOutcome", "input_digest", "is_finished", "load_config", "load_configs",
           "problem_files", "run", "run_concurrently", "run_study", "study_tasks", "write_outputs",
           "write_study"]


@dataclass
class StudyOutcome:
    """What happened to one study in a run."""

    name: str
    status: str  # "done" | "skipped"
    seconds: float = 0.0
    summary: dict[str, Any] = field(default_factory=dict)


def problem_files(data: Any) -> list[Path]:
    """Every file behind the problems a study's resolved config names (``problem = ...``
    anywhere in it, e.g. in design references and compare lists): each problem file and the
    model files it reads."""
    from tvaopt.problems import resolve_problem_path
    from tvaopt.problems.spec import load_spec
    names: set[str] = set()

    def walk(v: Any) -> None:
        if isinstance(v, dict):
            for k, x in v.items():
                if k == "problem" and isinstance(x, str):
                    names.add(x)
                else:
                    walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)

    walk(data)
    files: set[Path] = set()
    for name in names:
        path = resolve_problem_path(name)
        files.add(path.resolve())
        files.update(Path(f).resolve() for f in load_spec(path).files)
    return sorted(files)


def input_digest(cfg: StudyConfig, out: Path) -> str:
    """Digest of everything a study's results depend on: its resolved config, the contents
    of the problem files it reads (by name or by path; no other file), and the digests of the
    studies it reads."""
    import hashlib
    h = hashlib.sha256(cfg.digest.encode())
    for path in problem_files(cfg.resolved()):
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    for dep in sorted(cfg.depends_on):
        m = out / dep / "manifest.json"
        h.update(dep.encode() + b"\0" + (read_json(m).get("digest", "").encode()
                                         if m.is_file() else b"missing"))
    return h.hexdigest()[:16]


def is_finished(cfg: StudyConfig, out: Path) -> bool:
    """Whether ``out`` holds this study finished from the same inputs."""
    m = out / cfg.name / "manifest.json"
    return m.is_file() and read_json(m).get("digest") == input_digest(cfg, out)


def _executor(workers: int | None, dask: Any, quiet: bool) -> Any:
    if dask is not None:
        return DaskExecutor(dask)
    n = (os.cpu_count() or 1) if workers is None else workers
    check_number(n, "--workers", integer=True, minimum=1, maximum=1024)
    if n == 1:
        return SerialExecutor(progress=None if quiet else _generation_bar)
    return ProcessExecutor(n, progress=None if quiet else _generation_bar)


@contextlib.contextmanager
def _generation_bar(task: Any) -> Iterator[Any]:
    from tqdm import tqdm
    bar = tqdm(total=task.total, desc=f"  {task.label}", unit="eval", leave=False)
    last = [0]

    def update(n_eval: int) -> None:
        bar.update(n_eval - last[0])
        last[0] = n_eval

    try:
        yield update
    finally:
        bar.close()


def _is_terminal() -> bool:
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


@contextlib.contextmanager
def _config_errors(cfg: StudyConfig) -> Iterator[None]:
    """An input error found while running a study (e.g. an empty front it reads) names the
    study's config file."""
    try:
        yield
    except InputError as exc:
        if exc.where is not None:
            raise
        raise InputError(exc.field, exc.value, exc.allowed, where=cfg.path) from None


def study_tasks(cfg: StudyConfig, out: Path) -> list[Any]:
    """The tasks of a study: where every path of a run starts computing it."""
    with _config_errors(cfg):
        return kind_module(cfg.kind).tasks(cfg, out)


def write_study(cfg: StudyConfig, results: list[Any], out: Path, executor: str,
                start: float) -> StudyOutcome:
    """Write a computed study's folder atomically (``executor``: the name recorded in its
    manifest; ``start``: when the study started [s, ``time.perf_counter``, a system-wide
    monotonic clock, so a worker process may write it])."""
    mod = kind_module(cfg.kind)
    with study_folder(out, cfg.name) as folder, _config_errors(cfg):
        summary = mod.write(cfg, results, out, folder)
        source = Path(cfg.path)
        if source.is_file():
            shutil.copyfile(source, folder / "config.toml")
        write_json(folder / "config.json", cfg.resolved())
        seconds = time.perf_counter() - start
        write_json(folder / "manifest.json", {
            "study": cfg.name, "kind": cfg.kind, "digest": input_digest(cfg, out),
            "config_digest": cfg.digest, "config": cfg.path,
            "report": cfg.report, "summary": summary, "seconds": seconds,
            "executor": executor, "versions": versions()})
    return StudyOutcome(cfg.name, "done", seconds, summary)


def run_study(cfg: StudyConfig, out: Path, executor: Any, quiet: bool = True
              ) -> StudyOutcome:
    """Run one study (its tasks on ``executor``) and write its folder atomically."""
    from tqdm import tqdm
    start = time.perf_counter()
    tasks = study_tasks(cfg, out)
    bar = tqdm(total=len(tasks), desc=f"{cfg.name}", unit="task", disable=quiet, leave=True)
    try:
        results = executor.map(tasks, lambda _t: bar.update(1))
    finally:
        bar.close()
    return write_study(cfg, results, out, executor.name, start)


@dataclass
class _Study:
    """A study of :func:`run_concurrently` between its start and its folder being written."""

    cfg: StudyConfig
    start: float
    futures: list[Any]  # one per task, None until submitted
    computed: bool = False  # all tasks done, its write queued or running
    writing: Any = None  # the future of its write, once submitted


def run_concurrently(configs: Sequence[StudyConfig], out: Path, executor: Any,
                     quiet: bool = True) -> dict[str, StudyOutcome]:
    """Run studies with their tasks on the workers all at once, as dependencies allow.

    A study's tasks are queued as soon as the studies it reads are written. Tasks go to the
    workers as they free up (at most ``executor.slots`` at once; ``None``: all at once), a
    study's write first: the studies that read it start as early as possible. When the
    executor's workers share this machine's files (``executor.local``: local processes),
    each study is written by a worker, so this process only schedules and the cores
    compute and write alike (the paper run wrote 8 s of CSVs and figures in this process,
    a third process on two cores); on a Dask cluster this process writes, as it finishes
    each study. Each task seeds itself, so the files equal those of a serial run; a study's
    ``seconds`` is the time from its start to its folder being written.
    """
    from tqdm import tqdm
    in_run = {c.name for c in configs}
    waiting = list(configs)
    studies: dict[str, _Study] = {}
    computing: deque[tuple[_Study, int, Any]] = deque()  # tasks not yet submitted
    writes: deque[tuple[_Study, Any]] = deque()  # write tasks not yet submitted
    in_flight: set[Any] = set()
    outcomes: dict[str, StudyOutcome] = {}
    slots = getattr(executor, "slots", None)
    local = getattr(executor, "local", False)
    bar = tqdm(total=0, desc="tasks", unit="task", disable=quiet, leave=True)
    try:
        while waiting or studies:
            for cfg in list(waiting):
                if all(d not in in_run or d in outcomes for d in cfg.depends_on):
                    tasks = study_tasks(cfg, out)
                    st = _Study(cfg, time.perf_counter(), [None] * len(tasks))
                    studies[cfg.name] = st
                    computing.extend((st, i, t) for i, t in enumerate(tasks))
                    bar.total += len(tasks)
                    waiting.remove(cfg)
            progressed = False
            for name, st in list(studies.items()):
                if st.computed:
                    if st.writing is not None and st.writing.done():
                        outcomes[name] = st.writing.result()  # a worker's error is raised here
                        del studies[name]
                        progressed = True
                    continue
                if any(f is None or not f.done() for f in st.futures):
                    continue
                results = [f.result() for f in st.futures]  # a worker's error is raised here
                progressed = True
                st.computed = True
                if local:  # a write task, submitted before any computation
                    writes.append((st, Task(write_study, (st.cfg, results, out, executor.name,
                                                          st.start), f"write {name}")))
                else:
                    outcomes[name] = write_study(st.cfg, results, out, executor.name, st.start)
                    del studies[name]
            in_flight = {f for f in in_flight if not f.done()}
            while (writes or computing) and (slots is None or len(in_flight) < slots):
                if writes:
                    st, task = writes.popleft()
                    st.writing = executor.submit(task)
                    in_flight.add(st.writing)
                else:
                    st, i, task = computing.popleft()
                    st.futures[i] = executor.submit(task)
                    in_flight.add(st.futures[i])
                progressed = True
            if not progressed:
                if not in_flight:  # load_configs rejects dependency cycles
                    raise RuntimeError(f"studies {sorted(studies)} wait for nothing")
                executor.wait_any(list(in_flight))
                bar.n = bar.total - len(computing) - sum(
                    1 for st in studies.values() for f in st.futures
                    if f is not None and not f.done())
                bar.refresh()
    finally:
        bar.close()
    return outcomes


def run(paths: str | Path | Sequence[str | Path], out: str | Path, *, workers: int | None = None,
        dask: Any = None, force: bool = False, quiet: bool = False,
        report: bool = True) -> list[StudyOutcome]:
    """Validate all configs, then run the unfinished studies in dependency order.

    Parameters
    ----------
    paths : str, Path or sequence of them
        Config files and folders (one path, or several).
    out : str or Path
        Output folder.
    workers : int, optional
        Local processes (default: the machine's CPU count; 1 runs in this process).
    dask : str or distributed.Client, optional
        Address of an existing Dask scheduler (or a client): tasks run there.
    force : bool
        Recompute finished studies.
    quiet : bool
        No progress bars (there are none either when standard error is not a terminal).
    report : bool
        Write ``report.md`` at the end.
    """
    out = Path(out)
    with collector_paused():  # what loading makes lives for the run (lazy imports, configs)
        configs = load_configs(paths, out=out)
    check_output_folder(out)
    quiet = quiet or not _is_terminal()  # progress bars only on a terminal, never in logs
    executor = _executor(workers, dask, quiet)  # a Dask address is checked here
    outcomes = []
    try:
        out.mkdir(parents=True, exist_ok=True)
        remove_stale(out)
        todo = [c for c in configs if force or not is_finished(c, out)]
        if getattr(executor, "concurrent", False) and len(todo) > 1:
            done = run_concurrently(todo, out, executor, quiet=quiet)
        else:
            done = {c.name: run_study(c, out, executor, quiet=quiet) for c in todo}
        outcomes = [done.get(c.name, StudyOutcome(c.name, "skipped")) for c in configs]
    except BaseException:
        executor.abort()  # Ctrl-C or an error: stop the workers now, do not wait for them
        with contextlib.suppress(OSError):  # never hide the error that stopped the run
            remove_stale(out)  # the partial folders of studies the stopped workers wrote
        raise
    executor.close()
    if report:
        write_outputs(out)
    return outcomes


def write_outputs(out: Path) -> None:
    """The run's explorer (when it has pareto or compare studies) and ``report.md``."""
    from tvaopt.explorer import write_run_explorer
    from tvaopt.studies.report import write_report
    if any(read_json(m).get("kind") in ("pareto", "compare")
           for m in Path(out).glob("*/manifest.json")):
        write_run_explorer(out)
    write_report(out)
