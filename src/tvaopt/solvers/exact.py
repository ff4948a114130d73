"""The ``exact`` solver: closed-form response of the linear time-invariant drivetrain.

Particular part by complex frequency response, homogeneous part by eigen-decomposition of the
state matrix, vectorised over a batch of designs x speeds:

.. math::

    \\mathbf z(t) = \\mathbf z_{st} + \\sum_h \\mathrm{Re}(\\mathbf Z_h e^{i\\Omega_h t})
    + \\mathbf V e^{\\Lambda t} \\mathbf V^{-1} \\mathbf z_{h}(0),
    \\qquad \\mathbf A = \\begin{bmatrix} 0 & \\mathbf I \\\\ -\\mathbf M^{-1}\\mathbf K &
    -\\mathbf M^{-1}\\mathbf C \\end{bmatrix} = \\mathbf V \\Lambda \\mathbf V^{-1}.

The window standard deviation has a closed form, so the ``std_*`` measures need no time grid:
:mod:`._moments` evaluates it in a compiled kernel (:mod:`._expsum` keeps the NumPy form), and
:mod:`._extrema` finds the extrema in continuous time. A design whose eigenbasis is
(numerically) defective, i.e. damping within rounding of critical, cannot be represented this
way, and one whose eigenvalues spread over so many decades that the closed form loses accuracy
(estimated rounding error of a std above :data:`MAX_REL_ERROR`; e.g. a 1e12 1/s mode beside
a 200 1/s one) is not trusted: both are reported per the ``errors`` policy (raise
:class:`~tvaopt.errors.SimulationError`, or NaN for that design: a failed design).

Symmetric networks of :data:`SYMMETRIC_MIN_DOF` or more degrees of freedom take only the
eigenvalues from LAPACK, and the eigenvectors and their inverse from the quadratic eigenvalue
problem :math:`(\\lambda^2\\mathbf M + \\lambda\\mathbf C + \\mathbf K)\\mathbf x = 0`
(:mod:`tvaopt.solvers._qep`), checked design by design (:func:`eigen`).

Threads: ranges of a batch's designs (moments, the symmetric path) and rows (extrema) run
on Python threads, in kernels that release the GIL, and the eigen-decompositions and
inverses of a large batch are split over as many (LAPACK releases the GIL too);
``numba.set_num_threads(1)`` makes it serial, with the same numbers (each design is computed
alone either way). See :mod:`tvaopt.solvers._threads`.
"""

from __future__ import annotations

import numpy as np

from tvaopt.errors import SimulationError
from tvaopt.model.network import LinearSystem
from tvaopt.scenario import Scenario
from tvaopt.solvers._expsum import ExpSum
from tvaopt.solvers._forcing import Outputs, harmonic_response, harmonics, static_state
from tvaopt.solvers._moments import EPS, transient_moments
from tvaopt.solvers._qep import refined_eigenvalues, symmetric_modes
from tvaopt.solvers._threads import run_rows, thread_map, threads

MAX_EIGVEC_CONDITION = 1e10
"""At this condition number (1-norm) of the eigenvector matrix or above a design is reported
as failed."""
MAX_REL_ERROR = 1e-9
"""Above this estimated relative rounding error of a std measure (see
:mod:`tvaopt.solvers._moments`) a design is reported as failed: the closed form is then not
accurate enough to be trusted (eigenvalues spread over many decades, or a variance that is a
small difference of large window means)."""


def _scaled_inverse(lam: np.ndarray, V: np.ndarray, Vinv: np.ndarray) -> np.ndarray:
    """:math:`|\\mathbf V_s^{-1}|` (B, 2n, 2n) for the basis :math:`\\mathbf V_s` in coordinates
    :math:`[\\mathbf x; \\dot{\\mathbf x}/\\omega_r]`, :math:`\\omega_r = \\max|\\lambda|`, with
    columns of unit 1-norm."""
    n = V.shape[-1] // 2
    w = np.max(np.abs(lam), axis=-1)
    d = np.ones(lam.shape)
    d[:, n:] = 1.0 / np.where(w > 0, w, 1.0)[:, None]
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        col = np.sum(np.abs(V) * d[:, :, None], axis=-2)  # 1-norms of the scaled columns
        return np.abs(Vinv) * col[:, :, None] / d[:, None, :]


def condition(lam: np.ndarray, V: np.ndarray, Vinv: np.ndarray) -> np.ndarray:
    """Condition number (B,) of the eigenbasis, from the inverse that is computed anyway.

    The 1-norm condition number (an SVD, as ``np.linalg.cond``, would cost a quarter of a
    single-speed evaluation) of the basis in scaled coordinates :math:`[\\mathbf x;
    \\dot{\\mathbf x}/\\omega_r]`, :math:`\\omega_r = \\max|\\lambda|`, with unit columns:
    so it measures how close to dependent the modes are, not the ratio of rates to angles or
    the arbitrary scaling of each eigenvector. Modes of rates spread over many decades come
    close to dependent in these coordinates (the slow modes' rate parts shrink by the spread).
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return np.max(np.sum(_scaled_inverse(lam, V, Vinv), axis=-2), axis=-1)


def mode_condition(lam: np.ndarray, V: np.ndarray, Vinv: np.ndarray) -> np.ndarray:
    """Condition of each mode (B, 2n): the 1-norm of its row of the scaled inverse (its left
    eigenvector against its unit right one, see :func:`condition`): how much rounding in the
    start or the basis its modal coordinate can pick up."""
    with np.errstate(over="ignore", invalid="ignore"):
        return np.sum(_scaled_inverse(lam, V, Vinv), axis=-1)


SPLIT_WORK = 50_000
"""Designs x (2n)^3 above which a batch's eigen-decompositions are split over the threads
(:func:`tvaopt.solvers._threads.thread_map`). Measured on 2 cores (``np.linalg.eig`` of
random matrices, split / serial): 100 x 4x4 0.48 / 0.42 ms, 100 x 6x6 0.88 / 0.77 ms (a
thread's start-up is more than the work), 2000 x 4x4 5.6 / 8.1 ms, 100 x 16x16 3.9 / 4.9 ms,
100 x 32x32 13.5 / 25.8 ms."""
SPLIT_INVERSE_SIZE = 32
"""Smallest basis (2n) whose inverses are split as well (past :data:`SPLIT_WORK`): smaller
ones gain nothing (1000 x 16x16 10.8 / 10.4 ms split / serial, 20000 x 4x4 17.2 / 12.4 ms;
100 x 32x32 3.5 / 6.1 ms)."""


SYMMETRIC_MIN_DOF = 4
"""Fewest degrees of freedom for which :func:`eigen` takes the symmetric path. Measured on 2
cores and 2 threads (std measures, 100 designs x 29 speeds, per design-speed, symmetric
against LAPACK path, two runs in one process each,
``benchmarks/bench_symmetric_path.py``): ``dmf`` (2 dof) 1.15-1.39 against
1.03-1.42 us, ``dmf_tmd`` (3) 1.54-1.59 against 1.68-1.72 us: no clear gain, so the paper's
networks keep LAPACK's path; chains of 16: 11.9 against 14.4 us."""
MAX_PROBE_RESIDUAL = 1e-8
"""Above this :func:`inverse_residual` the symmetric path's basis of a design is not trusted
and the full eigen-decomposition is taken (repeated eigenvalues, see
:mod:`tvaopt.solvers._qep`). Below it the rows are an inverse to that residual, and the
modal start is refined above :data:`REFINE_RESIDUAL`, which leaves its square (1e-16 at
most). Measured (``benchmarks/bench_symmetric_path.py``, ``tests/test_qep.py``): at most
2.2e-13 for the chains of ``benchmarks/bench_kernels.py``; 2.5e-12 for heavily damped
chains; 5e-11 to 1.6e-9 for the truck driveline (its rigid-body pair, 0 and -4e-3 1/s, is
nearly repeated against rates of 1e3 1/s; its std measures equal the full path's to 1.0e-12,
100 designs x 29 speeds); 0.9 for three identical tuned masses (a repeated pair)."""
MAX_BACKWARD_ERROR = 1e-12
"""Above this backward error of an eigenpair of the symmetric path,
:math:`\\|\\mathbf Q(\\lambda)\\mathbf x\\|_\\infty / (\\|\\mathbf Q(\\lambda)\\|_\\infty
\\|\\mathbf x\\|_\\infty)`, a design takes the full eigen-decomposition: the right vectors
carry the response (the refinement only mends the inverse), so they must be eigenvectors to
rounding whatever the probe says. Measured: at most 1.3e-14 for the chains of
``benchmarks/bench_kernels.py``, 3e-15 for the cases of ``tests/test_qep.py``; eigenvalues
off by 1e-9 relative give 8.9e-10 to 1.5e-9."""
REFINE_RESIDUAL = 1e-12
"""Above this :func:`inverse_residual` the modal coordinates of a design's start, :math:`\\mathbf
a = \\mathbf V^{-1}\\mathbf z_h(0)`, get one step of iterative refinement, :math:`\\mathbf a
\\mathrel{+}= \\mathbf V^{-1}(\\mathbf z_h(0) - \\mathbf V\\mathbf a)` (both in the moments
kernel and in the exponential sums of the extrema and time series): with :math:`\\mathbf V^{-1}
\\mathbf V = \\mathbf I - \\mathbf E` the refined coordinates are off by :math:`\\mathbf E^2`
instead of :math:`\\mathbf E`. Bases with a nearly repeated pair reach it on both paths, e.g.
the truck driveline's rigid-body pair: LAPACK's inverse of its basis left residuals of 7.7e-12
to 5.5e-11 on one host (AMD EPYC, family 23), whose first-order term made the error estimate
of one of six random designs exceed :data:`MAX_REL_ERROR` (1.03e-9, while its actual error
against a 50-digit evaluation was 9.4e-15; ``benchmarks/accuracy_flag.py``)."""
PROBE = np.exp(1j * (2.399963229728653 * np.arange(256) + 0.5))
"""Entries of the probe vector of :func:`inverse_residual` (unit moduli, scattered phases)."""
SYMMETRY_TOL = 1e-14
"""Relative asymmetry of ``M, C, K`` below which a network counts as symmetric."""


def _split(A: np.ndarray) -> list[np.ndarray]:
    """``A`` (B, m, m) in one chunk per thread, if the work is worth it (:data:`SPLIT_WORK`)."""
    n = min(threads(), A.shape[0])
    if n <= 1 or A.shape[0] * A.shape[-1] ** 3 < SPLIT_WORK:
        return [A]
    return np.array_split(A, n)


def _eig(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.linalg.eig`` of a batch, chunks on the threads (same numbers: design by design)."""
    parts = thread_map(np.linalg.eig, _split(A))
    if len(parts) == 1:
        return parts[0]
    return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))


def _inverse(V: np.ndarray) -> np.ndarray:
    try:
        chunks = _split(V) if V.shape[-1] >= SPLIT_INVERSE_SIZE else [V]
        parts = thread_map(np.linalg.inv, chunks)
        return parts[0] if len(parts) == 1 else np.concatenate(parts)
    except np.linalg.LinAlgError:  # an exactly singular basis: invert design by design
        out = np.full_like(V, np.nan)
        for b in range(V.shape[0]):
            try:
                out[b] = np.linalg.inv(V[b])
            except np.linalg.LinAlgError:
                pass
        return out


def inverse_residual(V: np.ndarray, Vinv: np.ndarray) -> np.ndarray:
    """:math:`\\|\\mathbf V^{-1}\\mathbf V\\mathbf u - \\mathbf u\\|_\\infty` (B,) for the
    probe :math:`\\mathbf u` of unit entries (:data:`PROBE`, repeated past its length): how
    far the inverse is from inverting the basis, in O(n^2) a design. The moments' error
    estimate counts it (:func:`moments`): the reconstructed start carries that relative
    error."""
    m = V.shape[-1]
    u = np.resize(PROBE, m)
    with np.errstate(invalid="ignore", over="ignore"):
        return np.max(np.abs((Vinv @ (V @ u[:, None]))[..., 0] - u), axis=-1)


def _residual_and_refine(V: np.ndarray, Vinv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`inverse_residual` (B,) and which designs' modal starts get one step of
    iterative refinement (B,): those above :data:`REFINE_RESIDUAL`."""
    res = inverse_residual(V, Vinv)
    with np.errstate(invalid="ignore"):
        return res, res > REFINE_RESIDUAL


def _symmetric(system: LinearSystem) -> bool:
    """Whether ``M``, ``C`` and ``K`` of every row are symmetric (to rounding: 1e-14 of each
    matrix's largest entry)."""
    for X in (system.M, system.C, system.K):
        scale = np.max(np.abs(X), axis=(1, 2), keepdims=True)
        if not np.all(np.abs(X - X.transpose(0, 2, 1)) <= SYMMETRY_TOL * scale):
            return False
    return True


def _full_eigen(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues, eigenvectors (``np.linalg.eig``) and the vectors' inverse, of a batch."""
    lam, V = _eig(A)
    return lam, V, _inverse(V)


def _undamped_modes(system: LinearSystem
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Start values for :func:`tvaopt.solvers._qep.refined_eigenvalues`: the undamped modes
    :math:`\\mathbf K\\boldsymbol\\phi = \\omega^2\\mathbf M\\boldsymbol\\phi`
    (``np.linalg.eigh`` of :math:`\\mathbf L^{-1}\\mathbf K\\mathbf L^{-T}`, :math:`\\mathbf
    M = \\mathbf L\\mathbf L^T`; :math:`\\mathbf L = \\mathbf M^{1/2}` for a diagonal M),
    ``(w2 (B, n), shapes (B, n, n), modal damping (B, n), finite (B,))``; None if some M is
    not positive definite. Designs with non-finite matrices get placeholders and
    ``finite`` False."""
    M, C, K = system.M, system.C, system.K
    n = system.dof
    eye = np.eye(n)
    finite = np.all(np.isfinite(M) & np.isfinite(C) & np.isfinite(K), axis=(1, 2))
    if not finite.all():
        M = np.where(finite[:, None, None], M, eye)
        C = np.where(finite[:, None, None], C, 0.0)
        K = np.where(finite[:, None, None], K, eye)
    d = np.einsum("bii->bi", M)
    if np.all(d > 0) and np.array_equal(M, d[:, :, None] * eye):
        li = 1.0 / np.sqrt(d)
        Kt = K * li[:, :, None] * li[:, None, :]
        Ct = C * li[:, :, None] * li[:, None, :]
        Lt = None
    else:
        try:
            Li = np.linalg.inv(np.linalg.cholesky(M))
        except np.linalg.LinAlgError:
            return None
        Lt = np.swapaxes(Li, 1, 2)
        Kt, Ct = Li @ K @ Lt, Li @ C @ Lt
    parts = thread_map(np.linalg.eigh, _split(Kt))
    w2 = np.concatenate([q[0] for q in parts])
    P = np.concatenate([q[1] for q in parts])
    X0 = li[:, :, None] * P if Lt is None else Lt @ P
    cm = np.sum(P * (Ct @ P), axis=1)  # diag(P^T Ct P)
    return w2, np.ascontiguousarray(X0), cm, finite


def symmetric_eigenvalues(system: LinearSystem, A: np.ndarray) -> np.ndarray:
    """Eigenvalues (B, 2n) of symmetric networks in LAPACK's layout: refined from the undamped
    modes (:func:`tvaopt.solvers._qep.refined_eigenvalues`), LAPACK's ``np.linalg.eigvals`` of
    the state matrices ``A`` for a design where that fails or that has a rigid-body mode."""
    lam = np.empty(A.shape[:2], dtype=complex)
    good = np.zeros(A.shape[0], dtype=bool)
    # no spring to the drive in any design: a rigid-body mode in each, which the refinement
    # leaves to LAPACK (_qep.RIGID_RATIO); skip the undamped modes then
    starts = _undamped_modes(system) if np.any(system.drive_k != 0) else None
    if starts is not None:
        w2, X0, cm, finite = starts
        f64 = np.ascontiguousarray
        run_rows(refined_eigenvalues, lam.shape[0], f64(system.M), f64(system.C),
                 f64(system.K), w2, X0, cm, lam, good)
        good &= finite
    if not good.all():
        bad = ~good
        lam[bad] = np.concatenate(thread_map(np.linalg.eigvals, _split(A[bad])))
    return lam


def _symmetric_eigen(system: LinearSystem, A: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """As :func:`_full_eigen`, for symmetric networks: the eigenvalues
    (:func:`symmetric_eigenvalues`), the vectors and their inverse from them
    (:func:`tvaopt.solvers._qep.symmetric_modes`), and each design's largest backward error
    of an eigenpair (B,)."""
    lam = symmetric_eigenvalues(system, A)
    V = np.empty(A.shape, dtype=complex)
    Vinv = np.empty(A.shape, dtype=complex)
    back = np.empty(A.shape[0])
    f64 = np.ascontiguousarray
    run_rows(symmetric_modes, lam.shape[0], lam, f64(system.M), f64(system.C), f64(system.K),
             V, Vinv, back)
    return lam, V, Vinv, back


def eigen(system: LinearSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues (B, 2n), eigenvectors (B, 2n, 2n), their inverse and a validity mask (B,).

    A design whose eigenvector matrix has a 1-norm condition number (:func:`condition`) of
    :data:`MAX_EIGVEC_CONDITION` or more is invalid; its basis is replaced by the identity.
    Networks of :data:`SYMMETRIC_MIN_DOF` or more degrees of freedom with symmetric matrices
    take the eigenvalues refined from their undamped modes (LAPACK's eigenvalues alone where
    that fails) and the vectors and their inverse from the quadratic eigenvalue problem
    (:mod:`tvaopt.solvers._qep`); a design that path leaves
    ill-conditioned, with an eigenpair's backward error above :data:`MAX_BACKWARD_ERROR`, or
    whose inverse fails the probe (:data:`MAX_PROBE_RESIDUAL`: repeated eigenvalues), is
    decomposed by ``np.linalg.eig`` and inverted instead.
    """
    n = system.dof
    A = system.state_matrix()
    finite = np.all(np.isfinite(A), axis=(1, 2))  # overflowed far outside any bounds
    A = np.where(finite[:, None, None], A, np.eye(2 * n))
    if n >= SYMMETRIC_MIN_DOF and _symmetric(system):
        lam, V, Vinv, back = _symmetric_eigen(system, A)
        cond = condition(lam, V, Vinv)
        with np.errstate(invalid="ignore"):
            redo = (~(cond < MAX_EIGVEC_CONDITION) | ~(back <= MAX_BACKWARD_ERROR)
                    | ~(inverse_residual(V, Vinv) <= MAX_PROBE_RESIDUAL))
        if redo.any():
            lam[redo], V[redo], Vinv[redo] = _full_eigen(A[redo])
            cond[redo] = condition(lam[redo], V[redo], Vinv[redo])
    else:
        lam, V, Vinv = _full_eigen(A)
        cond = condition(lam, V, Vinv)
    ok = finite & np.isfinite(cond) & (cond < MAX_EIGVEC_CONDITION)
    if not ok.all():
        eye = np.eye(2 * n)
        V = np.where(ok[:, None, None], V, eye)
        Vinv = np.where(ok[:, None, None], Vinv, eye)
    return lam, V, Vinv, ok


def transient_expsum(system: LinearSystem, omega: np.ndarray, scenario: Scenario,
                     out: Outputs, eig: tuple | None = None) -> tuple[ExpSum, np.ndarray]:
    """Exponential-sum form of the outputs for B rows x S speeds (rows b*S + s).

    The start is static equilibrium at the mean speed: :math:`\\mathbf x(0) = \\mathbf K^{-1}
    \\mathbf f T_m`, :math:`\\dot{\\mathbf x}(0) = 0`.

    Parameters
    ----------
    omega : ndarray (1, S) or (B, S)
        Engine speeds [rad/s], common to all rows or per row (see
        :func:`~tvaopt.solvers._forcing.harmonic_response`).
    eig : tuple, optional
        :func:`eigen` of ``system``, if already computed.

    Returns
    -------
    ExpSum
        With R = B*S rows.
    ok : ndarray of bool (B,)
        False for designs whose eigenbasis is defective.
    """
    B, S, n = system.batch, omega.shape[-1], system.dof
    x_st, ok_static = static_state(system, scenario.engine.mean)
    offset = out.offset(x_st, scenario.engine.mean)
    z_terms, mu_terms = [], []
    z0 = np.zeros((B, S, 2 * n))
    for h in harmonics(scenario):
        Om, X, Y = harmonic_response(system, omega, h, out)
        z0[..., :n] -= np.real(X)
        z0[..., n:] -= np.real(1j * Om[..., None] * X)
        z_terms += [Y / 2, np.conj(Y) / 2]
        mu = np.broadcast_to(1j * Om[..., None], (B, S, 1))
        mu_terms += [mu, np.conj(mu)]
    lam, V, Vinv, ok = eigen(system) if eig is None else eig
    ok = ok & ok_static & np.all(np.isfinite(z0), axis=(1, 2))
    z0 = np.where(ok[:, None, None], z0, 0.0)
    a = np.einsum("bij,bsj->bsi", Vinv, z0)  # modal coordinates of the homogeneous start
    refine = _residual_and_refine(V, Vinv)[1]
    if refine.any():  # one step of iterative refinement, as the moments kernel does
        r = z0[refine] - np.real(np.einsum("bij,bsj->bsi", V[refine], a[refine]))
        a[refine] += np.einsum("bij,bsj->bsi", Vinv[refine], r)
    cz = np.concatenate([out.ox, out.ov], axis=2) @ V  # (B, K, 2n)
    g = cz[:, None, :, :] * a[:, :, None, :]  # (B, S, K, 2n)
    # The drive and engine feedthrough have no homogeneous part: they are pure harmonics.
    z = np.concatenate([np.stack(z_terms, -1), g], -1) if z_terms else g
    mu_h = (np.stack([m[..., 0] for m in mu_terms], -1) if mu_terms else np.zeros((B, S, 0)))
    mu_all = np.concatenate([mu_h, np.broadcast_to(lam[:, None, :], (B, S, 2 * n))], -1)
    K = out.ox.shape[1]
    es = ExpSum(np.repeat(offset, S, axis=0),
                z.reshape(B * S, K, -1),
                mu_all.reshape(B * S, 1, -1))
    return es, ok


def moments(system: LinearSystem, omega: np.ndarray, scenario: Scenario, out: Outputs,
            eig: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Window mean, std and estimated relative error of the std, each (B, S, K), and ok (B,),
    by the compiled kernel :func:`tvaopt.solvers._moments.transient_moments`.

    ``ok`` is False where :func:`transient_expsum` would say so, and where the error
    estimate of some output exceeds :data:`MAX_REL_ERROR` (the closed form is not accurate
    there: the design is reported as failed rather than given a wrong number).
    """
    B, S = system.batch, omega.shape[-1]
    K = out.ox.shape[1]
    lam, V, Vinv, valid = eig
    x_st, ok_static = static_state(system, scenario.engine.mean)
    offset = out.offset(x_st, scenario.engine.mean)
    hs = harmonics(scenario)
    ratios = np.array([h.ratio for h in hs], dtype=float)
    a_eng = np.array([h.engine for h in hs], dtype=complex)
    a_drv = np.array([h.drive for h in hs], dtype=complex)
    cz = np.concatenate([out.ox, out.ov], axis=2) @ V
    # each modal coefficient's relative error: eps kappa_j from the basis, plus what the
    # inverse's own residual leaves in the start it reconstructs (refined: its square)
    res, refine = _residual_and_refine(V, Vinv)
    kappa = mode_condition(lam, V, Vinv) + np.where(refine, res * res, res)[:, None] / EPS
    mean, std, err = (np.empty((B, S, K)) for _ in range(3))
    finite = np.empty((B, S), dtype=bool)
    f64 = np.ascontiguousarray
    args = (
        f64(system.M), f64(system.C), f64(system.K), f64(system.engine, dtype=float),
        f64(system.drive_k), f64(system.drive_c), f64(out.ox), f64(out.ov), f64(out.odk),
        f64(out.odc), f64(out.oe), f64(np.broadcast_to(omega, (omega.shape[0], S)), dtype=float),
        ratios, a_eng, a_drv, f64(lam, dtype=complex), f64(V, dtype=complex),
        f64(Vinv, dtype=complex), f64(cz, dtype=complex), f64(kappa), refine, valid & ok_static,
        float(scenario.t_start), float(scenario.duration), mean, std, err, finite)
    run_rows(transient_moments, B, *args)
    ok = valid & ok_static & finite.all(axis=1)
    with np.errstate(invalid="ignore"):
        ok &= np.all(err <= MAX_REL_ERROR, axis=(1, 2))
    return mean + offset[:, None, :], std, err, ok


def statistics(system: LinearSystem, omega: np.ndarray, scenario: Scenario, rows: list[int],
               extrema: bool) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Window mean, std and (if ``extrema``) max, min of signals ``rows``; each (B, S, K).

    ``omega`` (1, S) or (B, S) [rad/s], see :func:`transient_expsum`. Failed designs (``ok``
    False, see :func:`moments`) get no extremum search.
    """
    B, S = system.batch, omega.shape[-1]
    out = Outputs.signals(system, rows)
    eig = eigen(system)
    mean, std, _, ok = moments(system, omega, scenario, out, eig)
    stats = {"mean": mean, "std": std}
    if extrema:
        es, _ = transient_expsum(system, omega, scenario, out, eig)
        vmax, vmin = es.extrema(scenario.t_start, scenario.t_end, scenario.sample_rate,
                                active=np.repeat(ok, S))
        stats["max"], stats["min"] = vmax.reshape(B, S, -1), vmin.reshape(B, S, -1)
    return stats, ok


def time_series(system: LinearSystem, omega: float, scenario: Scenario, t: np.ndarray,
                rows: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """States (2n, N) relative to the steady rotation, and signals ``rows`` (K, N), at times
    ``t`` (design 0, one speed)."""
    w = np.full((1, 1), float(omega))
    eig = eigen(system)
    states, ok = transient_expsum(system, w, scenario, Outputs.states(system), eig)
    if not ok[0]:
        raise SimulationError("exact solver: the eigenbasis of this design is defective "
                              "(damping at critical); use solver 'compiled' or 'ivp'")
    t = np.asarray(t, dtype=float)
    if not rows:  # the states only
        return states.on_grid(t)[0], np.empty((0, t.size))
    sig, _ = signal_series(system, omega, scenario, t, rows, eig)
    return states.on_grid(t)[0], sig[0]


def signal_series(system: LinearSystem, omega: float, scenario: Scenario, t: np.ndarray,
                  rows: list[int], eig: tuple | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Signals ``rows`` (B, K, N) of every design of ``system`` at one speed ``omega``
    [rad/s], at times ``t``, and ok (B,): False where the eigenbasis is defective (those
    rows are not meaningful). ``eig``: :func:`eigen` of ``system``, if already computed."""
    sig, ok = transient_expsum(system, np.full((1, 1), float(omega)), scenario,
                               Outputs.signals(system, rows), eig)
    return sig.on_grid(np.asarray(t, dtype=float)), ok
