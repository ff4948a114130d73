"""Where tasks run: in this process, on local processes, or on a Dask cluster.

Every executor returns results in task order, so output files never depend on which worker
finished first; each task seeds its own optimiser, so parallel runs equal serial runs.

Local worker processes die with the run: each ignores Ctrl-C (SIGINT goes to the whole
process group; the parent alone reports it, in one line, and terminates the workers), and
each asks the kernel to kill it when its parent dies (Linux ``PR_SET_PDEATHSIG``; elsewhere a
thread that watches the parent id), so a run killed with SIGKILL leaves no worker behind.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import ctypes
import gc
import inspect
import os
import queue as queue_module
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from multiprocessing.managers import SyncManager
from typing import Any

from tvaopt.errors import InputError
from tvaopt.studies.folders import pid_alive
from tvaopt.studies.kinds._common import Task

_PR_SET_PDEATHSIG = 1


def _orphaned(ppid: int, run: int) -> bool:
    return os.getppid() != ppid or not pid_alive(run)


def _watch_parent(ppid: int, run: int) -> None:
    while not _orphaned(ppid, run):
        time.sleep(1.0)
    os._exit(1)


def worker_init(run: int, threads: int | None = None) -> None:
    """Initializer of every local worker process (and of the progress queue's manager): ignore
    Ctrl-C, die with the run's process ``run``, and let the solvers' batch calls use
    ``threads`` threads (``numba.set_num_threads``: the worker's share of the cores;
    ``None``: all).

    The kernel kills the worker when its parent dies (``PR_SET_PDEATHSIG``): the run itself,
    or with the ``forkserver`` start method the fork server, which exits with the run.
    Elsewhere a thread checks every second that the parent and the run still exist.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if threads is not None:
        import numba
        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    ppid = os.getppid()
    armed = False
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    if _orphaned(ppid, run):  # the parent died before the signal was armed
        os._exit(1)
    if not armed:
        threading.Thread(target=_watch_parent, args=(ppid, run), daemon=True).start()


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

    def abort(self) -> None:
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

    concurrent = True
    """Tasks of several studies may run at once (:func:`tvaopt.studies.runner.run_concurrently`)."""
    local = True
    """The workers share this process's files: they may write studies' folders."""

    def __init__(self, workers: int, progress: Callable[[Task], Any] | None = None):
        self.workers = workers
        self.progress = progress
        self.name = f"processes ({workers})"
        self.slots = workers + 1
        """Tasks handed to the pool at once by :func:`~tvaopt.studies.runner.run_concurrently`
        (one waiting, so a worker that finishes starts the next at once); the rest wait in
        the run's own queue, where a study's write goes first."""
        self._pool: ProcessPoolExecutor | None = None
        self._manager: Any = None
        self._frozen = False

    def _ensure_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            # each worker takes its share of the cores for the solvers' threads: with all
            # of them in every worker the paper run took 19.4-22.6 s instead of 17.0-17.8 s
            # (2 workers, 2 cores; benchmarks/bench_kernels.py measures the run)
            share = max(1, (os.cpu_count() or 1) // self.workers)
            # The workers fork from this process (Linux's default start method): what is
            # alive now (modules, configs) is moved out of the collector's reach, so a
            # worker's full collections never walk it, nor write to its pages (which the
            # fork shares until they are written). On the paper run the workers' tasks spent
            # 0.32-0.47 s in collections without this and 0.16-0.17 s with it
            # (benchmarks/gc_freeze.py).
            # close() and abort() give the objects back to the collector.
            gc.collect()
            gc.freeze()
            self._frozen = True
            self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=worker_init,
                                             initargs=(os.getpid(), share))
        return self._pool

    def submit(self, task: Task) -> Any:
        """Start a task on a worker; returns its future."""
        return self._ensure_pool().submit(_call, task)

    @staticmethod
    def wait_any(futures: Sequence[Any]) -> None:
        """Block until one of ``futures`` is done (at most a second, so Ctrl-C is prompt)."""
        concurrent.futures.wait(futures, timeout=1.0,
                                return_when=concurrent.futures.FIRST_COMPLETED)

    def map(self, tasks: Sequence[Task], on_done: Callable[[Task], None]) -> list[Any]:
        if len(tasks) <= 1:
            return SerialExecutor(self.progress).map(tasks, on_done)
        self._ensure_pool()
        assert self._pool is not None
        report = self.progress is not None and all(_takes_progress(t) for t in tasks)
        if not report:
            futures = [self._pool.submit(_call, t) for t in tasks]
            for t, f in zip(tasks, futures, strict=True):
                while not f.done():  # timed waits: a Ctrl-C that another thread received
                    self.wait_any([f])  # is handled within a second (an untimed wait
                f.result()  # only returned when the task ended, possibly never)
                on_done(t)
            return [f.result() for f in futures]
        if self._manager is None:
            self._manager = SyncManager()
            self._manager.start(worker_init, (os.getpid(),))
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

    def _unfreeze(self) -> None:
        if self._frozen:
            gc.unfreeze()
            self._frozen = False

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None
        if self._manager is not None:
            self._manager.shutdown()
            self._manager = None
        self._unfreeze()

    def abort(self) -> None:
        """Stop at once (Ctrl-C): terminate the workers instead of waiting for their tasks."""
        if self._pool is not None:
            procs = list(getattr(self._pool, "_processes", {}).values())
            for proc in procs:
                with contextlib.suppress(Exception):
                    proc.terminate()
            self._pool.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                with contextlib.suppress(Exception):
                    proc.join(5)
            self._pool = None
        if self._manager is not None:
            with contextlib.suppress(Exception):
                self._manager.shutdown()
            self._manager = None
        self._unfreeze()


CONNECT_TIMEOUT = "10s"
"""How long :class:`DaskExecutor` tries to reach a scheduler before the address is an error."""


class DaskExecutor:
    """Run tasks on an existing Dask cluster (``dask.distributed``), by address or client."""

    def __init__(self, address: Any):
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise InputError("--dask", address, "an installed dask.distributed (pip install "
                             "'tvaopt[dask]')") from exc
        if isinstance(address, Client):
            self.client = address
        else:
            if not isinstance(address, str) or not address:
                raise InputError("--dask", address, "the address of a running Dask scheduler, "
                                 "e.g. tcp://127.0.0.1:8786, or a distributed.Client")
            failed = ""
            try:
                self.client = Client(address, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError, ValueError, TypeError) as exc:
                failed = f"{type(exc).__name__}: {(str(exc).splitlines() or [''])[0]}"
            if failed:
                # The half-made Client is garbage in a reference cycle, with a finaliser
                # (Client.__del__ closes its loop runner). Left to a later collection, which
                # may run inside another Client's start while distributed's class-wide
                # LoopRunner lock is held, it deadlocks there: finalise it now, no lock held.
                gc.collect()
                raise InputError("--dask", address, "the address of a running Dask scheduler, "
                                 f"e.g. tcp://127.0.0.1:8786 (connecting failed: {failed})")
        self._own = not isinstance(address, Client)
        self.name = f"dask ({self.client.scheduler.address})"

    concurrent = True
    """Tasks of several studies may run at once (:func:`tvaopt.studies.runner.run_concurrently`)."""
    local = False
    """The cluster's workers may not see this machine's files: this process writes."""
    slots = None
    """All tasks go to the scheduler at once."""

    def submit(self, task: Task) -> Any:
        """Start a task on the cluster; returns its future."""
        return self.client.submit(_call, task, pure=False)

    @staticmethod
    def wait_any(futures: Sequence[Any]) -> None:
        """Block until one of ``futures`` is done (at most a second)."""
        from distributed import wait
        with contextlib.suppress(TimeoutError):
            wait(futures, timeout=1.0, return_when="FIRST_COMPLETED")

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

    def abort(self) -> None:
        self.close()
