"""A pytest plugin that logs what numba compiles during a test run, and for how long.

The fast suite's first run after an install (CI's) compiles every kernel its tests reach,
which is most of what separates it from a later run. Loaded into a run, this plugin records
numba's compile events in each process (xdist workers too) and, at the end, appends one line
per outermost compilation (a function compiled while compiling another is counted in its
caller) to the log: the process, the wall seconds, the function and the test that triggered
it. Usage::

    PYTHONPATH=tools .venv/bin/python -m pytest -q -n 2 -p compile_audit
    sort -t$'\\t' -k2 -gr compile_audit.log | head      # the longest compilations

The log is ``compile_audit.log`` in the working directory (``COMPILE_AUDIT_LOG`` to change
it). Loading a kernel from numba's on-disk cache is not a compilation and is not logged.
"""

from __future__ import annotations

import os
import threading
import time
from typing import Any

from numba.core import event

_records: list[tuple[float, str, str]] = []
_state = threading.local()


class _Outermost(event.Listener):
    """Times the outermost ``numba:compile`` event of each thread."""

    def on_start(self, ev: Any) -> None:
        depth = getattr(_state, "depth", 0)
        if depth == 0:
            _state.t0 = time.perf_counter()
            _state.name = _name(ev)
        _state.depth = depth + 1

    def on_end(self, ev: Any) -> None:
        _state.depth -= 1
        if _state.depth == 0:
            _records.append((time.perf_counter() - _state.t0, _state.name,
                             os.environ.get("PYTEST_CURRENT_TEST", "?").split(" (")[0]))


def _name(ev: Any) -> str:
    data = ev.data or {}
    disp = data.get("dispatcher")
    func = getattr(disp, "py_func", None)
    if func is None:
        return "?"
    return f"{func.__module__}.{func.__qualname__}"


_listener = _Outermost()


def pytest_configure(config: Any) -> None:
    event.register("numba:compile", _listener)


def pytest_unconfigure(config: Any) -> None:
    event.unregister("numba:compile", _listener)
    if not _records:
        return
    who = os.environ.get("PYTEST_XDIST_WORKER", "main")
    with open(os.environ.get("COMPILE_AUDIT_LOG", "compile_audit.log"), "a") as log:
        for seconds, name, test in _records:
            log.write(f"{who}\t{seconds:.2f}\t{name}\t{test}\n")
