"""The symmetric networks' eigenvectors from their eigenvalues (``solvers/_qep.py``), the
banded harmonic solve and the conjugate pairs of the moments kernel (``solvers/_moments.py``).

Oracles: LAPACK (``np.linalg.eig``, ``np.linalg.solve``) and the defining equations
(:math:`\\mathbf A\\mathbf v = \\lambda\\mathbf v`, :math:`\\mathbf V^{-1}\\mathbf V = \\mathbf I`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import tvaopt
from helpers import chain, chain_designs
from tvaopt.model import from_dict
from tvaopt.solvers import evaluate, exact
from tvaopt.solvers._moments import _solve, conjugate_partners
from tvaopt.solvers._qep import (
    MIN_GAP,
    ZETA_MAX,
    _apart,
    _factor,
    _null_vector,
    bandwidth,
    symmetric_modes,
)
from tvaopt.solvers._qep import _solve as qep_solve

SPEEDS = np.linspace(600, 2000, 8)


def dense_network(n: int) -> dict:
    """``n`` inertias, every pair coupled (a dense M^-1 K: bandwidth n - 1)."""
    names = [f"j{i}" for i in range(n)]
    cpl = [{"name": f"T{a}{b}", "between": [names[a], names[b]], "k": 1e4 * (1 + a + 2 * b),
            "c": 0.5 + a * b} for a in range(n) for b in range(a + 1, n)]
    cpl.append({"name": "Tg", "between": [names[-1], "drive"], "k": 3e4, "c": 2.0})
    return {"name": f"dense{n}", "engine": "j0", "couplings": cpl,
            "inertias": [{"name": m, "J": 0.2 + 0.3 * i} for i, m in enumerate(names)]}


def truck():
    p = tvaopt.load_problem("truck_driveline", speed=1200)
    X = np.random.default_rng(3).uniform(p.xl, p.xu, (6, p.n_var))
    return p.model, p.decode(X)


CASES = {
    "chain of 8": lambda: (from_dict(chain(8)), chain_designs(8, 6, 1)),
    "chain of 16": lambda: (from_dict(chain(16)), chain_designs(16, 4, 2)),
    # heavy damping: real (overdamped) eigenvalues beside complex pairs
    "overdamped chain": lambda: (from_dict(chain(6)), chain_designs(6, 5, 3, c_max=1e3)),
    # a rigid-body mode (eigenvalue 0) under a road load
    "road-load chain": lambda: (from_dict(chain(5, road=True)),
                                chain_designs(5, 4, 4) | {"c_road": np.full(4, 3.0)}),
    "dense network": lambda: (from_dict(dense_network(5)), {}),
    "truck driveline": truck,
}
FULL_PATH: set[str] = set()
"""Cases whose basis fails the probe and takes LAPACK's full decomposition. None since the
modal start is refined (:data:`tvaopt.solvers.exact.REFINE_RESIDUAL`): the truck's
rigid-body pair, 0 and -4e-3 1/s, nearly repeated against rates of 1e3 1/s, leaves a residual
of up to 2e-9, under :data:`tvaopt.solvers.exact.MAX_PROBE_RESIDUAL` (repeated eigenvalues:
``test_repeated_eigenvalues_take_the_full_decomposition``)."""


def _full_path(monkeypatch) -> None:
    monkeypatch.setattr(exact, "SYMMETRIC_MIN_DOF", 10**9)


@pytest.mark.parametrize("case", list(CASES))
def test_symmetric_modes_are_eigenvectors_with_their_inverse(case):
    """Right vectors against A v = lam v; where the probe passes, the rows against V^-1 V = I
    and w A = lam w, and the basis against LAPACK's column by column."""
    model, d = CASES[case]()
    system = model.assemble(d)
    assert system.dof >= exact.SYMMETRIC_MIN_DOF and exact._symmetric(system)
    A = system.state_matrix()
    lam = np.linalg.eigvals(A).astype(complex)
    V, Vinv = np.empty(A.shape, complex), np.empty(A.shape, complex)
    back = np.empty(A.shape[0])
    symmetric_modes(0, system.batch, lam, system.M, system.C, system.K, V, Vinv, back)
    assert np.all(back <= 1e-13), back.max()  # eigenpairs to rounding (up to 3e-15 here)
    scale = np.abs(A).max(axis=(1, 2))
    resid = np.abs(A @ V - V * lam[:, None, :]).max(axis=(1, 2))
    assert np.all(resid <= 1e-13 * scale)
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 1.0, rtol=1e-13)
    probe = exact.inverse_residual(V, Vinv)
    if case in FULL_PATH:
        assert np.any(probe > exact.MAX_PROBE_RESIDUAL)
        return
    assert np.all(probe <= exact.MAX_PROBE_RESIDUAL)
    if case == "overdamped chain":
        assert np.all((lam.imag == 0).sum(axis=1) >= 4)
    eye = np.broadcast_to(np.eye(A.shape[-1]), A.shape)
    cond = exact.condition(lam, V, Vinv)
    assert np.all(np.abs(Vinv @ V - eye).max(axis=(1, 2)) <= 1e-15 * cond * A.shape[-1] ** 2)
    # left eigenvectors: rows of Vinv satisfy w A = lam w
    lres = np.abs(Vinv @ A - lam[:, :, None] * Vinv).max(axis=(1, 2))
    assert np.all(lres <= 1e-12 * scale * np.abs(Vinv).max(axis=(1, 2)))
    # the same basis as LAPACK's, up to each column's scale: the inverses' products agree;
    # the columns of a nearly repeated pair (gap below 1e-6 of the largest rate: the truck's
    # rigid-body pair) are determined only to eps |A| / gap, by LAPACK as well
    lam0, V0 = np.linalg.eig(A)
    for b in range(A.shape[0]):
        order = [int(np.argmin(np.abs(lam0[b] - x))) for x in lam[b]]
        assert sorted(order) == list(range(A.shape[-1]))  # distinct eigenvalues here
        P = V0[b][:, order]
        ratio = np.linalg.inv(P) @ V[b]
        off = np.abs(ratio - np.diag(np.diag(ratio))).max(axis=0)
        gap = np.abs(lam[b][:, None] - lam[b][None, :]) + np.diag(np.full(lam.shape[1], np.inf))
        gap = gap.min(axis=1)
        close = gap < 1e-6 * np.abs(lam[b]).max()
        tol = 1e-14 * np.linalg.cond(P, 1) + np.where(
            close, 10 * np.finfo(float).eps * np.abs(A[b]).sum(axis=0).max() / gap, 0.0)
        assert np.all(off <= tol), (b, off, tol)
        assert case != "truck driveline" or close.sum() == 2  # the pair, and it alone


@pytest.mark.parametrize("case", list(CASES))
def test_measures_equal_the_full_decomposition(case, monkeypatch):
    model, d = CASES[case]()
    signals = [s for s in model.signal_names if s.startswith("T")][:3]
    ms = [f"{k}_{s}" for s in signals for k in ("std", "ptp", "mean")]
    fast, ok = evaluate(model, d, SPEEDS, ms)
    _full_path(monkeypatch)
    ref, ok_ref = evaluate(model, d, SPEEDS, ms)
    assert ok.all() and ok_ref.all()
    for m in ms:
        scale = np.abs(ref[m]).max() if m.startswith("mean") else np.abs(ref[m])
        np.testing.assert_array_less(np.abs(fast[m] - ref[m]), 1e-11 * scale + 1e-300,
                                     err_msg=m)


def triplet_absorbers() -> dict:
    """Three identical tuned masses on one inertia: their two relative motions (a - b,
    b - c, the host at rest) share one eigenvalue pair, an eigenspace of two dimensions that
    one inverse iteration cannot span."""
    tmd = [{"name": f"T{x}", "between": ["s", x], "k": 6000.0, "c": 0.3} for x in "abc"]
    return {"name": "triplets", "engine": "p",
            "inertias": [{"name": "p", "J": 1.2}, {"name": "s", "J": 0.6},
                         *({"name": x, "J": 0.05} for x in "abc")],
            "couplings": [{"name": "Tf", "between": ["p", "s"], "k": 12000.0, "c": 20.0},
                          *tmd, {"name": "Tg", "between": ["s", "drive"], "k": 1e5, "c": 0.1}]}


def test_repeated_eigenvalues_take_the_full_decomposition(monkeypatch):
    model = from_dict(triplet_absorbers())
    system = model.assemble({})
    A = system.state_matrix()
    lam = np.linalg.eigvals(A).astype(complex)
    V, Vinv = np.empty(A.shape, complex), np.empty(A.shape, complex)
    symmetric_modes(0, system.batch, lam, system.M, system.C, system.K, V, Vinv, np.empty(1))
    # the condition from these rows says nothing (it is 14: they are not the inverse); the
    # probe sees it
    assert exact.inverse_residual(V, Vinv)[0] > 0.1
    lam1, V1, Vinv1, ok = exact.eigen(system)
    assert ok.all()
    assert exact.inverse_residual(V1, Vinv1)[0] < 1e-14
    np.testing.assert_allclose(np.abs(A @ V1 - V1 * lam1[:, None, :]).max(), 0.0,
                               atol=1e-12 * np.abs(A).max())
    np.testing.assert_allclose(Vinv1 @ V1, np.broadcast_to(np.eye(10), V1.shape), atol=1e-10)
    ms = ["std_Tg", "ptp_Ta", "std_Tb", "ptp_Tf", "std_Tc"]
    fast, _ = evaluate(model, {}, SPEEDS, ms)
    _full_path(monkeypatch)
    ref, _ = evaluate(model, {}, SPEEDS, ms)
    for m in ms:
        np.testing.assert_allclose(fast[m], ref[m], rtol=1e-12, err_msg=m)


def test_symmetry_is_judged_to_1e_14_of_each_matrixs_largest_entry():
    """The documented tolerance (SYMMETRY_TOL of each matrix's largest entry): K = [[1e6, 1],
    [1 + d, 1]] is symmetric for d = 5e-9 (half of 1e-14 x 1e6), though d is far above
    1e-14 of the entries of its own row, and not for d = 2e-8; per design of a batch, so a
    second design 1e3 times stiffer does not loosen the first's tolerance."""
    system = from_dict(chain(2)).assemble(chain_designs(2, 2, 6))

    def with_k(*ds):
        K = np.array([[[1e6 * f, 1.0], [1.0 + d, 1.0]] for f, d in zip((1.0, 1e3), ds,
                                                                       strict=True)])
        return dataclasses.replace(system, K=K, M=np.broadcast_to(np.eye(2), K.shape).copy(),
                                   C=np.zeros_like(K))

    assert exact._symmetric(with_k(5e-9, 0.0))
    assert not exact._symmetric(with_k(2e-8, 0.0))
    assert not exact._symmetric(with_k(0.0, 2e-5))  # 2e-5 > 1e-14 x 1e9
    assert exact._symmetric(with_k(0.0, 5e-6))


def test_a_non_symmetric_system_takes_the_full_decomposition(monkeypatch):
    model = from_dict(chain(5))
    system = model.assemble(chain_designs(5, 3, 6))
    K = system.K.copy()
    K[:, 0, 1] *= 1.01  # not a network of springs: K != K^T
    bent = dataclasses.replace(system, K=K)
    assert not exact._symmetric(bent) and exact._symmetric(system)
    called = []
    monkeypatch.setattr(exact, "_symmetric_eigen", lambda *a: called.append(1))
    lam, V, _, ok = exact.eigen(bent)
    assert ok.all() and not called
    A = bent.state_matrix()
    np.testing.assert_allclose(np.abs(A @ V - V * lam[:, None, :]).max(), 0.0,
                               atol=1e-12 * np.abs(A).max())


@pytest.mark.parametrize("dof", [exact.SYMMETRIC_MIN_DOF - 1, exact.SYMMETRIC_MIN_DOF])
def test_symmetric_networks_of_the_minimum_size_and_up_take_the_symmetric_path(dof, monkeypatch):
    """The documented threshold: ``SYMMETRIC_MIN_DOF`` dof or more take the symmetric path,
    fewer take LAPACK's; both give eigenpairs of A."""
    system = from_dict(chain(dof)).assemble(chain_designs(dof, 3, 7))
    assert system.dof == dof and exact._symmetric(system)
    called = []
    real = exact._symmetric_eigen
    monkeypatch.setattr(exact, "_symmetric_eigen", lambda *a: called.append(1) or real(*a))
    lam, V, _, ok = exact.eigen(system)
    assert ok.all() and bool(called) == (dof >= exact.SYMMETRIC_MIN_DOF)
    A = system.state_matrix()
    np.testing.assert_allclose(np.abs(A @ V - V * lam[:, None, :]).max(), 0.0,
                               atol=1e-12 * np.abs(A).max())


def test_bandwidth_is_the_farthest_non_zero_entry_from_the_diagonal():
    n = 6
    M, C, K = np.eye(n), np.zeros((n, n)), np.zeros((n, n))
    assert bandwidth(M, C, K) == 0
    K[1, 2] = K[2, 1] = 1.0
    assert bandwidth(M, C, K) == 1
    C[0, 3] = 1.0
    assert bandwidth(M, C, K) == 3
    M[5, 0] = 1e-300
    assert bandwidth(M, C, K) == 5


@pytest.mark.parametrize("bw", [0, 1, 2, 5])
def test_banded_solve_equals_lapack(bw):
    rng = np.random.default_rng(bw)
    n = 6
    for _ in range(20):
        Z = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
        Z[np.abs(np.subtract.outer(np.arange(n), np.arange(n))) > bw] = 0.0
        # small diagonals force row swaps within the band
        Z[np.arange(n), np.arange(n)] *= rng.choice([1e-3, 1.0], n)
        F = rng.normal(size=n) + 1j * rng.normal(size=n)
        X = np.empty(n, complex)
        _solve(Z.copy(), F.copy(), X, bw)
        np.testing.assert_allclose(X, np.linalg.solve(Z, F), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("n", [2, 5])
def test_null_vector_solves_the_qep_with_its_largest_entry_1(n):
    """``_null_vector``'s contract, for each eigenvalue (LAPACK's, Im > 0) of random chains:
    ``Q(lambda) x = 0`` to rounding (backward error, ``Q = lambda^2 M + lambda C + K`` written
    out here) and ``x`` scaled to a largest entry of 1 in |re| + |im| (the scale inverse
    iteration keeps between its solves; complex entries, so |re| - |im| would not be 1)."""
    system = from_dict(chain(n)).assemble(chain_designs(n, 6, 30 + n))
    lam_all = np.linalg.eigvals(system.state_matrix())
    Q, piv, x = np.empty((n, n), complex), np.empty(n, np.int64), np.empty(n, complex)
    checked = 0
    for b in range(system.batch):
        M, C, K = system.M[b], system.C[b], system.K[b]
        bw = bandwidth(M, C, K)
        for lam in lam_all[b][lam_all[b].imag > 0]:
            _null_vector(lam, M, C, K, bw, Q, piv, x)
            Z = lam * lam * M + lam * C + K
            size = np.abs(x.real) + np.abs(x.imag)
            assert size.max() == pytest.approx(1.0, rel=1e-14, abs=0)
            assert np.abs(x.imag).max() > 1e-6  # a complex vector: the two scales differ
            back = np.abs(Z @ x).max() / (np.abs(Z).sum(axis=1).max() * np.abs(x).max())
            assert back < 1e-12, (b, lam, back)
            checked += 1
    assert checked >= 6 * (n - 1)  # underdamped pairs in every design


@pytest.mark.parametrize("bw", [1, 2, 3, 7])
def test_qep_factors_solve_like_lapack(bw):
    """``_factor`` / ``_solve`` of the symmetric path's inverse iteration: lambda^2 M + lambda C
    + K of symmetric banded M, C, K, solved against ``np.linalg.solve``. Half the cases have
    zero diagonals at an imaginary lambda (K_jj = w^2 M_jj, C_jj = 0 with lambda = i w): only
    partial pivoting over the whole band below the diagonal solves those to rounding."""
    rng = np.random.default_rng(10 + bw)
    n = 8
    band = np.abs(np.subtract.outer(np.arange(n), np.arange(n))) <= bw

    def sym(scale):
        X = rng.uniform(-1, 1, (n, n)) * scale * band
        return X + X.T

    for case in range(20):
        M, C, K = sym(0.1) + np.eye(n), sym(1.0), sym(10.0) + 40 * np.eye(n)
        lam = complex(rng.normal(-1, 0.5), rng.normal(0, 6))
        if case % 2:
            w = 5.0 + case
            lam = 1j * w
            for j in rng.choice(n, 3, replace=False):
                C[j, j], K[j, j] = 0.0, w * w * M[j, j]
        Z = lam * lam * M + lam * C + K
        Q = np.zeros((n, n), complex)
        piv = np.zeros(n, np.int64)
        _factor(lam, M, C, K, bw, Q, piv)
        F = rng.normal(size=n) + 1j * rng.normal(size=n)
        x = F.copy()
        qep_solve(Q, piv, bw, x)
        ref = np.linalg.solve(Z, F)
        assert np.max(np.abs(x - ref)) <= 1e-11 * np.max(np.abs(ref)), (case, lam)


@pytest.mark.parametrize("x", [-1.0 + 300.0j, -1.0 - 300.0j, -250.0 + 0.5j, -40.0 + 0j])
def test_apart_is_the_gap_relative_to_the_modulus_and_the_scale(x):
    """``_apart``'s documented gap, MIN_GAP (|x| + lambda_s), with lambda_s small against |x|
    (so the modulus sets it) and 10 times |x| (so the network's scale sets it), in each
    direction of the complex plane."""
    for scale in (1.0, 10.0 * abs(x)):
        gap = MIN_GAP * (abs(x) + scale)
        for u in (1.0, -1.0, 1j, -1j, (1 + 1j) / np.sqrt(2)):
            lam = np.array([5.0 + 0j, x + 0.9 * gap * u, -7.0 + 1.0j])
            assert not _apart(lam, 3, x, scale)
            assert _apart(lam, 1, x, scale)  # only the first one compared
            lam[1] = x + 1.1 * gap * u
            assert _apart(lam, 3, x, scale)


def test_conjugate_partners():
    lam = np.array([-1 + 5j, -1 - 5j, -3 + 0j, -2 - 1j, 0j, -2 + 1j])
    part = np.empty(6, np.int64)
    conjugate_partners(lam, part)
    assert list(part) == [1, 0, 2, 5, 4, 3]
    lam[1] = -1 - 5.000000001j  # no exact conjugate: nothing is taken from a partner
    conjugate_partners(lam, part)
    assert list(part) == [-1] * 6


def test_an_inexact_inverse_is_refined_and_what_is_left_counted():
    """An inverse off by 1e-7 (relative; the probe says so) would reconstruct a start off by
    as much: one step of iterative refinement of the modal start leaves 1e-14, in the moments
    kernel (std, mean) and in the exponential sums of the extrema and time series alike.
    Off by 1e-4 it leaves 1e-8: the error estimate must say so (and bound the actual error),
    and the designs fail."""
    from tvaopt.scenario import Scenario
    from tvaopt.solvers._forcing import Outputs
    model = from_dict(chain(6))
    system = model.assemble(chain_designs(6, 3, 8))
    out = Outputs.signals(system, system.signal_rows(["Tg", "T0"]))
    omega = (SPEEDS * np.pi / 30)[None]
    sc = Scenario()
    eig = lam, V, Vinv, ok = exact.eigen(system)
    mean0, std0, err0, ok0 = exact.moments(system, omega, sc, out, eig)
    assert ok0.all() and err0.max() < 1e-11
    assert np.all(exact.inverse_residual(V, Vinv) <= exact.REFINE_RESIDUAL)  # not refined
    t = sc.t_start + np.linspace(0.0, sc.duration, 37)
    ref = exact.transient_expsum(system, omega, sc, out, eig)[0].on_grid(t)
    noise = np.random.default_rng(0).standard_normal(Vinv.shape)
    for bend, flagged in ((1e-7, False), (1e-4, True)):
        bent = Vinv * (1 + bend * noise)
        assert np.all(exact.inverse_residual(V, bent) > 100 * exact.REFINE_RESIDUAL)
        mean1, std1, err1, ok1 = exact.moments(system, omega, sc, out, (lam, V, bent, ok))
        actual = np.abs(std1 - std0) / std0
        assert np.all(actual <= np.maximum(err1, 1e-13))  # the estimate bounds the error
        if flagged:
            assert np.all(err1.min(axis=(1, 2)) > exact.MAX_REL_ERROR) and not ok1.any()
            continue
        # 10x below the failure threshold. (The estimate grows as the probe's residual
        # squared, and that residual depends on the modes' order and the eigenvectors'
        # arbitrary phases: for this bend, 0.9e-11 to 1.5e-11 over four noise draws with
        # LAPACK's eigenvalues, 1.5e-11 to 3.8e-11 with the refined ones, 1.1e-11 and
        # 3.2e-11 for the first draw with the modes sorted; a bound of 1e-11 held for the
        # first draw in LAPACK's order only.)
        assert ok1.all() and err1.max() < 0.1 * exact.MAX_REL_ERROR
        np.testing.assert_allclose(std1, std0, rtol=1e-12)
        np.testing.assert_allclose(mean1, mean0, rtol=0, atol=1e-12 * np.abs(std0).max())
        series = exact.transient_expsum(system, omega, sc, out, (lam, V, bent, ok))[0]
        np.testing.assert_allclose(series.on_grid(t), ref, rtol=0,
                                   atol=1e-12 * np.abs(ref).max())


def test_eigenpairs_off_by_more_than_rounding_take_the_full_decomposition(monkeypatch):
    """The right vectors carry the response (refining the start mends only the inverse), so
    the symmetric path checks each pair's backward error: eigenvalues off by 1e-9 (relative;
    LAPACK's are backward stable) give vectors of a nearby pencil, which the check sees
    (the probe alone would pass them), and the design takes the full decomposition."""
    model = from_dict(chain(8))
    system = model.assemble(chain_designs(8, 4, 9))
    good = exact.eigen(system)
    true_eigvals = np.linalg.eigvals
    true_refined = exact.refined_eigenvalues

    def refined_off(lo, hi, M, C, K, w2, X0, cm, lam, ok):
        true_refined(lo, hi, M, C, K, w2, X0, cm, lam, ok)
        lam[lo:hi] *= 1 + 1e-9

    monkeypatch.setattr(np.linalg, "eigvals", lambda A: true_eigvals(A) * (1 + 1e-9))
    monkeypatch.setattr(exact, "refined_eigenvalues", refined_off)
    _, V, Vinv, back = exact._symmetric_eigen(system, system.state_matrix())
    assert np.all(back > 100 * exact.MAX_BACKWARD_ERROR)  # 8.9e-10 to 1.5e-9
    assert np.all(exact.inverse_residual(V, Vinv) <= exact.MAX_PROBE_RESIDUAL)
    lam1, V1, _, ok = exact.eigen(system)
    assert ok.all()
    # (the full decomposition lists them in LAPACK's order)
    np.testing.assert_allclose(np.sort(lam1, axis=-1), np.sort(good[0], axis=-1), rtol=1e-13)
    A = system.state_matrix()
    assert np.abs(A @ V1 - V1 * lam1[:, None, :]).max() <= 1e-13 * np.abs(A).max()


REFINED_CASES = {
    **CASES,
    "undamped chain": lambda: (from_dict(chain(8)), chain_designs(8, 5, 11, c_max=0.0)),
    "heavily damped chain of 16": lambda: (from_dict(chain(16)),
                                           chain_designs(16, 40, 12, c_max=500.0)),
    "repeated pair": lambda: (from_dict(triplet_absorbers()), {}),
    # 11 of these 200 designs have a pair that two starts converge to (close undamped modes
    # coupled by damping): the pair it hides is recovered from the traces (_hidden_pair)
    "benchmark chain of 16": lambda: (from_dict(chain(16)), chain_designs(16, 200, 22)),
    # overdamped modes the refinement keeps: real starts (modal damping ratio 1 to 2), complex
    # starts that land on the real axis, real starts that leave it
    "moderately overdamped chain": lambda: (from_dict(chain(4)),
                                            chain_designs(4, 200, 31, c_max=200.0)),
}


def _refine(system):
    from tvaopt.solvers._qep import refined_eigenvalues
    w2, X0, cm, finite = exact._undamped_modes(system)
    lam = np.empty((system.batch, 2 * system.dof), complex)
    good = np.zeros(system.batch, dtype=bool)
    refined_eigenvalues(0, system.batch, system.M, system.C, system.K, w2, X0, cm, lam, good)
    return lam, good & finite


@pytest.mark.parametrize("case", list(REFINED_CASES))
def test_refined_eigenvalues_are_lapacks_in_its_layout_or_flagged(case):
    """Each design's 2n refined eigenvalues are LAPACK's (matched one to one, to 1e-12 of
    the largest), conjugate pairs adjacent with the positive imaginary part first and real
    ones exactly real; or the design is flagged for LAPACK. The modal starts are poor for
    heavy, non-proportional damping: those chains may be flagged in every design; the
    repeated pair and the networks with a rigid-body mode (on a road load) must be."""
    model, d = REFINED_CASES[case]()
    system = model.assemble(d)
    lam, good = _refine(system)
    ref = np.linalg.eigvals(system.state_matrix())
    if case in ("repeated pair", "road-load chain", "truck driveline"):
        assert not good.any()  # one pair found twice, or an eigenvalue 0: LAPACK's
        return
    if "damped" not in case:
        assert good.mean() >= 0.5, good
    if case == "moderately overdamped chain":
        assert np.sum(good & np.any(lam.imag == 0, axis=1)) >= 20  # real pairs kept
        # complex starts that land on the real axis with |Im| up to 1e-12 (REAL_TOL of
        # |lambda| + lambda_s, not of 1): kept as two real eigenvalues
        assert good[[109, 125, 173]].all()
    for b in np.flatnonzero(good):
        tol = 1e-12 * np.abs(ref[b]).max()
        left = list(ref[b])
        for x in lam[b]:
            i = int(np.argmin(np.abs(np.array(left) - x)))
            assert abs(left[i] - x) <= tol, (case, b, x, left[i])
            left.pop(i)
        j = 0
        while j < lam.shape[1]:
            if lam[b, j].imag == 0:
                j += 1
                continue
            assert lam[b, j].imag > 0 and lam[b, j + 1] == np.conj(lam[b, j]), (case, b, j)
            j += 2


def test_a_heavily_damped_mode_below_1_rad_s_is_flagged_by_its_damping_ratio():
    """ZETA_MAX is a bound on the modal damping ratio c_j / (2 omega_j), also for a mode
    below 1 rad/s (omega_j^2 < 1, where omega_j > omega_j^2): two inertias of 1 kg m^2, one on
    a soft spring to the drive (k = 0.25, so omega^2 = 0.125 for both together) with c_j =
    c x_a^2 = c / 2 on that mode, and 1e4 N m/rad between them. c = 3 gives a ratio of 2.1:
    flagged for LAPACK; c = 1, a ratio of 0.71: refined, to LAPACK's eigenvalues."""
    def network(c):
        return from_dict({"name": "slow", "engine": "a",
                          "inertias": [{"name": "a", "J": 1.0}, {"name": "b", "J": 1.0}],
                          "couplings": [{"name": "Ta", "between": ["a", "drive"], "k": 0.25,
                                         "c": c},
                                        {"name": "Tb", "between": ["a", "b"], "k": 1e4,
                                         "c": 0.0}]}).assemble({})

    w2, _, cm, _ = exact._undamped_modes(network(3.0))
    assert w2[0, 0] < 1.0 and cm[0, 0] / (2 * np.sqrt(w2[0, 0])) > ZETA_MAX > cm[0, 0] / 2
    assert not _refine(network(3.0))[1].any()
    lam, good = _refine(network(1.0))
    assert good.all()
    ref = np.linalg.eigvals(network(1.0).state_matrix()[0])
    np.testing.assert_allclose(np.sort_complex(lam[0]), np.sort_complex(ref), rtol=1e-12,
                               atol=1e-12 * np.abs(ref).max())


def test_a_nearly_repeated_slow_pair_is_flagged_by_the_networks_scale():
    """MIN_GAP is relative to |lambda| + lambda_s (the network's frequency scale), not to
    |lambda| alone: three tuned masses at 11 rad/s on a network whose fastest mode is 433
    rad/s, one of them 3e-7 stiffer, split their anti-phase pair by 1.1e-6 rad/s: above
    MIN_GAP |lambda| (1.1e-7) but within MIN_GAP (|lambda| + lambda_s) (4.4e-6), so the
    design is flagged for LAPACK (its eigenvectors would lose eps |A| / gap); 1e-4 stiffer,
    the pair is kept."""
    for split, flagged in ((3e-7, True), (1e-4, False)):
        net = triplet_absorbers()
        for c, k in zip(net["couplings"][1:4], (6.0, 6.0, 6.0 * (1 + split)), strict=True):
            c["k"] = k
        system = from_dict(net).assemble({})
        ref = np.linalg.eigvals(system.state_matrix())[0]
        up = np.sort_complex(ref[ref.imag > 0])
        j = int(np.argmin(np.abs(np.diff(up))))
        gap, size = abs(up[j + 1] - up[j]), abs(up[j])
        if flagged:
            assert MIN_GAP * size < gap < MIN_GAP * (size + np.abs(ref).max()) / 2
        _, good = _refine(system)
        assert good[0] != flagged, (split, gap)


def test_refined_eigenvalues_of_the_benchmark_chains_need_lapack_rarely():
    """The path pays off only if most designs converge: of 200 designs of the chains of 8
    and 16 in ``benchmarks/bench_kernels.py``'s ranges, at least 98% need no LAPACK (100% and
    99%; 99% and 94.5% before a pair found twice was recovered from the traces)."""
    for n, seed in ((8, 21), (16, 22)):
        system = from_dict(chain(n)).assemble(chain_designs(n, 200, seed))
        _, good = _refine(system)
        assert good.mean() >= 0.98, (n, good.mean())


def _leave_out(up: np.ndarray, p: int, rows: int, b: int) -> np.ndarray:
    """(rows, 2n) eigenvalues with row ``b`` holding the pairs ``up`` (n,) but pair ``p``,
    each as lambda, conj(lambda), and two empty slots at the end, NaN (they must not be read:
    in ``refined_eigenvalues`` they are uninitialised memory)."""
    lam = np.zeros((rows, 2 * up.size), complex)
    rest = np.delete(up, p)
    lam[b, :-2] = np.column_stack([rest, rest.conj()]).ravel()
    lam[b, -2:] = np.nan
    return lam


@pytest.mark.parametrize(("n", "slow"), [(5, 1.0), (16, 1.0), (5, 1e-3)])
def test_a_missing_pair_is_recovered_from_the_traces(n, slow):
    """``_hidden_pair`` against LAPACK: each complex pair of a design in turn left out of
    LAPACK's eigenvalues, the other 2n - 2 given, comes back to 1e-12 of the largest (its
    start from tr A and tr A^2, ``_missing_pair``, to 1e-12 already; then refined from the
    shape of the undamped mode nearest it); also for a network ``slow`` times slower
    (stiffnesses times slow^2, dampings times slow: the eigenvalues times slow, down to 0.03
    rad/s), whose pairs' Im^2 are of order 1e-3 to 10."""
    from tvaopt.solvers._qep import _hidden_pair, _missing_pair
    d = chain_designs(n, 4, 40 + n)
    d = {k: v * (slow**2 if k[0] == "k" else slow if k[0] == "c" else 1.0) for k, v in d.items()}
    system = from_dict(chain(n)).assemble(d | {"kv": 1e5 * slow**2, "cv": 0.1 * slow})
    w2, X0, cm, finite = exact._undamped_modes(system)
    assert finite.all()
    ref = np.linalg.eigvals(system.state_matrix())
    Q, piv = np.empty((n, n), complex), np.empty(n, np.int64)
    x, y = np.empty(n, complex), np.empty(n, complex)
    for b in range(system.batch):
        up = ref[b][ref[b].imag > 0]
        assert up.size == n  # every mode underdamped: n pairs
        scale = np.abs(ref[b]).max()
        for p in range(n):
            lam = _leave_out(up, p, system.batch, b)
            re, im2 = _missing_pair(b, system.C, w2, X0, cm, lam, 1)
            start = complex(re, np.sqrt(im2))
            assert abs(start - up[p]) <= 1e-12 * scale, (b, p, start, up[p])  # the sums alone
            j = int(np.argmin(np.abs(np.sqrt(w2[b]) - abs(up[p]))))
            assert _hidden_pair(b, j, system.M, system.C, system.K, w2, X0, cm, lam, 1, scale,
                                Q, piv, x, y), (b, p)
            assert abs(lam[b, -2] - up[p]) <= 1e-12 * scale, (b, p, lam[b, -2], up[p])
            assert lam[b, -2].imag > 0 and lam[b, -1] == np.conj(lam[b, -2])


def test_a_repeated_pair_left_out_once_is_flagged():
    """Three identical tuned masses: their two anti-phase motions share one pair. With one copy
    of it left out, the traces point back at the copy given, so the design is flagged for
    LAPACK (one eigenvector for two eigenvalues would not invert)."""
    from tvaopt.solvers._qep import _hidden_pair
    system = from_dict(triplet_absorbers()).assemble({})
    n = system.dof
    w2, X0, cm, _ = exact._undamped_modes(system)
    ref = np.linalg.eigvals(system.state_matrix())[0]
    up = ref[ref.imag > 0]
    d = np.where(np.eye(up.size, dtype=bool), np.inf, np.abs(up[:, None] - up[None, :]))
    p, q = np.unravel_index(np.argmin(d), d.shape)
    assert d[p, q] <= 1e-10 * abs(up[p])  # repeated to rounding
    lam = _leave_out(up, p, 1, 0)
    j = int(np.argmin(np.abs(np.sqrt(w2[0]) - abs(up[p]))))
    Q, piv = np.empty((n, n), complex), np.empty(n, np.int64)
    x, y = np.empty(n, complex), np.empty(n, complex)
    bw = int(bandwidth(system.M[0], system.C[0], system.K[0]))
    assert not _hidden_pair(0, j, system.M, system.C, system.K, w2, X0, cm, lam, bw,
                            np.abs(ref).max(), Q, piv, x, y)
    other = int(np.argmax(np.abs(up - up[p])))  # a simple pair comes back
    lam = _leave_out(up, other, 1, 0)
    j = int(np.argmin(np.abs(np.sqrt(w2[0]) - abs(up[other]))))
    assert _hidden_pair(0, j, system.M, system.C, system.K, w2, X0, cm, lam, bw,
                        np.abs(ref).max(), Q, piv, x, y)
    assert abs(lam[0, -2] - up[other]) <= 1e-12 * np.abs(ref).max()


def test_undamped_modes_of_a_non_diagonal_mass_matrix_and_of_bad_designs():
    """A pendulum couples the mass matrix (Cholesky instead of the diagonal's square root):
    the start shapes are still M-orthonormal modes of K; a design with non-finite matrices is
    marked; a mass matrix that is not positive definite gives no starts at all."""
    from tvaopt.model import dmf_cpva
    system = dmf_cpva().assemble({"Jp": 1.8, "Js": 0.9, "k1": 12732.0, "c1": 30.0, "m_p": 0.4,
                                  "r_p": 0.02, "n_p": 3.0, "c_p": 0.01, "N_p": 4.0},
                                 np.array([120.0]))
    assert np.count_nonzero(system.M[0] - np.diag(np.diag(system.M[0]))) > 0
    w2, X0, cm, finite = exact._undamped_modes(system)
    X = X0[0]
    np.testing.assert_allclose(X.T @ system.M[0] @ X, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(X.T @ system.K[0] @ X, np.diag(w2[0]), atol=1e-9 * w2.max())
    np.testing.assert_allclose(cm[0], np.diag(X.T @ system.C[0] @ X), rtol=1e-12)
    assert finite.all()
    bad = dataclasses.replace(system, K=np.where(True, np.nan, system.K))
    assert not exact._undamped_modes(bad)[3].any()
    M = system.M.copy()
    M[0, 2, 2] = -1.0
    assert exact._undamped_modes(dataclasses.replace(system, M=M)) is None


def test_the_functional_roots_have_no_cancellation():
    """a x^2 + b x + c = 0 by q = -(b + sign sqrt(b^2 - 4ac)) / 2, roots q/a and c/q: both
    roots to rounding where the textbook formula loses the small one entirely (b^2 >> 4ac),
    for real and complex coefficients, and a double root at 0."""
    from tvaopt.solvers._qep import _roots
    for a, b, c, want in ((1.0, 1e8, 1.0, (-1e8, -1e-8)), (2.0, -3e9, 4.0, (1.5e9, 4.0 / 3e9)),
                          (1.0, 2.0 + 1e7j, 3.0, None), (1.0, 0.0, 4.0, (2j, -2j))):
        r = _roots(complex(a), complex(b), complex(c))
        for x in r:  # each is a root to rounding
            assert abs(a * x * x + b * x + c) <= 1e-15 * max(abs(b * x), abs(c), abs(a * x * x))
        if want is not None:
            for w in want:
                assert min(abs(x - w) for x in r) <= 1e-15 * abs(w)
        assert r[0] * r[1] == pytest.approx(c / a, rel=1e-14)  # product of the roots
    assert _roots(1.0 + 0j, 0j, 0j) == (0j, 0j)
