"""Local worker processes: what they inherit from the run's process."""

from __future__ import annotations

import gc

from tvaopt.studies.executors import ProcessExecutor
from tvaopt.studies.kinds._common import Task


def _tasks() -> list[Task]:
    return [Task(gc.get_freeze_count, (), f"freeze count {i}") for i in range(3)]


def test_workers_fork_with_the_runs_objects_frozen_and_closing_unfreezes():
    assert gc.get_freeze_count() == 0
    ex = ProcessExecutor(2)
    try:
        counts = ex.map(_tasks(), lambda task: None)
        # the objects alive when the pool was made are out of the workers' collections
        assert min(counts) > 1000
        assert gc.get_freeze_count() > 1000  # and out of this process's, while it runs
    finally:
        ex.close()
    assert gc.get_freeze_count() == 0  # given back to the collector


def test_an_aborted_run_unfreezes_too():
    ex = ProcessExecutor(2)
    try:
        ex.map(_tasks(), lambda task: None)
        assert gc.get_freeze_count() > 1000
    finally:
        ex.abort()
    assert gc.get_freeze_count() == 0
