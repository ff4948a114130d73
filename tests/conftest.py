import hashlib
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))


def _kernel_sources_digest() -> str:
    """Digest of what numba compiles for the warm-up: every source file of the package (the
    kernels and what they inline), the warm-up itself, and the numba and Python versions."""
    import numba
    h = hashlib.sha256(f"{numba.__version__} {sys.version}".encode())
    for f in [*sorted((HERE.parent / "src" / "tvaopt").rglob("*.py")), HERE / "warm_numba.py"]:
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def pytest_configure(config):
    """With pytest-xdist workers (``-n N``), fill numba's disk cache first, in two processes
    at once (``warm_numba.py``), so that on a cold cache no two workers (nor the processes
    the tests start) compile the same kernel at the same time. Skipped when a warm-up
    already ran for these sources (a marker in ``tests/__pycache__``); a part that fails is
    left to the tests to report (no marker then)."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    marker = HERE / "__pycache__" / f"numba-warm-{_kernel_sources_digest()}"
    if marker.exists():
        return
    from warm_numba import PARTS
    procs = [subprocess.Popen([sys.executable, str(HERE / "warm_numba.py"), part],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for part in PARTS]
    if all(proc.wait() == 0 for proc in procs):
        marker.parent.mkdir(exist_ok=True)
        marker.touch()
