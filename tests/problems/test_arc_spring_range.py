"""problems/dmf_arc_spring_range.toml: its coarser speed grid, and its linear limit."""

from __future__ import annotations

import numpy as np

import tvaopt
from helpers import COMPILED_KERNELS


def test_the_100_rpm_grid_keeps_the_named_designs_integrals():
    """The file's comment: F1, F2 of dmf_range's named designs change by < 0.3% from the
    50 rpm grid (Table 5's) to the 100 rpm one (measured at most 0.24%)."""
    fine = tvaopt.load_problem("dmf_range")
    arc = tvaopt.load_problem("dmf_arc_spring_range")
    coarse = tvaopt.load_problem("dmf_range", speeds=list(arc.speeds))
    assert np.diff(arc.speeds).tolist() == [100.0] * 14 and np.diff(fine.speeds)[0] == 50.0
    X = np.array([fine.design_vector(n) for n in fine.named_designs])
    assert np.max(np.abs(coarse.evaluate(X) / fine.evaluate(X) - 1)) < 3e-3


@COMPILED_KERNELS
def test_without_its_nonlinear_elements_it_is_the_linear_range_problem():
    arc = tvaopt.load_problem("dmf_arc_spring_range")
    lin = tvaopt.load_problem("dmf_range", speeds=list(arc.speeds))
    assert arc.spec.solver == "compiled"
    assert arc.xl[:4].tolist() == lin.xl.tolist() and arc.xu[:4].tolist() == lin.xu.tolist()
    x = arc.design_vector("nominal_linear")  # second stage at 10 rad, no friction
    np.testing.assert_allclose(arc.evaluate(x[None]), lin.evaluate(
        lin.design_vector("nominal")[None]), rtol=1e-6)
