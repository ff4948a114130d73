"""Threads of the solvers' compiled kernels and of their LAPACK calls.

The batch kernels (the ``compiled`` integrator, the ``exact`` solver's moments and extrema,
the symmetric path's eigenvalues and modes) are serial numba functions over a range of rows
that release the GIL (``nogil=True``); :func:`run_rows` runs contiguous ranges of a batch on
Python threads, and :func:`thread_map` splits the eigen-decompositions and inverses (LAPACK
through NumPy, which releases the GIL too) the same way. ``numba.set_num_threads`` sets how
many threads a call uses (1: serial, in the calling thread); each row is computed alone, so
the numbers do not depend on it. A kernel holds no lock: calls from several Python threads
(a Dask worker's) run at once.

Why not ``numba.prange``: a parallel kernel costs numba's parfor passes and a gufunc at
compile time, about a third of the compile time of the solvers' kernels (measured with
numba's compile events, empty cache, under a mutation run's load: 62 of 184 s of CPU for
the five batch kernels' own bodies; 101 against 148 s for all the solvers' kernels, serial
against ``prange``), paid by every fresh install and every process of a cold test run; a
thread pool that exists anyway does the same split at run time for a few tens of
microseconds a call.

numba's threading layer is still set to a fork-safe one (numba's ``"forksafe"`` selection:
TBB if installed, else the built-in workqueue) unless ``NUMBA_THREADING_LAYER`` chooses:
``numba.get_num_threads`` starts it, and GNU OpenMP, numba's default where present, kills a
worker process forked after the parent started it.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba

if numba.config.THREADING_LAYER == "default":  # not chosen by the user: fork-safe
    numba.config.THREADING_LAYER = "forksafe"

_POOL: dict[str, Any] = {"pid": None, "size": 0, "pool": None}
_POOL_LOCK = threading.Lock()


def threads() -> int:
    """Threads a batch call may use: numba's current setting (``numba.set_num_threads``)."""
    return int(numba.get_num_threads())


def thread_map(func: Callable[[Any], Any], parts: Sequence[Any]) -> list[Any]:
    """``[func(p) for p in parts]``, on up to :func:`threads` Python threads.

    For functions that release the GIL (NumPy's LAPACK calls). The pool belongs to the
    process that made it: a process forked from it (a study's worker) makes its own, as the
    parent's threads do not exist there.
    """
    n = min(threads(), len(parts))
    if n <= 1:
        return [func(p) for p in parts]
    with _POOL_LOCK:
        if _POOL["pid"] != os.getpid() or _POOL["size"] < n:
            _POOL.update(pid=os.getpid(), size=n, pool=ThreadPoolExecutor(n))
        pool = _POOL["pool"]
    return list(pool.map(func, parts))


def row_ranges(rows: int) -> list[tuple[int, int]]:
    """Contiguous ranges ``(lo, hi)`` covering ``range(rows)``, one per thread of
    :func:`run_rows` (sizes differing by one at most; none empty; ``[(0, rows)]`` on one
    thread)."""
    n = max(1, min(threads(), rows))
    return [(rows * i // n, rows * (i + 1) // n) for i in range(n)]


def run_rows(kernel: Callable[..., Any], rows: int, *args: Any) -> None:
    """``kernel(lo, hi, *args)`` for the ranges of :func:`row_ranges` on Python threads
    (:func:`thread_map`; in this thread alone for one range).

    ``kernel`` is a numba function compiled with ``nogil=True`` that computes rows ``lo`` to
    ``hi - 1`` of a batch and writes them into output arrays among ``args``: rows are
    independent, so the ranges run at once and the results do not depend on the split. An
    exception raised by one range is raised here.

    Raises
    ------
    TypeError
        If ``kernel`` is a numba function compiled without ``nogil=True``: it would hold the
        GIL, and its ranges would run one after another on the threads (a plain Python
        callable is accepted, for tests).
    """
    options = getattr(kernel, "targetoptions", None)
    if options is not None and options.get("nogil") is not True:
        raise TypeError(f"run_rows: the numba kernel {kernel.py_func.__qualname__} is "
                        "compiled without nogil=True, so its row ranges would not run at once")
    ranges = row_ranges(rows)
    if len(ranges) == 1:
        kernel(0, rows, *args)
        return
    thread_map(lambda r: kernel(r[0], r[1], *args), ranges)
