"""Extremum search against a dense (400 kHz) evaluation of the same closed form."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from helpers import TABLE1_BOUNDS, TABLE3_BOUNDS, random_designs
from tvaopt.model import dmf, dmf_tmd
from tvaopt.scenario import Scenario
from tvaopt.solvers import evaluate, exact
from tvaopt.solvers._expsum import ExpSum
from tvaopt.solvers._forcing import Outputs

SPEEDS = np.linspace(600, 2000, 29)
DENSE_RATE = 400_000.0  # [Hz]
# issue 16: 32 candidates were too few for this design at 1850 rpm (ptp_Tg 1415.93 N m)
KNOWN = {"k1": 25732.369, "c1": 48.5955385, "Jp": 0.238215706, "Js": 0.333579296}


@njit(cache=True)
def dense_extrema(offset, z, mu, t0, t1, n):
    """Max and min of ``offset + Re(sum_p z_p exp(mu_p t))`` over ``n`` uniform samples.

    Written independently of the search: each term's rotation runs sequentially and is
    re-anchored every 1024 samples by a direct ``exp``.
    """
    R, K, P = z.shape
    vmax = np.full((R, K), -np.inf)
    vmin = np.full((R, K), np.inf)
    h = (t1 - t0) / (n - 1)
    w = np.empty(P, np.complex128)
    for r in range(R):
        rho = np.exp(mu[r] * h)
        for i in range(n):
            if i % 1024 == 0:
                for p in range(P):
                    w[p] = np.exp(mu[r, p] * (t0 + i * h))
            for k in range(K):
                s = offset[r, k]
                for p in range(P):
                    s += (z[r, k, p] * w[p]).real
                vmax[r, k] = max(vmax[r, k], s)
                vmin[r, k] = min(vmin[r, k], s)
            for p in range(P):
                w[p] *= rho[p]
    return vmax, vmin


def designs(n: int, seed: int) -> list[tuple]:
    """Table 1 (dmf) and Table 3 (dmf_tmd) designs, half of each lightly damped."""
    d1 = random_designs(TABLE1_BOUNDS, n, seed)
    d1["c1"][::2] = np.random.default_rng(seed).uniform(0.0, 1.0, d1["c1"][::2].size)
    for key, v in KNOWN.items():
        d1[key][0] = v
    d3 = random_designs(TABLE3_BOUNDS, n, seed + 1)
    d3["c1"][::2] *= 0.01
    return [(dmf(), d1), (dmf_tmd(), d3)]


def check_against_dense(model, d) -> np.ndarray:
    """ptp of Tg, Tf, twist by the search and by the dense sample; returns the search's."""
    system = model.assemble(d)
    out = Outputs.signals(system, system.signal_rows(["Tg", "Tf", "twist"]))
    sc = Scenario()
    es, ok = exact.transient_expsum(system, (SPEEDS * np.pi / 30)[None], sc, out)
    assert ok.all()
    vmax, vmin = es.extrema(sc.t_start, sc.t_end, sc.sample_rate)
    n = round(sc.duration * DENSE_RATE) + 1
    dmax, dmin = dense_extrema(es.offset, es.z, np.ascontiguousarray(es.mu[:, 0]), sc.t_start,
                               sc.t_end, n)
    ptp, dptp = vmax - vmin, dmax - dmin
    # a sample never beats the continuous maximum (up to rounding) ...
    assert np.all(vmax >= dmax - 1e-12 * ptp) and np.all(vmin <= dmin + 1e-12 * ptp)
    # ... and at 400 kHz it misses it by at most h^2/8 |s''| < 1e-6 of the range here
    np.testing.assert_allclose(ptp, dptp, rtol=1e-6)
    return ptp


def test_known_case_and_random_designs_against_a_dense_sample():
    ptp = None
    for model, d in designs(8, 2026):
        got = check_against_dense(model, d)
        ptp = got if ptp is None else ptp
    k = list(SPEEDS).index(1850.0)
    assert ptp[k, 0] == pytest.approx(1418.048, abs=1e-3)  # 1 MHz grid: 1418.0483 N m
    values, _ = evaluate(dmf(), KNOWN, 1850, ["ptp_Tg"])
    assert values["ptp_Tg"][0, 0] == pytest.approx(ptp[k, 0], rel=1e-12)


@pytest.mark.slow
def test_thousand_designs_against_a_dense_sample():
    for model, d in designs(500, 7):
        check_against_dense(model, d)


def test_search_finds_a_peak_between_coarse_grid_points():
    """Beating of two close frequencies with a sharp spike the coarse grid steps over."""
    mu = np.array([[[50j, -50j, 51j, -51j, -5 + 4000j, -5 - 4000j]]])
    z = np.array([[[0.5, 0.5, 0.5, 0.5, 0.01j, -0.01j]]])
    es = ExpSum(np.zeros((1, 1)), z, mu)
    vmax, vmin = es.extrema(0.0, 3.0, 10.0)  # 10 Hz floor; the fast term sets the step
    dmax, dmin = dense_extrema(np.zeros((1, 1)), z, mu[:, 0], 0.0, 3.0, 3_000_001)
    assert vmax[0, 0] >= dmax[0, 0] - 1e-12 and vmax[0, 0] - dmax[0, 0] < 1e-6
    assert vmin[0, 0] <= dmin[0, 0] + 1e-12 and dmin[0, 0] - vmin[0, 0] < 1e-6


def test_exponents_per_output_are_searched_output_by_output():
    """``mu`` of shape (R, K, P) (each output its own exponents): every output's max and min
    against the dense evaluation of that output alone, and against the shared-exponent path
    where the exponents happen to be equal."""
    rng = np.random.default_rng(8)
    R, K = 3, 3
    freq = rng.uniform(40.0, 400.0, (R, K, 2))
    decay = -rng.uniform(1.0, 30.0, (R, K, 2))
    lam = decay + 1j * freq
    mu = np.concatenate([lam, np.conj(lam)], axis=-1)  # (R, K, 4), conjugate pairs
    c = rng.normal(size=(R, K, 2)) + 1j * rng.normal(size=(R, K, 2))
    z = np.concatenate([c, np.conj(c)], axis=-1)
    off = rng.normal(size=(R, K))
    vmax, vmin = ExpSum(off, z, mu).extrema(0.0, 0.6, 10_000.0)
    for k in range(K):
        dmax, dmin = dense_extrema(off[:, k:k + 1].copy(), z[:, k:k + 1].copy(),
                                   mu[:, k].copy(), 0.0, 0.6, 240_001)
        np.testing.assert_allclose(vmax[:, k], dmax[:, 0], rtol=1e-6)
        np.testing.assert_allclose(vmin[:, k], dmin[:, 0], rtol=1e-6)
        assert np.all(vmax[:, k] >= dmax[:, 0] - 1e-12) and np.all(vmin[:, k] <= dmin[:, 0] + 1e-12)
    same = np.broadcast_to(mu[:, :1], mu.shape)
    a = ExpSum(off, z, np.ascontiguousarray(same)).extrema(0.0, 0.6, 10_000.0)
    b = ExpSum(off, z, mu[:, :1].copy()).extrema(0.0, 0.6, 10_000.0)
    np.testing.assert_allclose(a, b, rtol=1e-12)


def test_many_near_equal_peaks_of_a_large_beating_signal():
    """Two close frequencies of nearly equal amplitude (1e4 N m): dozens of troughs within
    a few N m of each other, where the one the grid samples best is not the lowest. Found
    among 4000 such signals as the one where pruning by a fixed 1 N m slack (instead of the
    derivative bound) lands 9 N m off; the search must match the dense evaluation."""
    w, dw, a2, decay = 607.739045779727, 11.834044227454045, 0.8518031373762323, \
        0.0022286321746504134
    ph = np.array([0.7397223544822629, 5.951995750802749])
    lam = np.array([1j * w, 1j * (w + dw)]) - decay
    c = 1e4 * np.array([np.exp(1j * ph[0]), a2 * np.exp(1j * ph[1])]) / 2
    z = np.concatenate([c, np.conj(c)])[None, None, :]
    mu = np.concatenate([lam, np.conj(lam)])[None, None, :]
    vmax, vmin = ExpSum(np.zeros((1, 1)), z, mu).extrema(0.0, 0.6, 1000.0)
    dmax, dmin = dense_extrema(np.zeros((1, 1)), z, mu[:, 0], 0.0, 0.6, 2_400_001)  # 4 MHz
    assert vmin[0, 0] == pytest.approx(dmin[0, 0], rel=1e-9)
    assert vmax[0, 0] == pytest.approx(dmax[0, 0], rel=1e-9)
    assert vmin[0, 0] <= dmin[0, 0] + 1e-9 and vmax[0, 0] >= dmax[0, 0] - 1e-9


def test_ivp_search_finds_the_peak_the_capped_search_dropped():
    """The ivp solver refines every local maximum near the grid's best (no cap): on the
    issue-16 design it finds the exact solver's 1418.05 N m, not the capped 1415.93."""
    tight = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}
    iv, _ = evaluate(dmf(), KNOWN, [1850.0], ["ptp_Tg"], solver="ivp", **tight)
    ex, _ = evaluate(dmf(), KNOWN, [1850.0], ["ptp_Tg"])
    assert ex["ptp_Tg"][0, 0] == pytest.approx(1418.05, abs=0.01)
    np.testing.assert_allclose(iv["ptp_Tg"], ex["ptp_Tg"], rtol=1e-6)


# Sums whose extremum is made by a term that dies within the grid's first step (an
# overdamped fast mode: _step sets the grid by the terms still alive after 1% of the window);
# found by a random search as cases where the bound on f''' taken from the second grid point
# on (instead of the segment's start) prunes the interval that holds the extremum.
FAST_DYING = [
    (0.0, 15.950592124957936,
     [-1.34436419, -1.76290138, -18.68473181, -408.27664476],
     [0.37924704, 0.65183555, -1.31009147, 0.58630799]),
    (0.0013173401084658862, 13.142800915279368,
     [-1.67196856 + 0.68169453j, -7.98876783 + 0.78523016j, -614.71650497 + 67.75643279j],
     [-0.83227299 - 0.43208939j, 0.89714079 - 0.58512529j, -0.0648678 + 1.01721468j]),
    (0.001744995512093441, 10.906373455461692,
     [-2.54501792 + 0.52468333j, -15.71342602 + 5.21737866j, -643.26290239 + 218.71475476j,
      -688.65592671 + 87.39427603j],
     [0.8230417 + 1.60655479j, -1.00016555 - 0.53268201j, -0.52702243 - 1.5793323j,
      0.70414629 + 0.50545952j]),
]


def _fast_dying_signals(n: int, seed: int) -> list[tuple]:
    """The three cases above and ``n`` random ones of their kind: 2-4 decaying terms with
    rates 1-1000 1/s (half of them oscillating slowly), coefficients often summing to 0 (a
    hump from rest), windows of 1-30 slowest time constants, starting at 0 or within two
    fastest ones."""
    rng = np.random.default_rng(seed)
    out = list(FAST_DYING)
    while len(out) < len(FAST_DYING) + n:
        P = int(rng.integers(2, 5))
        s = np.sort(10 ** rng.uniform(0, 3, P))
        mu = -s + 0j
        if rng.random() < 0.5:
            mu = mu + 1j * s * rng.uniform(0, 0.5, P)
        c = rng.normal(size=P) + (1j * rng.normal(size=P) if rng.random() < 0.3 else 0)
        c = c - c.sum() * (rng.random() < 0.5) / P
        T = rng.uniform(1, 30) / s[0]
        t0 = 0.0 if rng.random() < 0.5 else rng.uniform(0, 2) / s[-1]
        out.append((t0, T, mu, c))
    return out


def test_an_extremum_made_by_a_term_dying_within_the_first_grid_step():
    """The search's bound on each segment's third derivative must cover the segment from
    its start (where a fast, dying term is largest): max and min of such sums against a
    dense evaluation, 1M points over the fastest term's first 20 time constants and 1M over
    the rest, to 1e-9 of the terms' total amplitude."""
    for t0, T, mu, c in _fast_dying_signals(40, seed=19):
        mu = np.asarray(mu, dtype=complex)[None, None, :]
        z = np.asarray(c, dtype=complex)[None, None, :]
        t1 = t0 + T
        tf = min(t1, t0 + 20.0 / np.max(np.abs(mu.real)))
        vmax, vmin = ExpSum(np.zeros((1, 1)), z, mu).extrema(t0, t1, 10.0)
        dmax, dmin = np.full(1, -np.inf), np.full(1, np.inf)
        for a, b in ((t0, tf), (tf, t1)):
            if b > a:
                hi, lo = dense_extrema(np.zeros((1, 1)), z, mu[:, 0], a, b, 1_000_001)
                dmax, dmin = np.maximum(dmax, hi[0]), np.minimum(dmin, lo[0])
        scale = np.abs(z).sum()
        case = f"t0={t0}, T={T}, mu={mu.ravel()}"
        assert -1e-12 <= (vmax[0, 0] - dmax[0]) / scale <= 1e-9, case
        assert -1e-12 <= (dmin[0] - vmin[0, 0]) / scale <= 1e-9, case
