"""Python's cyclic garbage collector, paused while a run loads its modules and configs."""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator


@contextlib.contextmanager
def collector_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector in the block (reference counting still frees
    almost everything); it is enabled again after it if it was before.

    Importing the scientific stack and validating a run's configs make collections that
    find little garbage (what they make lives for the whole run). ``tvaopt run`` pauses the
    collector while it imports :mod:`tvaopt.studies` and loads the configs: on the paper
    run's start, 205 collections (those of importing :mod:`tvaopt` itself, before the pause)
    in 0.15-0.17 s instead of 581 in 0.30-0.40 s (``benchmarks/collector_at_start.py``). One
    collection when the worker processes are made
    (:class:`tvaopt.studies.executors.ProcessExecutor`), or the next automatic one, collects
    whatever cycles the block left.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
