"""The compiled kernels stay inside their arrays.

numba does not check indices by default: a read one past an array's end returns whatever
memory lies there, and a write there corrupts it, often with no visible effect on a result.
Each kernel here is compiled again from its own Python source with numba's bounds checking on
(its callees replaced by checked copies where named) and run on the inputs that reach its
arrays' ends: an extremum at either end of the window, a grid whose length is a multiple of
the rotation block and one that is not, and a batch whose last eigenvalue is the second of a
conjugate pair. An index out of range then raises ``IndexError``.
"""

from __future__ import annotations

import types

import numpy as np
import pytest
from numba import njit

from helpers import TABLE1_BOUNDS, chain, chain_designs, random_designs
from tvaopt.model import dmf, from_dict
from tvaopt.scenario import Scenario
from tvaopt.solvers import _extrema, _qep, exact
from tvaopt.solvers._forcing import Outputs

# the checked copies compile in about 10 s: one xdist worker runs the file (--dist loadgroup)
pytestmark = pytest.mark.xdist_group("kernel-bounds")


def bounds_checked(func, **callees):
    """``func`` (a numba dispatcher) compiled again from its Python source with bounds
    checking on; ``callees`` replace the module globals of those names (checked copies)."""
    py = func.py_func
    glb = dict(py.__globals__)
    glb.update(callees)
    copy = types.FunctionType(py.__code__, glb, py.__name__, py.__defaults__, py.__closure__)
    return njit(boundscheck=True)(copy)


@pytest.fixture(scope="module")
def checked_extrema():
    """The extremum search's chain, every link checked."""
    fold = bounds_checked(_extrema.fold_terms)
    grid = bounds_checked(_extrema._grid)
    refine = bounds_checked(_extrema._refine)
    search = bounds_checked(_extrema._search, _refine=refine)
    row = bounds_checked(_extrema._row_extrema, fold_terms=fold, _grid=grid, _search=search)
    rows = bounds_checked(_extrema.extrema_rows, _row_extrema=row)
    return grid, search, rows


def test_the_bounds_checked_copy_does_check():
    """The helper's copy raises where the kernel reads past its end (the premise of the
    file: a checked copy of a kernel with such a read fails)."""

    @njit
    def past_the_end(a):
        return a[a.size]

    with pytest.raises(IndexError):
        bounds_checked(past_the_end)(np.zeros(3))


@pytest.mark.parametrize("N", [128, 100, 3])  # a whole number of ANCHOR blocks, a part, least
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_search_with_its_extremum_at_either_end_of_the_window(checked_extrema, N, sign):
    """sin(w t) on [0, pi / (2 w)] rises all the way: its maximum (1) is at the window's end
    and its minimum (0) at its start, so the points near the best value are the grid's
    first or last; the search stays inside the grid and finds the closed-form values."""
    grid, search, _ = checked_extrema
    w = 2 * np.pi * 50.0
    T = np.pi / (2 * w)
    zf = np.array([[-1j]])  # Re(-i e^{i w t}) = sin(w t)
    mu = np.array([1j * w])
    h = T / (N - 1)
    g, gmax, gmin = np.empty((1, N)), np.empty(1), np.empty(1)
    grid(zf, mu, 0.0, h, N, g, gmax, gmin)
    near = np.empty(N, np.int64)
    best = gmax[0] if sign > 0 else -gmin[0]
    got = search(zf[0], mu, sign, g[0], best, 0.0, h, N, T, near)
    assert got == pytest.approx(1.0 if sign > 0 else 0.0, abs=1e-14)


def test_extrema_rows_on_transient_signals(checked_extrema):
    """The whole chain on the exact solver's transient signals of random DMF designs (Table 1's
    bounds), with an inactive row; the same numbers as the unchecked kernel."""
    *_, rows = checked_extrema
    model = dmf()
    system = model.assemble(random_designs(TABLE1_BOUNDS, 3, 7))
    out = Outputs.signals(system, system.signal_rows(["Tg", "Tf", "twist"]))
    sc = Scenario(t_start=0.3)
    es, ok = exact.transient_expsum(system, np.array([[900.0, 1700.0]]) * np.pi / 30, sc, out)
    assert ok.all() and es.mu.shape[1] == 1
    R, K, _ = es.z.shape
    args = (np.ascontiguousarray(es.offset), np.ascontiguousarray(es.z),
            np.ascontiguousarray(es.mu[:, 0]), np.array([r != 1 for r in range(R)]),
            sc.t_start, sc.t_end, 1.0 / sc.sample_rate)
    checked = np.empty((2, R, K))
    plain = np.empty((2, R, K))
    rows(0, R, *args, checked[0], checked[1])
    _extrema.extrema_rows(0, R, *args, plain[0], plain[1])
    np.testing.assert_array_equal(checked, plain)
    assert np.isnan(checked[:, 1]).all() and np.isfinite(checked[:, [0, 2]]).all()


def test_symmetric_modes_to_the_last_eigenvalue():
    """A batch of chains whose every design ends on the second of a conjugate pair (LAPACK's
    order): the pair test of the last eigenvalue stays inside the batch's row, and the basis
    is the unchecked kernel's."""
    system = from_dict(chain(8)).assemble(chain_designs(8, 3, 1))
    lam = np.linalg.eigvals(system.state_matrix()).astype(complex)
    assert np.all(lam[:, -1].imag < 0) and np.all(lam[:, -2] == np.conj(lam[:, -1]))
    B, m = lam.shape
    res = []
    for kernel in (bounds_checked(_qep.symmetric_modes), _qep.symmetric_modes):
        V, Vinv, back = np.empty((B, m, m), complex), np.empty((B, m, m), complex), np.empty(B)
        kernel(0, B, lam, system.M, system.C, system.K, V, Vinv, back)
        res.append((V, Vinv, back))
    for a, b in zip(*res, strict=True):
        np.testing.assert_array_equal(a, b)
