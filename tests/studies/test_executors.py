"""Local worker processes: what they inherit from the run's process; the collector at a
run's start."""

from __future__ import annotations

import gc

import pytest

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


def test_the_collector_is_paused_in_the_block_and_restored_after_it():
    from tvaopt._collector import collector_paused
    assert gc.isenabled()
    with collector_paused():
        assert not gc.isenabled()
    assert gc.isenabled()
    with pytest.raises(RuntimeError), collector_paused():  # restored after an error too
        raise RuntimeError
    assert gc.isenabled()
    gc.disable()  # a collector the caller had off stays off
    try:
        with collector_paused():
            pass
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_a_run_loads_its_configs_with_the_collector_paused(tmp_path, monkeypatch):
    import tvaopt.studies.runner as runner
    seen = []

    def load(*args, **kwargs):
        seen.append(gc.isenabled())
        raise RuntimeError("stop here")

    monkeypatch.setattr(runner, "load_configs", load)
    with pytest.raises(RuntimeError, match="stop here"):
        runner.run([tmp_path], tmp_path / "out", workers=1, quiet=True)
    assert seen == [False] and gc.isenabled()


_FAILED_ADDRESS_THEN_A_COLLECTION = """
import gc
from distributed.utils import LoopRunner
from tvaopt.errors import InputError
from tvaopt.studies.executors import DaskExecutor

start = LoopRunner._start_unlocked

def collecting_start(self):
    gc.collect()  # a collection while the class-wide LoopRunner lock is held
    return start(self)

for address in ("not an address", "foo://host:1", "foo://host:2"):
    try:
        DaskExecutor(address)
    except InputError:
        pass
    LoopRunner._start_unlocked = collecting_start
print("no deadlock")
"""


def test_a_failed_dask_address_leaves_no_client_to_deadlock_a_later_one():
    """``Client(address)`` that fails leaves a half-made client in a reference cycle whose
    finaliser closes its loop runner. A garbage collection inside a later client's start
    (distributed's class-wide ``LoopRunner`` lock held) ran that finaliser there and hung
    the process (seen in the fast suite: the CLI's bad-address tests, one after the other).
    Here every later start collects: the executor must have finalised its failed client
    already. In a subprocess, so a regression fails on the timeout instead of hanging."""
    pytest.importorskip("distributed")
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", _FAILED_ADDRESS_THEN_A_COLLECTION],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "no deadlock"
