"""Clean faults: a run killed with SIGKILL leaves no worker alive and its partial folder is
removed by the next run; Ctrl-C prints one line; stale files of live runs are kept."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tvaopt.studies import run
from tvaopt.studies.folders import pid_alive, remove_stale

LINUX = sys.platform.startswith("linux")
PARETO = """version = 1
kind = "pareto"
name = "p"
problem = "dmf"
speeds = [800, 1400]
algorithm = {{name = "nsga2", pop_size = 10}}
n_gen = {n_gen}
"""


def _children(pid: int) -> set[int]:
    """Processes whose parent is ``pid`` (Linux /proc)."""
    out = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.add(int(entry))
    return out


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process [s] (Linux /proc; 0 once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _running(pid: int) -> bool:
    """Alive and not a zombie (a killed orphan waits in state Z until init reaps it)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _interruptible() -> None:
    """In the child before exec: Ctrl-C as in a terminal. A pytest started in the background
    of a non-interactive shell (``cmd &``) ignores SIGINT, and an ignored signal stays ignored
    across exec: the run would never see the Ctrl-C this test sends."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _start(tmp_path: Path, n_gen: int) -> tuple[Path, Path, subprocess.Popen]:
    """``tvaopt run`` of a two-speed pareto study on two workers, in its own process group."""
    cfg, out = tmp_path / "p.toml", tmp_path / "out"
    cfg.write_text(PARETO.format(n_gen=n_gen))
    proc = subprocess.Popen([sys.executable, "-m", "tvaopt.cli", "run", str(cfg), "--out",
                             str(out), "--workers", "2"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=_interruptible)
    return cfg, out, proc


def _wait_gone(pids: set[int], seconds: float = 10.0) -> set[int]:
    end = time.monotonic() + seconds
    while time.monotonic() < end and any(_running(p) for p in pids):
        time.sleep(0.05)
    return {p for p in pids if _running(p)}


@pytest.mark.skipif(not LINUX, reason="reads /proc to find the worker processes")
def test_sigkill_during_the_write_phase(tmp_path):
    cfg, out, proc = _start(tmp_path, n_gen=5)
    workers: set[int] = set()
    partial = None
    end = time.monotonic() + 120
    try:
        while time.monotonic() < end and proc.poll() is None:
            if len(workers) < 2:
                workers |= _children(proc.pid)
            found = [p for p in out.glob(".p.partial-*")] if out.is_dir() else []
            if found:  # the tasks are done: the study's files are being written
                partial = found[0]
                break
            time.sleep(0.002)
        assert partial is not None, "the run never reached its write phase"
        os.kill(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert len(workers) >= 2, workers  # the pool's two workers were seen
    assert _wait_gone(workers) == set(), "worker processes outlived the killed run"
    assert partial.is_dir() and not (out / "p").exists()
    assert run([cfg], out, workers=1, quiet=True)[0].status == "done"  # the next run
    assert (out / "p" / "manifest.json").is_file()
    left = [p.name for p in out.iterdir() if p.name.startswith(".")]
    assert left == [], left


@pytest.mark.slow
@pytest.mark.skipif(not LINUX, reason="reads /proc to find the worker processes")
def test_ctrl_c_prints_one_line_and_stops_the_workers(tmp_path):
    # far more generations than can finish: the run is interrupted while both workers are
    # inside an optimisation, however loaded the machine is (a fixed sleep was not enough
    # on a machine running other jobs: the run could end first)
    _, out, proc = _start(tmp_path, n_gen=1_000_000)
    try:
        end = time.monotonic() + 120
        workers: set[int] = set()
        while time.monotonic() < end and proc.poll() is None and not (
                len(workers) >= 2 and sum(_cpu_seconds(w) > 0.5 for w in workers) >= 2):
            workers |= _children(proc.pid)
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be interrupted"
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: the whole process group
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()  # reap it and close its pipes (no leak into later tests)
    assert proc.returncode == 130
    assert stderr.strip().splitlines() == [
        "tvaopt: interrupted; finished studies are kept, re-run to complete"], stderr
    assert _wait_gone(workers) == set()
    assert not any(out.glob(".*")) and not (out / "p").exists()


def test_stale_files_of_dead_runs_are_removed_live_ones_kept(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    assert not pid_alive(dead.pid)
    live = os.getpid()
    names = {f".a.partial-{dead.pid}": True, f".a.old-{dead.pid}": True,
             f".b.partial-{live}": False, ".c.partial-1": False,  # pid 1 always exists
             "d.partial-7": False, "e": False}
    for name in names:
        (tmp_path / name).mkdir()
        (tmp_path / name / "f.csv").write_text("x")
    files = {f".report.md.{dead.pid}.k2j_x9a1.tmp.md": True,
             f".report.md.{live}.k2j_x9a1.tmp.md": False, "report.md": False}
    for name in files:
        (tmp_path / name).write_text("x")
    removed = {p.name for p in remove_stale(tmp_path)}
    expected = {n for n, gone in {**names, **files}.items() if gone}
    assert removed == expected
    assert {p.name for p in tmp_path.iterdir()} == (set(names) | set(files)) - expected
