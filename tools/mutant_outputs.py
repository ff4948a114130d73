"""A mutant's outputs against the code's, for the hand checks behind equivalent entries.

Usage::

    python tools/mutant_outputs.py CHECK MUTANT_ID

applies the operator mutant ``MUTANT_ID`` (an id of ``tools/mutation.py --list``) to a copy
of ``src`` in a temporary directory, runs the check ``CHECK`` in a fresh process on this
checkout and on the copy (each with its own empty numba cache), and prints how many of the
values differ and by how much (relative). The checks:

``std``
    the exact solver's window mean and std of Tg, Tf, twist: 300 dmf (Table 1) + 300
    dmf_tmd (Table 3) designs, half with damping / 100, x 29 speeds, windows [0, 0.6],
    [0.3, 0.6] and [0, 20] s (seed 40's cross-pair scale entry);
``ivp_ptp``
    the ivp solver's ptp of Tg, Tf, twist: 6 + 6 such designs x 700, 1300, 1900 rpm,
    t_start 0 and 0.3 s (seed 43's refinement-tolerance entry);
``refine``
    the fraction of designs whose refined eigenvalues need LAPACK, and the largest error of
    the others against ``np.linalg.eigvals``, for 200 designs each of the chains of 4, 8
    and 16 inertias (seed 44's open survivor).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE / "tools"))
import mutation  # noqa: E402

PRELUDE = f"""
import sys, numpy as np
sys.path.insert(0, {str(HERE / 'tests')!r})
from helpers import TABLE1_BOUNDS, TABLE3_BOUNDS, chain, chain_designs, random_designs
from tvaopt.model import dmf, dmf_tmd, from_dict
from tvaopt.scenario import Scenario
res = []
"""

CHECKS = {
    "std": """
from tvaopt.solvers import exact
from tvaopt.solvers._forcing import Outputs
SPEEDS = np.linspace(600, 2000, 29)
for model, bounds, seed in [(dmf(), TABLE1_BOUNDS, 1), (dmf_tmd(), TABLE3_BOUNDS, 2)]:
    d = random_designs(bounds, 300, seed)
    for key in d:
        if key.startswith("c"):
            d[key][::2] *= 0.01
    system = model.assemble(d)
    out = Outputs.signals(system, system.signal_rows(["Tg", "Tf", "twist"]))
    eig = exact.eigen(system)
    for t0, t1 in ((0.0, 0.6), (0.3, 0.6), (0.0, 20.0)):
        mean, std, _, _ = exact.moments(system, (SPEEDS * np.pi / 30)[None],
                                        Scenario(t_start=t0, t_end=t1), out, eig)
        res += [mean.ravel(), std.ravel()]
""",
    "ivp_ptp": """
from tvaopt.solvers import evaluate
for model, bounds, seed in [(dmf(), TABLE1_BOUNDS, 1), (dmf_tmd(), TABLE3_BOUNDS, 2)]:
    d = random_designs(bounds, 6, seed)
    for t0 in (0.0, 0.3):
        v, _ = evaluate(model, d, [700.0, 1300.0, 1900.0], ["ptp_Tg", "ptp_Tf", "ptp_twist"],
                        solver="ivp", scenario=Scenario(t_start=t0))
        res += [v[k].ravel() for k in sorted(v)]
""",
    "refine": """
from tvaopt.solvers import exact
from tvaopt.solvers._qep import refined_eigenvalues
for n, seed in ((4, 5), (8, 21), (16, 22)):
    system = from_dict(chain(n)).assemble(chain_designs(n, 200, seed))
    w2, X0, cm, finite = exact._undamped_modes(system)
    lam = np.empty((system.batch, 2 * system.dof), complex)
    good = np.zeros(system.batch, dtype=bool)
    refined_eigenvalues(0, system.batch, system.M, system.C, system.K, w2, X0, cm, lam, good)
    good &= finite
    ref = np.linalg.eigvals(system.state_matrix())
    err = max(np.max(np.abs(np.sort_complex(lam[b]) - np.sort_complex(ref[b])))
              / np.abs(ref[b]).max() for b in np.flatnonzero(good))
    print(f"chain of {n}: {1 - good.mean():.1%} to LAPACK, the others within {err:.2g}")
    res.append(np.array([good.mean(), err]))
""",
}


def run(check: str, src: Path, out: Path, cache: Path) -> np.ndarray:
    code = PRELUDE + CHECKS[check] + f"\nnp.save({str(out)!r}, np.concatenate(res))\n"
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(cache))
    subprocess.run([sys.executable, "-c", code], env=env, check=True)
    return np.load(out)


def main() -> None:
    check, mutant_id = sys.argv[1], sys.argv[2]
    cases = {c.id: c for c in mutation.auto_cases(list(mutation.AUTO_TARGETS))}
    case = cases[mutant_id]
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        shutil.copytree(HERE / "src", root / "src", symlinks=True,
                        ignore=shutil.ignore_patterns("__pycache__"))
        f = root / case.path
        f.write_bytes(case.auto.apply(f.read_bytes()))
        print("mutant:", case.description)
        print("code:")
        a = run(check, HERE / "src", root / "a.npy", root / "cache_a")
        print("mutant:")
        b = run(check, root / "src", root / "b.npy", root / "cache_b")
    differ = a != b
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(a - b) / np.abs(a)
    print(f"{int(differ.sum())} of {a.size} values differ; largest relative difference "
          f"{np.nanmax(np.where(differ, rel, 0.0)):.3g}")


if __name__ == "__main__":
    main()
