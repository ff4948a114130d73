"""Where tasks run: in this process, on local processes, or on a Dask cluster.

Every executor returns results in task order, so output files never depend on which worker
finished first; each task seeds its own optimiser, so parallel runs equal serial runs.
"""

from __future__ import annotations

import inspect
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


class ProcessExecutor:
    """Run tasks on ``workers`` local processes."""

    def __init__(self, workers: int):
        self.workers = workers
        self.name = f"processes ({workers})"
        self._pool: ProcessPoolExecutor | None = None

    def map(self, tasks: Sequence[Task], on_done: Callable[[Task], None]) -> list[Any]:
        if len(tasks) <= 1:
            return SerialExecutor().map(tasks, on_done)
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers)
        futures = [self._pool.submit(_call, t) for t in tasks]
        out = []
        for t, f in zip(tasks, futures, strict=True):
            out.append(f.result())
            on_done(t)
        return out

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None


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
