"""Where tasks run: in this process, on local processes, or on a Dask cluster.

Every executor returns results in task order, so output files never depend on which worker
finished first; each task seeds its own optimiser, so parallel runs equal serial runs.
"""

from __future__ import annotations

import contextlib
import inspect
import multiprocessing
import queue as queue_module
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from tvaopt.studies.kinds._common import Task


def _call(task: Task) -> Any:
    return task.func(*task.args)


class SerialExecutor:
    """Run tasks one after another in this process.

    ``progress`` (optional) makes a per-task progress callback for tasks whose function
    takes one (``progress=``: optimisation runs report each generation).
    """

    name = "serial"

    def __init__(self, progress: Callable[[Task], Any] | None = None):
        self.progress = progress

    def map(self, tasks: Sequence[Task], on_done: Callable[[Task], None]) -> list[Any]:
        out = []
        for t in tasks:
            if self.progress is not None and "progress" in inspect.signature(t.func).parameters:
                with self.progress(t) as bar:
                    out.append(t.func(*t.args, progress=bar))
            else:
                out.append(_call(t))
            on_done(t)
        return out

    def close(self) -> None:
        pass


def _takes_progress(task: Task) -> bool:
    return "progress" in inspect.signature(task.func).parameters


def _call_reporting(task: Task, queue: Any, index: int) -> Any:
    """Run a task in a worker, sending its progress (evaluation counts) to the parent."""
    return task.func(*task.args, progress=lambda n: queue.put((index, n)))


class ProcessExecutor:
    """Run tasks on ``workers`` local processes.

    With ``progress`` (see :class:`SerialExecutor`), tasks that report progress send it
    through a queue and the parent draws one bar per running task.
    """

    def __init__(self, workers: int, progress: Callable[[Task], Any] | None = None):
        self.workers = workers
        self.progress = progress
        self.name = f"processes ({workers})"
        self._pool: ProcessPoolExecutor | None = None
        self._manager: Any = None

    def map(self, tasks: Sequence[Task], on_done: Callable[[Task], None]) -> list[Any]:
        if len(tasks) <= 1:
            return SerialExecutor(self.progress).map(tasks, on_done)
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers)
        report = self.progress is not None and all(_takes_progress(t) for t in tasks)
        if not report:
            futures = [self._pool.submit(_call, t) for t in tasks]
            for t, f in zip(tasks, futures, strict=True):
                f.result()
                on_done(t)
            return [f.result() for f in futures]
        if self._manager is None:
            self._manager = multiprocessing.Manager()
        queue = self._manager.Queue()
        futures = [self._pool.submit(_call_reporting, t, queue, i) for i, t in enumerate(tasks)]
        with contextlib.ExitStack() as stack:
            bars: dict[int, Callable[[int], None]] = {}
            pending = set(range(len(tasks)))
            while pending:
                with contextlib.suppress(queue_module.Empty):
                    i, n = queue.get(timeout=0.2)
                    if i not in bars:
                        bars[i] = stack.enter_context(self.progress(tasks[i]))  # type: ignore[misc]
                    bars[i](n)
                for i in sorted(pending):
                    if futures[i].done():
                        futures[i].result()  # raise a worker's error here
                        pending.discard(i)
                        on_done(tasks[i])
        return [f.result() for f in futures]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None
        if self._manager is not None:
            self._manager.shutdown()
            self._manager = None


class DaskExecutor:
    """Run tasks on an existing Dask cluster (``dask.distributed``), by address or client."""

    def __init__(self, address: Any):
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - depends on the environment
            from tvaopt.errors import InputError
            raise InputError("--dask", address, "an installed dask.distributed (pip install "
                             "'tvaopt[dask]')") from exc
        self.client = address if isinstance(address, Client) else Client(address)
        self._own = not isinstance(address, Client)
        self.name = f"dask ({self.client.scheduler.address})"

    def map(self, tasks: Sequence[Task], on_done: Callable[[Task], None]) -> list[Any]:
        futures = self.client.map(_call, list(tasks), pure=False)
        out = []
        for t, f in zip(tasks, futures, strict=True):
            out.append(f.result())
            on_done(t)
        return out

    def close(self) -> None:
        if self._own:
            self.client.close()
