"""Threads of the solvers' compiled kernels and of their LAPACK calls.

The batch kernels (the ``compiled`` integrator, the ``exact`` solver's moments and extrema)
spread their rows over numba's threads (``numba.prange``); ``numba.set_num_threads`` limits
them (1: serial). The ``exact`` solver's eigen-decompositions and inverses (LAPACK through
NumPy, which releases the GIL) are split over as many Python threads (:func:`thread_map`).

The threading layer is a fork-safe one (numba's ``"forksafe"`` selection: TBB if installed,
else the built-in workqueue) unless ``NUMBA_THREADING_LAYER`` chooses: GNU OpenMP, numba's
default where present, kills a worker process forked after the parent ran a parallel kernel.
The workqueue layer is not thread-safe, so calls into the parallel kernels from several
Python threads take turns (:data:`KERNEL_LOCK`); each call uses every numba thread anyway.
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

KERNEL_LOCK = threading.Lock()
"""Held around every call of a parallel kernel (module docstring)."""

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
