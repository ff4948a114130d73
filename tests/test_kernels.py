"""Compiled std kernel against its NumPy oracle; eigenbasis condition; inaccurate designs."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from helpers import NOMINAL, TABLE1_BOUNDS, TABLE3_BOUNDS, chain, chain_designs, random_designs
from tvaopt.errors import SimulationError
from tvaopt.model import dmf, dmf_cpva, dmf_tmd, from_dict
from tvaopt.model.excitation import EngineOrder, EngineTorque, LoadDrive
from tvaopt.scenario import Scenario
from tvaopt.solvers import evaluate, exact
from tvaopt.solvers._expsum import phi1
from tvaopt.solvers._forcing import Outputs
from tvaopt.solvers._moments import SERIES_RADIUS, _solve, pair_weight, phi1_of, term_sizes

SPEEDS = np.linspace(600, 2000, 29)


def oracle_gap(model, params, scenario: Scenario, speeds=SPEEDS) -> tuple[float, float]:
    """Largest relative gap of the kernel's std and mean (all signals) from ExpSum's."""
    omega = np.asarray(speeds) * np.pi / 30
    if model.speed_dependent:
        system = model.assemble(params, omega)
        w = system.omega[:, None]
    else:
        system = model.assemble(params)
        w = omega[None, :]
    out = Outputs.signals(system, system.signal_rows(list(system.signals)))
    eig = exact.eigen(system)
    mean, std, _, ok = exact.moments(system, w, scenario, out, eig)
    es, ok_np = exact.transient_expsum(system, w, scenario, out, eig)
    m0, s0 = es.window_moments(scenario.t_start, scenario.t_end)
    assert ok.all() and ok_np.all()
    s0, m0 = s0.reshape(std.shape), m0.reshape(mean.shape)
    return (float(np.max(np.abs(std - s0) / s0)),
            float(np.max(np.abs(mean - m0) / (np.abs(m0) + s0))))


def test_phi1_series_branch_matches_expm1():
    rng = np.random.default_rng(3)
    r = np.concatenate([np.geomspace(1e-12, 2.0, 200), np.full(20, SERIES_RADIUS)])
    x = r * np.exp(1j * rng.uniform(0, 2 * np.pi, r.size))
    for xi in x:
        ref = np.expm1(xi) / xi
        # series: a few ulp; quotient (|x| >= 1/4): the rounding of e^x over |e^x - 1|
        ulps = 3 if abs(xi) < SERIES_RADIUS else 12
        assert abs(phi1_of(xi, np.exp(xi)) - ref) <= ulps * 2.3e-16 * abs(ref)
    assert phi1_of(0j, 1 + 0j) == 1.0


def test_numpy_phi1_small_branch_is_the_series():
    """The NumPy oracle's ``phi1`` below |z| = 1e-8: 1 + z/2 (the next term, z^2/6, is under
    2e-17), against the quotient above the switch and exactly 1 at 0."""
    rng = np.random.default_rng(5)
    z = np.geomspace(1e-14, 0.99e-8, 50) * np.exp(1j * rng.uniform(0, 2 * np.pi, 50))
    got = phi1(z)
    series = 1 + z / 2 + z**2 / 6
    assert np.all(np.abs(got - series) <= 2.3e-16)  # |phi1| is 1 to 1e-8: an ulp of it
    big = np.array([2e-8, 1e-3 + 2e-3j, -1.5 + 4j])
    np.testing.assert_allclose(phi1(big), np.expm1(big) / big, rtol=1e-15)
    assert phi1(np.array([0j]))[0] == 1.0


def _band_noise(n: int, bw: int, scale: float, rng: np.random.Generator) -> np.ndarray:
    """An (n, n) complex matrix of bandwidth ``bw`` whose band holds ``scale`` times standard
    normal entries (real and imaginary parts)."""
    Z = np.zeros((n, n), dtype=complex)
    for i in range(n):
        for j in range(max(0, i - bw), min(n, i + bw + 1)):
            Z[i, j] = scale * (rng.normal() + 1j * rng.normal())
    return Z


def _assert_solves_as_lapack(Z: np.ndarray, F: np.ndarray, bw: int, tol: float) -> None:
    """The banded solve of ``Z x = F`` equals np.linalg.solve's to ``tol`` of its largest
    entry."""
    ref = np.linalg.solve(Z, F)
    X = np.empty(F.size, dtype=complex)
    _solve(Z.copy(), F.copy(), X, bw)
    np.testing.assert_allclose(X, ref, rtol=0, atol=tol * np.max(np.abs(ref)))


@pytest.mark.parametrize("bw", [1, 2, 3])
@pytest.mark.parametrize("row", ["last", "middle"])
def test_banded_solve_pivots_over_the_whole_band(bw, row):
    """The harmonic solve of the moments kernel (banded, partial pivoting) against
    np.linalg.solve, on dynamic stiffnesses whose diagonal vanishes (an inertia tuned exactly
    to the forcing, undamped) and whose largest entry in each column lies on the band's
    last row below the diagonal, or inside it: the pivot must come from there."""
    rng = np.random.default_rng(bw)
    n = 9
    for _ in range(20):
        Z = _band_noise(n, bw, 1e-8, rng)
        for c in range(n):
            Z[c, c] = 0.0
            r = min(n - 1, c + (bw if row == "last" else max(1, bw // 2)))
            if r > c:
                Z[r, c] = rng.uniform(1.0, 2.0) * np.exp(1j * rng.uniform(0, 2 * np.pi))
        Z[n - 1, n - 1] = 1.0 + 0.5j  # nothing below the last column's diagonal
        _assert_solves_as_lapack(Z, rng.normal(size=n) + 1j * rng.normal(size=n), bw, 1e-12)


@pytest.mark.parametrize("bw", [1, 2])
def test_banded_solve_pivot_size_counts_the_imaginary_part(bw):
    """The pivot's size is |re| + |im| (LAPACK's izamax): dynamic stiffnesses whose diagonal
    is purely imaginary (every inertia tuned exactly to the forcing, K - w^2 M = 0, its
    damping i w c left) and whose other entries in the band are 1e-9 of it. The diagonal is
    the right pivot; a size by the real part alone would take a 1e-9 entry instead and
    multiply the rounding by 1e9. Against np.linalg.solve."""
    rng = np.random.default_rng(10 + bw)
    n = 8
    for _ in range(20):
        Z = _band_noise(n, bw, 1e-9, rng)
        Z[np.arange(n), np.arange(n)] = 1j * rng.uniform(1.0, 2.0, n)
        _assert_solves_as_lapack(Z, rng.normal(size=n) + 1j * rng.normal(size=n), bw, 1e-13)


@pytest.mark.parametrize("scale", [1.0, 1e-3, 1e3, 1e150, 1e200, 1e-150, 1e-200])
def test_error_estimate_sums_are_the_moduli_at_any_scale(scale):
    """The kernel's two sums of term moduli, for terms of every size: within rounding of the
    sums written with ``np.abs``, including where the squares of a component would overflow
    (1e200: the fast form alone gives inf) or underflow (1e-200: the fast form alone gives
    0)."""
    rng = np.random.default_rng(7)
    c = scale * (rng.normal(size=9) + 1j * rng.normal(size=9))
    c[5] = 0.0  # a term the output does not see (not the first modal one: each counts)
    kappa = rng.uniform(1.0, 1e3, 6)
    size, modal = term_sizes(c, kappa, 3)
    # abs=0: pytest.approx's default absolute tolerance (1e-12) would pass any sum at 1e-150
    assert size == pytest.approx(np.sum(np.abs(c)), rel=1e-14, abs=0)
    assert modal == pytest.approx(np.sum(kappa * np.abs(c[3:])), rel=1e-14, abs=0)
    assert size > 0 and np.isfinite(size)


def test_pair_weight_of_nearly_cancelling_exponents():
    """A lightly damped mode with its conjugate, a forcing near resonance: the exponents' sum
    is small against each, where the product of their exponentials would lose digits."""
    T = 0.9
    for w, d in ((2000.0, -0.5), (700.0, -3.0 + 0.8j), (300.0, 0.7j), (1500.0, -40.0)):
        mp, mq = -0.5 + 1j * w, d - 1j * w  # exact in binary: the sum is exactly d - 0.5
        x = (mp + mq) * T
        ref = np.expm1(x) / x
        got = pair_weight(mp, mq, np.exp(mp * T), np.exp(mq * T), T)
        assert abs(got - ref) <= 1e-15 * abs(ref)


def test_kernel_equals_numpy_form_dmf_and_tmd():
    d1 = random_designs(TABLE1_BOUNDS, 60, 11)
    d1["c1"][::2] *= 0.01  # half of them nearly undamped (c1 <= 1)
    d3 = random_designs(TABLE3_BOUNDS, 40, 12)
    d3["c1"][::2] *= 0.01
    for model, d in ((dmf(), d1), (dmf_tmd(), d3)):
        for sc in (Scenario(), Scenario(t_start=0.15, t_end=0.9)):
            gap_std, gap_mean = oracle_gap(model, d, sc)
            assert gap_std < 1e-12 and gap_mean < 1e-12


@pytest.mark.parametrize("n", [8, 16])
def test_kernel_equals_numpy_form_chains(n):
    model = from_dict(chain(n))
    gap_std, gap_mean = oracle_gap(model, chain_designs(n, 6, n), Scenario(), SPEEDS[::4])
    assert gap_std < 1e-12 and gap_mean < 1e-12


def test_kernel_equals_numpy_form_road_load_pendulums_and_harmonics():
    # a rigid-body mode (eigenvalue 0, series branch of phi1)
    road = from_dict(chain(3, road=True))
    d = chain_designs(3, 5, 1) | {"c_road": np.full(5, 2.0)}
    assert max(oracle_gap(road, d, Scenario(), SPEEDS[::7])) < 1e-12
    # speed-dependent rows (pendulums): omega per row
    p = {**NOMINAL, "m_p": 0.5, "n_p": 3.0, "r_p": 0.02, "c_p": 0.001, "N_p": 4}
    assert max(oracle_gap(dmf_cpva(), p, Scenario(), SPEEDS[::7])) < 1e-12
    # two engine orders and a drive oscillation: several forcing pairs
    sc = Scenario(engine=EngineTorque(orders=(EngineOrder(3, 500.0, 0.0),
                                              EngineOrder(1.5, 120.0, 0.4))),
                  drive=LoadDrive(amplitude=0.002, frequency_ratio=0.5, phase=0.1))
    assert max(oracle_gap(dmf(), random_designs(TABLE1_BOUNDS, 10, 5), sc)) < 1e-12


SOFT_DMF = {"k1": 0.01, "c1": 0.002, "Jp": 1.0, "Js": 2.0, "kv": 0.03, "cv": 0.001}
"""A network whose eigenvalues are all below 1 rad/s: the rate scaling 1/max|lambda| > 1."""


def _scaled_basis(which: str):
    """Eigen-decomposition of the test's networks and their basis in the scaled coordinates
    [x; v / max|lambda|], columns of unit 1-norm, written out here."""
    if which == "soft dmf":
        model = dmf()
        system = model.assemble(model.resolve(SOFT_DMF))
    else:
        system = dmf_tmd().assemble(random_designs(TABLE3_BOUNDS, 20, 4))
    lam, V, Vinv, ok = exact.eigen(system)
    assert ok.all()
    n = system.dof
    w = np.abs(lam).max(axis=1)
    Vs = V.copy()
    Vs[:, n:] /= w[:, None, None]
    Vs /= np.abs(Vs).sum(axis=1, keepdims=True)
    if which == "soft dmf":
        assert w.max() < 1.0
    return lam, V, Vinv, Vs


@pytest.mark.parametrize("which", ["dmf_tmd", "soft dmf"])
def test_condition_is_the_one_norm_condition_of_the_scaled_basis(which):
    lam, V, Vinv, Vs = _scaled_basis(which)
    ref = np.array([np.linalg.cond(v, 1) for v in Vs])
    np.testing.assert_allclose(exact.condition(lam, V, Vinv), ref, rtol=1e-8)


@pytest.mark.parametrize("which", ["dmf_tmd", "soft dmf"])
def test_each_modes_condition_is_its_row_of_the_scaled_inverse(which):
    """Mode j's condition is the 1-norm of row j of the scaled basis' inverse (its left
    eigenvector against its unit right one), not of a column: ``np.linalg.inv`` here."""
    lam, V, Vinv, Vs = _scaled_basis(which)
    inverse = np.abs(np.linalg.inv(Vs))
    rows = inverse.sum(axis=2)
    np.testing.assert_allclose(exact.mode_condition(lam, V, Vinv), rows, rtol=1e-8)
    # the rows and the columns differ by far more than that tolerance here
    assert np.max(np.abs(inverse.sum(axis=1) / rows - 1)) > 1e-2


# issue 15: designs far outside the bounds where the closed form is not accurate. Their std
# errors against a 50-digit evaluation of the same closed form (benchmarks/accuracy_flag.py,
# mpmath) are 1.6e-6, 8.9e-7 and 7.4e-8 (the DMF+TMD ones: the worst two of 120 designs with
# stiffnesses near 1e-4 and c0 = 7e5, rounded); they must be failed designs, never plausible
# numbers.
EXTREME_DMF = {"k1": 1e9, "c1": 1e6, "Jp": 1.8, "Js": 1e-6}
EXTREME_TMD = {"k1": 1.6385e-4, "c1": 2.167e-4, "Jp": 0.8291, "Js": 5.042e-3, "k0": 1.6516e-4,
               "J0": 1.465e-2, "c0": 7e5, "kv": 1e-4}
EXTREME_TMD_2 = {"k1": 1.0329e-4, "c1": 3.417e-4, "Jp": 3.5386, "Js": 1.18565, "k0": 5.0564e-5,
                 "J0": 0.32043, "c0": 7e5, "kv": 1e-4}


@pytest.mark.parametrize(("model", "design", "rpm"), [(dmf, EXTREME_DMF, 1400),
                                                      (dmf_tmd, EXTREME_TMD, 1731),
                                                      (dmf_tmd, {**EXTREME_TMD, "kv": 1e5},
                                                       1731),
                                                      (dmf_tmd, EXTREME_TMD_2, 1731)])
def test_inaccurate_extreme_designs_are_failed_designs(model, design, rpm):
    values, ok = evaluate(model(), design, rpm, ["std_Tg", "std_Tf"], errors="nan")
    assert not ok[0] and np.isnan(values["std_Tf"][0, 0])
    with pytest.raises(SimulationError):
        evaluate(model(), design, rpm, ["std_Tf"])


def test_designs_within_the_bounds_are_not_flagged():
    for model, bounds in ((dmf(), TABLE1_BOUNDS), (dmf_tmd(), TABLE3_BOUNDS)):
        d = random_designs(bounds, 200, 21)
        d["c1"][::2] *= 1e-3
        system = model.assemble(d)
        out = Outputs.signals(system, system.signal_rows(list(system.signals)))
        _, _, err, ok = exact.moments(system, (SPEEDS * np.pi / 30)[None], Scenario(), out,
                                      exact.eigen(system))
        assert ok.all() and np.max(err) < 1e-10  # a margin of 10 below the threshold


def test_python_threads_calling_the_parallel_kernels_take_turns():
    """The exact solver's kernels run on numba's threads (workqueue layer: not thread-safe):
    calls from several Python threads at once must neither crash nor mix their rows."""
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(5)
    batches = [{"k1": rng.uniform(10312, 26242, 40), "c1": rng.uniform(0, 100, 40),
                "Jp": rng.uniform(0.2, 3.6, 40), "Js": rng.uniform(0.1, 2.0, 40),
                "k0": rng.uniform(5000, 12732, 40), "J0": rng.uniform(0.05, 0.4, 40),
                "c0": rng.uniform(0.01, 0.08, 40)} for _ in range(4)]
    speeds, ms = [800.0, 1300.0, 1900.0], ["std_Tg", "ptp_Tg", "std_twist"]

    def run(d):
        return evaluate(dmf_tmd(), d, speeds, ms)[0]

    alone = [run(d) for d in batches]
    with ThreadPoolExecutor(4) as ex:
        together = list(ex.map(run, batches))
    for a, b in zip(alone, together, strict=True):
        for m in ms:
            np.testing.assert_array_equal(a[m], b[m])


def test_threads_do_not_change_the_numbers():
    """Same design, same numbers on one thread and on all (each design is computed alone):
    std and ptp of a batch large enough to be split over the threads."""
    import numba
    rng = np.random.default_rng(6)
    d = {k: rng.uniform(lo, hi, 300) for k, (lo, hi) in TABLE3_BOUNDS.items()}
    assert 300 * 6**3 >= exact.SPLIT_WORK  # the eigen-decompositions are split
    speeds, ms = [700.0, 1250.0, 1950.0], ["std_Tg", "ptp_Tg", "std_Tf", "ptp_twist"]
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = evaluate(dmf_tmd(), d, speeds, ms)[0]
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        many = evaluate(dmf_tmd(), d, speeds, ms)[0]
    finally:
        numba.set_num_threads(old)
    for m in ms:
        np.testing.assert_array_equal(one[m], many[m])


def test_one_thread_or_one_part_runs_in_the_calling_thread():
    """``thread_map`` on 1 thread, or with a single part, is serial in the calling thread
    (the threads module's docstring: no pool thread for a one-row batch); with 2 threads and
    several parts, the pool's threads run them."""
    import threading

    import numba

    from tvaopt.solvers._threads import thread_map

    def ident(_):
        return threading.get_ident()

    me = threading.get_ident()
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        assert thread_map(ident, [0, 1, 2]) == [me] * 3
        if numba.config.NUMBA_NUM_THREADS >= 2:
            numba.set_num_threads(2)
            assert thread_map(ident, [0]) == [me]
            assert me not in thread_map(ident, [0, 1])
    finally:
        numba.set_num_threads(old)


def _inverses_in_a_fork(parts: list, queue) -> None:
    import numba

    from tvaopt.solvers._threads import thread_map
    numba.set_num_threads(2)  # as a worker takes its share of the cores (worker_init)
    queue.put(thread_map(np.linalg.inv, parts))


@pytest.mark.parametrize("n_threads", [1, 2])
def test_row_ranges_cover_every_row_once_in_order(n_threads):
    """The ranges run_rows hands to threads: contiguous, in order, none empty, sizes within
    one of each other, one per thread (fewer when there are fewer rows)."""
    import numba

    from tvaopt.solvers._threads import row_ranges
    if numba.config.NUMBA_NUM_THREADS < n_threads:
        pytest.skip("fewer cores than threads")
    old = numba.get_num_threads()
    numba.set_num_threads(n_threads)
    try:
        for rows in range(0, 12):
            ranges = row_ranges(rows)
            assert ranges[0][0] == 0 and ranges[-1][1] == rows
            assert all(a[1] == b[0] for a, b in itertools.pairwise(ranges))
            sizes = [hi - lo for lo, hi in ranges]
            assert len(ranges) == max(1, min(n_threads, rows))
            assert rows == 0 or min(sizes) >= 1
            assert max(sizes) - min(sizes) <= 1
    finally:
        numba.set_num_threads(old)


def test_run_rows_writes_every_row_and_raises_a_ranges_error():
    """Each row written by the range that holds it, on any number of threads; an error raised
    in one range's thread is raised to the caller, not lost."""
    import numba

    from tvaopt.solvers._threads import run_rows
    out = np.full(7, -1.0)

    def kernel(lo, hi, scale, dst):
        for r in range(lo, hi):
            dst[r] = scale * r

    def failing(lo, hi, dst):
        if lo > 0:
            raise RuntimeError(f"range {lo}-{hi}")
        dst[lo:hi] = 1.0

    old = numba.get_num_threads()
    try:
        for n in sorted({1, numba.config.NUMBA_NUM_THREADS}):
            numba.set_num_threads(n)
            out[:] = -1.0
            run_rows(kernel, 7, 2.0, out)
            np.testing.assert_array_equal(out, 2.0 * np.arange(7))
        if numba.config.NUMBA_NUM_THREADS >= 2:
            numba.set_num_threads(2)
            with pytest.raises(RuntimeError, match="range 3-7"):
                run_rows(failing, 7, out)
    finally:
        numba.set_num_threads(old)


def test_a_forked_worker_makes_its_own_thread_pool():
    """A study's worker is forked from a run that may already have split LAPACK calls over
    its thread pool (configs are checked by evaluating designs); the parent's threads do not
    exist in the child, so the child must make its own pool rather than queue work on one
    whose threads are gone (it would wait forever)."""
    import multiprocessing
    import threading

    import numba

    from tvaopt.solvers._threads import thread_map
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one core: thread_map runs serially")
    old = numba.get_num_threads()
    numba.set_num_threads(2)
    try:
        parts = list(np.random.default_rng(9).normal(size=(2, 3, 6, 6)))
        # the parent's pool, with both its threads started (two tasks that wait for each
        # other) and idle: a pool whose threads are all idle starts no new one for new work
        both = threading.Barrier(2, timeout=30)
        assert thread_map(lambda i: both.wait() >= 0 and i, [0, 1]) == [0, 1]
        ctx = multiprocessing.get_context("fork")
        queue = ctx.Queue()
        child = ctx.Process(target=_inverses_in_a_fork, args=(parts, queue))
        child.start()
        try:
            got = queue.get(timeout=20)
        finally:
            child.join(timeout=5)
            if child.is_alive():
                child.kill()
        for a, p in zip(got, parts, strict=True):
            np.testing.assert_array_equal(a, np.linalg.inv(p))
    finally:
        numba.set_num_threads(old)


@pytest.mark.parametrize("model", [dmf, dmf_tmd])
def test_no_oscillating_torque_gives_no_oscillation(model):
    """An engine order of zero amplitude and no drive oscillation: the network stays at its
    static equilibrium, so every std is exactly 0 and every mean the mean engine torque's
    (Tg and Tf transmit it all) for an ok design: a variance of exactly zero is not a failed
    error estimate."""
    sc = Scenario(engine=EngineTorque(mean=300.0, orders=(EngineOrder(3.0, 0.0),)))
    d = random_designs(TABLE3_BOUNDS if model is dmf_tmd else TABLE1_BOUNDS, 3, seed=2)
    v, ok = evaluate(model(), d, [800, 1400], ["std_Tg", "std_Tf", "mean_Tg", "mean_Tf"],
                     scenario=sc)
    assert ok.all()
    assert np.all(v["std_Tg"] == 0.0) and np.all(v["std_Tf"] == 0.0)
    np.testing.assert_allclose(v["mean_Tg"], 300.0, rtol=1e-12)
    np.testing.assert_allclose(v["mean_Tf"], 300.0, rtol=1e-12)


def test_run_rows_refuses_a_numba_kernel_that_keeps_the_gil():
    """A kernel compiled without ``nogil=True`` would run its ranges one after another on
    the threads (the same numbers, only slower): refused by name; a nogil kernel runs."""
    from numba import njit

    from tvaopt.solvers._threads import run_rows

    def fill(lo, hi, dst):
        for r in range(lo, hi):
            dst[r] = r

    out = np.zeros(4)
    with pytest.raises(TypeError, match="fill is compiled without nogil=True"):
        run_rows(njit(fill), 4, out)
    assert not out.any()
    run_rows(njit(nogil=True)(fill), 4, out)
    np.testing.assert_array_equal(out, np.arange(4.0))


def _numba_functions():
    """Every numba function of tvaopt made at a module's top level (imported ones counted in
    the module that makes them), and the compiled solver's kernels and probes, by module."""
    import sys

    from numba.core.dispatcher import Dispatcher

    from helpers import tvaopt_modules
    from tvaopt.solvers import compiled

    found = {}
    for mod in tvaopt_modules():
        for name, obj in vars(mod).items():
            if not isinstance(obj, Dispatcher):
                continue
            home = sys.modules.get(obj.py_func.__module__)  # None: made by exec here
            if home not in (None, mod) and any(v is obj for v in vars(home).values()):
                continue  # imported here; counted where it is made
            found[f"{mod.__name__}.{name}"] = obj
    for d in compiled.kernels():
        found[f"tvaopt.solvers.compiled.kernels.{d.py_func.__name__}"] = d
    for name, d in vars(compiled.probes()).items():
        found[f"tvaopt.solvers.compiled.probes.{name}"] = d
    return found


PARTS_OF_THE_COMPILED_KERNELS = ("tvaopt.solvers._compiled_rhs.",
                                 "tvaopt.solvers._compiled_rows.", "tvaopt.solvers._dopri.")


def test_numba_disk_caches_follow_the_two_rules():
    """The compiled solver's parts have no disk cache of their own (numba checks a cached
    function against its own file only; the kernels and probes that inline them are cached
    on a digest of every file they inline); every other numba function is cached, so no
    process compiles what it could load (5-40 s a kernel). See ``solvers/compiled.py``."""
    from numba.core.caching import NullCache

    from tvaopt.solvers import compiled

    funcs = _numba_functions()
    parts = {k for k in funcs if k.startswith(PARTS_OF_THE_COMPILED_KERNELS)}
    sources = {p.rsplit("/", 1)[-1] for p in compiled.kernel_sources()}
    assert {"_compiled_rhs.py", "_compiled_rows.py", "_dopri.py"} <= sources
    assert len(parts) >= 25 and len(funcs) - len(parts) >= 45  # all of them were found
    cached = {k for k, d in funcs.items() if not isinstance(d._cache, NullCache)}
    assert sorted(parts & cached) == []
    assert sorted(set(funcs) - parts - cached) == []
