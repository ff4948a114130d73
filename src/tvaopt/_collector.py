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


def skip_exit_collections() -> None:
    """Keep the interpreter's exit from walking what is alive now: call it last, when every
    file is written and closed.

    At exit Python clears its modules and runs full collections, each of which walks every
    object still tracked (the loaded kernels, pymoo, matplotlib, the configs): 0.45-0.6 s
    after a paper run's parent process has loaded ``configs/paper``, and 0.05 s with those
    objects frozen (:func:`gc.freeze`; ``benchmarks/collector_at_exit.py``). Reference
    counting still frees them; only cycles that are garbage at exit stay unfreed, which the
    ending process returns to the system anyway. ``tvaopt``'s command calls this after its
    work.
    """
    gc.freeze()
