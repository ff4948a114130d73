"""How low can std(Tg) go for the DMF with a TMD within Table 3's bounds?

A single-objective check of the Table 4 discrepancy: scipy's differential evolution
(vectorised through the exact solver) minimises std(Tg) alone on ``dmf_tmd`` at 800, 1000 and
1200 rpm, and prints the minimum beside the paper's Table 4 entry and the re-scored Table 4
design. Usage: ``python benchmarks/tmd_global_min.py``.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from scipy.optimize import differential_evolution

from tvaopt.paper import TABLE4
from tvaopt.problems import load_problem


def main() -> None:
    for row in TABLE4[:3]:
        speed, paper_min = row[0], row[-1]
        p = load_problem("dmf_tmd", speed=speed, objectives=["std_Tg"])

        def f(X: np.ndarray, p: object = p) -> np.ndarray:
            return p.measure(np.atleast_2d(X.T), ["std_Tg"])[:, 0]

        t0 = time.perf_counter()
        with warnings.catch_warnings():  # vectorized=True switches to deferred updating
            warnings.simplefilter("ignore", UserWarning)
            res = differential_evolution(f, list(zip(p.xl, p.xu, strict=True)), vectorized=True,
                                         seed=1, maxiter=400, popsize=30, tol=1e-10,
                                         polish=False)
        again = p.measure(p.design_vector(f"table4_{speed}rpm")[None], ["std_Tg"])[0, 0]
        x = dict(zip(p.var_names, np.round(res.x, 4).tolist(), strict=True))
        print(f"{speed} rpm: DE min std(Tg) = {res.fun:.2f} N m ({time.perf_counter() - t0:.1f} s)"
              f"; paper Table 4: {paper_min} N m; Table 4 design re-scored: {again:.1f} N m;"
              f" at {x}")


if __name__ == "__main__":
    main()
