"""The compiled solver at its default tolerances against solve_ivp DOP853 at rtol 1e-10.

The two integrators share no right-hand side (``_compiled_rhs`` is written from the
equations, ``_rhs`` is the ivp solver's Python one; each is checked against closed forms in
``test_oracles_two_stage``, ``test_friction`` and ``test_cpva``), so agreement here checks
the compiled integrator, its quadrature states and its extremum search on every nonlinear
problem. Issue 10's target: 1e-6 relative on std and ptp of Tg, Tf and the twist, 20 random
designs of each nonlinear problem at 3 speeds (slow; for ``dmf_cpva`` also the pendulum
angle, issue 11: 10 designs); the fast suite takes 2 of them.
"""

from __future__ import annotations

import numpy as np
import pytest

import tvaopt
from helpers import COMPILED_KERNELS
from tvaopt.solvers import evaluate

PROBLEMS = ("dmf_two_stage", "dmf_arc_spring", "dmf_cpva")
"""The nonlinear problems (``dmf_cpva``: the pendulums' full equations, which only the
integrating solvers take)."""
SPEEDS = (800.0, 1100.0, 1800.0)
MEASURES = [f"{s}_{g}" for g in ("Tg", "Tf", "twist") for s in ("std", "ptp")]
EXTRA = {"dmf_cpva": ["std_phi_cpva", "ptp_phi_cpva"]}
"""Measures of a problem's own signals (the pendulums' angle [rad])."""
REFERENCE = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}


def largest_error(problem: str, n: int, seed: int) -> tuple[float, dict[str, float]]:
    """Largest relative difference of the compiled solver (defaults) from the reference,
    over ``n`` designs uniform in the problem's bounds at :data:`SPEEDS`, and per measure."""
    p = tvaopt.load_problem(problem, speed=SPEEDS[0])
    X = np.random.default_rng(seed).uniform(p.xl, p.xu, (n, p.n_var))
    params = p.decode(X)
    measures = MEASURES + EXTRA.get(problem, [])
    comp, ok = evaluate(p.model, params, SPEEDS, measures, scenario=p.spec.scenario,
                        solver="compiled")
    assert ok.all()
    worst = dict.fromkeys(measures, 0.0)
    for b in range(n):
        ref, _ = evaluate(p.model, {k: v[b:b + 1] for k, v in params.items()}, SPEEDS,
                          measures, scenario=p.spec.scenario, solver="ivp", **REFERENCE)
        for m in measures:
            worst[m] = max(worst[m], float(np.max(np.abs(comp[m][b] / ref[m][0] - 1))))
    return max(worst.values()), worst


@pytest.mark.parametrize("problem", PROBLEMS)
@COMPILED_KERNELS
def test_two_designs_agree_with_dop853(problem):
    worst, per = largest_error(problem, 2, seed=11)
    assert worst <= 1e-6, per


@pytest.mark.slow
@pytest.mark.parametrize("problem", PROBLEMS)
def test_twenty_designs_agree_with_dop853(problem):
    worst, per = largest_error(problem, 20, seed=0)
    assert worst <= 1e-6, per
