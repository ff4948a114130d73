"""The moments MDR reports (alpha, beta, V, mean, var; Eq. 9) against closed forms.

F = g1(x1) g2(x2) g3(x3) with polynomial g's: each univariate cut is g_k times the constant
prod_{j != k} g_j(c_j), so alpha_k = E[g_k] P_k and beta_k = E[g_k^2] P_k^2 exactly (a 10-point
Gauss rule integrates these degree <= 4 polynomials exactly), and the MDR approximation of a
product function is exact: mean = E[F], var = Var(F).
"""

from __future__ import annotations

import numpy as np
import pytest
from sensitivity_oracles import normal_moment, uniform_moment

from tvaopt import InputError
from tvaopt.sensitivity import mdr
from tvaopt.sensitivity.problem import parse_problem

PROBLEM = {"num_vars": 3, "names": ["x1", "x2", "x3"],
           "bounds": [[1.0, 0.2], [0.0, 1.0], [0.5, 0.1]], "dists": ["norm", "unif", "norm"]}
G = [np.polynomial.Polynomial([1.0, 1.0]),         # 1 + x1
     np.polynomial.Polynomial([2.0, 0.0, 1.0]),    # 2 + x2^2
     np.polynomial.Polynomial([3.0, -1.0])]        # 3 - x3
MOMENTS = [lambda n: normal_moment(1.0, 0.2, n), lambda n: uniform_moment(0.0, 1.0, n),
           lambda n: normal_moment(0.5, 0.1, n)]


def expect(poly: np.polynomial.Polynomial, moment) -> float:
    return sum(c * moment(p) for p, c in enumerate(poly.coef))


def model(X: np.ndarray) -> np.ndarray:
    return G[0](X[:, 0]) * G[1](X[:, 1]) * G[2](X[:, 2])


@pytest.mark.parametrize("cut", [None, [0.9, 0.3, 0.6]])
def test_alpha_beta_mean_var_are_the_analytic_moments(cut):
    X = mdr.sample(PROBLEM, N=10, cut_point=cut)
    S = mdr.analyze(PROBLEM, X, model(X), cut_point=cut)
    c = np.array([1.0, 0.5, 0.5] if cut is None else cut)  # default cut: the means
    gc = np.array([G[k](c[k]) for k in range(3)])
    m1 = np.array([expect(G[k], MOMENTS[k]) for k in range(3)])
    m2 = np.array([expect(G[k] ** 2, MOMENTS[k]) for k in range(3)])
    others = np.prod(gc) / gc  # prod_{j != k} g_j(c_j)
    np.testing.assert_allclose(S["alpha"], m1 * others, rtol=1e-12)
    np.testing.assert_allclose(S["beta"], m2 * others**2, rtol=1e-12)
    np.testing.assert_allclose(S["V"], m2 / m1**2 - 1.0, rtol=1e-10)
    assert S["F_c"] == pytest.approx(np.prod(gc), rel=1e-14)
    assert S["mean"] == pytest.approx(np.prod(m1), rel=1e-12)
    assert S["var"] == pytest.approx(np.prod(m2) - np.prod(m1) ** 2, rel=1e-10)
    V = m2 / m1**2 - 1.0
    np.testing.assert_allclose(S["S1"], V / (np.prod(1 + V) - 1), rtol=1e-10)
    np.testing.assert_allclose(S["ST"], V * np.prod(1 + V) / (1 + V) / (np.prod(1 + V) - 1),
                               rtol=1e-10)


def test_beta_of_several_outputs():
    X = mdr.sample(PROBLEM, N=6)
    Y = np.column_stack([model(X), 2.0 * model(X), X[:, 1] + 1.0])
    S = mdr.analyze(PROBLEM, X, Y)
    np.testing.assert_allclose(S["beta"][:, 1], 4.0 * S["beta"][:, 0], rtol=1e-13)
    # 1 + x2: only the x2 cut varies; beta_2 = E[(1 + x2)^2] = 1 + 2 E[x2] + E[x2^2]
    assert S["beta"][1, 2] == pytest.approx(1 + 2 * 0.5 + 1 / 3, rel=1e-13)
    assert S["beta"][0, 2] == pytest.approx(1.5**2, rel=1e-13)


def test_one_input_gets_all_the_variance():
    problem = {"num_vars": 1, "names": ["x"], "bounds": [[2.0, 0.5]], "dists": ["norm"]}
    X = mdr.sample(problem, N=4)
    S = mdr.analyze(problem, X, 1.0 + X[:, 0])
    assert S["N"] == 4 and S["evaluations"] == 5
    np.testing.assert_allclose(S["S1"], [1.0], rtol=1e-12)
    np.testing.assert_allclose(S["ST"], [1.0], rtol=1e-12)
    np.testing.assert_allclose(S["beta"], [3.0**2 + 0.5**2], rtol=1e-13)  # E[(1 + x)^2]


@pytest.mark.parametrize("order", [2.5, True, "2"])
def test_higher_order_must_be_an_integer(order):
    X = mdr.sample(PROBLEM, N=3)
    with pytest.raises(InputError, match="higher_order"):
        mdr.analyze(PROBLEM, X, model(X), higher_order=order)


@pytest.mark.parametrize("tol", [1.0, 1.5, -1e-9, "1e-6", None])
def test_zero_tolerance_outside_its_range_is_an_error(tol):
    """``zero_tol`` is a number in [0, 1): its ends and beyond, and non-numbers, are named."""
    X = mdr.sample(PROBLEM, N=3)
    with pytest.raises(InputError, match="zero_tol"):
        mdr.analyze(PROBLEM, X, model(X), zero_tol=tol)
    mdr.analyze(PROBLEM, X, model(X), zero_tol=0)  # its closed end is taken


def test_zero_tolerance_is_relative_to_the_largest_output():
    """|F(c)| <= zero_tol * max|Y| is 'zero': 1e-5 against outputs of ~150 is zero at 1e-6."""
    problem = {"num_vars": 2, "names": ["u", "v"], "bounds": [[1.0, 0.1], [100.0, 1.0]],
               "dists": ["norm", "norm"]}
    X = mdr.sample(problem, 10, cut_point=[1e-7, 100.0])  # F(c) = 1e-5, max|Y| ~ 150
    with pytest.raises(mdr.MDRUndefinedError, match="F_c"):
        mdr.analyze(problem, X, X[:, 0] * X[:, 1])
    S = mdr.analyze(problem, X, X[:, 0] * X[:, 1], zero_tol=1e-9)  # 1e-5 > 1.5e-7: defined
    assert S["F_c"] == pytest.approx(1e-5, rel=1e-9)


def test_zero_tolerance_of_a_cut_mean_is_relative_to_the_largest_output():
    """|alpha_k| <= zero_tol * max|Y| is 'zero' too: F = u v with E[u] = 1e-7 and the cut
    at v = 100 gives alpha_u = 1e-5 against outputs of a few hundred, zero at 1e-6."""
    problem = {"num_vars": 2, "names": ["u", "v"], "bounds": [[1e-7, 1.0], [100.0, 1.0]],
               "dists": ["norm", "norm"]}
    X = mdr.sample(problem, 10, cut_point=[1.0, 100.0])  # F(c) = 100: defined
    Y = X[:, 0] * X[:, 1]
    assert np.max(np.abs(Y)) > 100.0
    with pytest.raises(mdr.MDRUndefinedError, match=r"alpha\['u'"):
        mdr.analyze(problem, X, Y)
    S = mdr.analyze(problem, X, Y, zero_tol=1e-9)  # 1e-5 > 1e-9 max|Y|: defined
    assert S["F_c"] == pytest.approx(100.0, rel=1e-12)


def test_zero_tolerance_zero_still_rejects_exact_zeros():
    problem = {"num_vars": 2, "names": ["u", "v"], "bounds": [[-1.0, 1.0], [1.0, 3.0]],
               "dists": ["unif", "unif"]}
    X = mdr.sample(problem, 3, cut_point=[0.5, 2.0])  # symmetric nodes of u: E[u] = 0 exactly
    with pytest.raises(mdr.MDRUndefinedError, match=r"alpha\['u'"):
        mdr.analyze(problem, X, X[:, 0] * X[:, 1], zero_tol=0.0)
    X0 = mdr.sample(problem, 3, cut_point=[0.0, 2.0])  # F(c) = 0 exactly
    with pytest.raises(mdr.MDRUndefinedError, match="F_c"):
        mdr.analyze(problem, X0, X0[:, 0] * X0[:, 1], zero_tol=0.0)


@pytest.mark.parametrize("cut", [None, [1.1, -0.3, 1.95]])
def test_log_cumulants_are_the_cumulants_of_an_additive_log(cut):
    """ln F = sum_k (a_k x_k + q_k x_k^2), x_k ~ N(mu_k, sigma_k^2): MDR's approximation
    of ln F is exact (a sum of univariate terms), and with x = mu + sigma z each term is
    const + A z + Q z^2, whose cumulants are Q, A^2 + 2Q^2, 6A^2 Q + 8Q^3 and
    48A^2 Q^2 + 48Q^4 (from K(t) = -ln(1 - 2Qt)/2 + A^2 t^2 / (2(1 - 2Qt))); the 10-point
    Gauss-Hermite rule integrates the degree <= 8 powers exactly. The robust statistics
    (quantiles of F, :mod:`tvaopt.problems.robust`) are built on these."""
    mu, sigma = np.array([1.0, 0.0, 2.0]), np.array([0.2, 1.0, 0.1])
    a, q = np.array([0.5, -0.4, 1.0]), np.array([0.3, 0.1, -0.5])
    problem = {"num_vars": 3, "names": ["x1", "x2", "x3"],
               "bounds": [[m, s] for m, s in zip(mu, sigma, strict=True)], "dists": ["norm"] * 3}
    X = mdr.sample(problem, N=10, cut_point=cut)
    Y = np.exp(X @ a + X**2 @ q)[:, None]
    weights = parse_problem(problem, where="test").gauss(10)[1]
    got = mdr.log_cumulants(weights, Y)[:, 0]
    A, Q = (a + 2 * q * mu) * sigma, q * sigma**2
    const = a * mu + q * mu**2
    want = [np.sum(const + Q), np.sum(A**2 + 2 * Q**2), np.sum(6 * A**2 * Q + 8 * Q**3),
            np.sum(48 * A**2 * Q**2 + 48 * Q**4)]
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(mdr.log_cumulants(weights, Y, order=2)[:, 0], want[:2],
                               rtol=1e-10)


def test_design_rows_are_checked_relative_to_each_inputs_scale():
    """X must be mdr.sample's design to 1e-9 of each input's largest value: a stiffness of
    ~1e4 may carry rounding of 1e-6 (as from a CSV round trip), an inertia of ~0.1 may not
    be off by 1e-6."""
    problem = {"num_vars": 2, "names": ["k", "J"], "bounds": [[1.0e4, 500.0], [0.1, 0.01]],
               "dists": ["norm", "norm"]}
    X = mdr.sample(problem, 4)
    Y = X[:, 0] / X[:, 1]
    ref = mdr.analyze(problem, X, Y)
    Xk = X.copy()
    Xk[1, 0] += 1e-6  # 1e-10 of the stiffness's scale: accepted, same result
    S = mdr.analyze(problem, Xk, Y)
    np.testing.assert_allclose(S["ST"], ref["ST"], rtol=1e-12)
    XJ = X.copy()
    XJ[5, 1] += 1e-6  # 1e-5 of the inertia's scale: not the design
    with pytest.raises(InputError, match=r"X\[5, 1\]"):
        mdr.analyze(problem, XJ, Y)


def test_a_weak_input_keeps_its_variance_and_an_idle_one_gets_zero():
    """Only a cut flat to rounding is set to V_k = 0 (``CONSTANT_RTOL``^2 = 1e-24): an input
    with a real but tiny effect, F = (1 + x1)(1 + e x2) with e = 1e-7 (V_2 = (e^2 / 12) /
    (1 + e / 2)^2 = 8.3e-16, x2 uniform on [0, 1]), keeps its V and its indices; an input F
    does not depend on gets exactly 0."""
    X = mdr.sample(PROBLEM, N=6)
    e = 1e-7
    S = mdr.analyze(PROBLEM, X, (1.0 + X[:, 0]) * (1.0 + e * X[:, 1]))
    V = np.ravel(S["V"])
    V1 = 0.2**2 / 2.0**2  # Var(1 + x1) / E[1 + x1]^2, x1 ~ N(1, 0.2)
    assert V[0] == pytest.approx(V1, rel=1e-12)
    assert V[1] == pytest.approx((e**2 / 12) / (1 + e / 2) ** 2, rel=1e-6, abs=0)
    assert V[2] == 0.0
    ST = V[1] * (1 + V1) / ((1 + V1) * (1 + V[1]) - 1)
    assert np.ravel(S["ST"])[1] == pytest.approx(ST, rel=1e-6, abs=0)
