import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))


def pytest_configure(config):
    """With pytest-xdist workers (``-n N``), fill numba's disk cache first, in two processes
    at once (``warm_numba.py``), so that on a cold cache no two workers compile the same
    kernel. A part that fails is left to the tests to report."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    from warm_numba import PARTS
    procs = [subprocess.Popen([sys.executable, str(HERE / "warm_numba.py"), part],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for part in PARTS]
    for proc in procs:
        proc.wait()
