"""MDR indices (paper Eqs. 7-10) against analytic oracles."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from sensitivity_oracles import (
    g_function,
    g_function_V,
    ishigami,
    ishigami_indices,
    normal_moment,
    poly_mean,
    poly_V,
    product_indices,
    uniform_moment,
)

from tvaopt.errors import InputError
from tvaopt.sensitivity import mdr
from tvaopt.sensitivity.distributions import gauss_hermite

# ---- the design --------------------------------------------------------------------------


def test_sample_layout(normal_problem):
    N = 4
    X = mdr.sample(normal_problem, N)
    assert X.shape == (3 * N + 1, 3)
    np.testing.assert_array_equal(X[0], [1.0, 2.0, 3.0])  # default cut point: the means
    z, _ = gauss_hermite(N)
    for k, (mu, sd) in enumerate(normal_problem["bounds"]):
        block = X[1 + k * N : 1 + (k + 1) * N]
        np.testing.assert_allclose(block[:, k], mu + sd * z, rtol=1e-15)
        others = np.delete(block, k, axis=1)
        np.testing.assert_array_equal(others, np.tile(np.delete(X[0], k), (N, 1)))


def test_sample_cut_point_any_point_array_or_mapping(normal_problem):
    X1 = mdr.sample(normal_problem, 3, cut_point=[0.5, -1.0, 7.0])
    X2 = mdr.sample(normal_problem, 3, cut_point={"x3": 7.0, "x1": 0.5, "x2": -1.0})
    np.testing.assert_array_equal(X1, X2)
    np.testing.assert_array_equal(X1[0], [0.5, -1.0, 7.0])
    assert X1[1, 1:].tolist() == [-1.0, 7.0]


# ---- product functions: MDR is exact -----------------------------------------------------

# g_i polynomials (ascending coefficients): degree <= 2, so N >= 3 integrates g_i^2 exactly.
G_COEFFS = [[0.0, 1.0], [1.0, 0.5, 0.25], [2.0, -1.0, 0.5]]


def _product(X: np.ndarray) -> np.ndarray:
    return np.prod([np.polynomial.polynomial.polyval(X[:, i], c)
                    for i, c in enumerate(G_COEFFS)], axis=0)


def _product_oracle(problem):
    moments = [lambda n, mu=mu, sd=sd: normal_moment(mu, sd, n) for mu, sd in problem["bounds"]]
    V = np.array([poly_V(c, mom) for c, mom in zip(G_COEFFS, moments, strict=True)])
    mean = np.prod([poly_mean(c, mom) for c, mom in zip(G_COEFFS, moments, strict=True)])
    return V, mean


@pytest.mark.parametrize("cut_point", [None, [1.3, 1.1, 2.0]])
@pytest.mark.parametrize("N", [3, 10])
def test_product_of_normals_exact(normal_problem, N, cut_point):
    X = mdr.sample(normal_problem, N, cut_point=cut_point)
    S = mdr.analyze(normal_problem, X, _product(X), higher_order=3)
    V, mean = _product_oracle(normal_problem)
    S1, ST, D = product_indices(V)
    np.testing.assert_allclose(S["V"], V, rtol=1e-10)
    np.testing.assert_allclose(S["S1"], S1, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(S["ST"], ST, rtol=1e-9, atol=1e-12)
    assert S["mean"] == pytest.approx(mean, rel=1e-12)
    assert S["var"] == pytest.approx(mean**2 * D, rel=1e-9)
    for i, j in itertools.combinations(range(3), 2):
        assert S["S2"][i, j] == S["S2"][j, i] == pytest.approx(V[i] * V[j] / D, rel=1e-9)
    assert np.all(np.diag(S["S2"]) == 0.0)
    assert S["S_higher"][("x1", "x2", "x3")] == pytest.approx(np.prod(V) / D, rel=1e-9)
    # MDR decomposes all of the (approximated) variance
    assert sum(S["S1"]) + sum(S["S_higher"].values()) == pytest.approx(1.0, abs=1e-12)
    assert S["evaluations"] == 3 * N + 1 and S["N"] == N
    assert S["names"] == ["x1", "x2", "x3"]


def test_linear_product_exact_with_two_nodes(normal_problem):
    """g_i = x_i: V_i = (sd/mean)^2, and N = 2 integrates x^2 exactly."""
    X = mdr.sample(normal_problem, 2)
    S = mdr.analyze(normal_problem, X, np.prod(X, axis=1))
    V = np.array([(sd / mu) ** 2 for mu, sd in normal_problem["bounds"]])
    S1, ST, _ = product_indices(V)
    np.testing.assert_allclose(S["S1"], S1, rtol=1e-12)
    np.testing.assert_allclose(S["ST"], ST, rtol=1e-12)


def test_mixed_distributions_and_several_outputs():
    problem = {"num_vars": 3, "names": ["a", "b", "c"],
               "bounds": [[2.0, 0.3], [1.0, 4.0], [0.5, 0.1]], "dists": ["norm", "unif", "lognorm"]}
    X = mdr.sample(problem, 12)
    Y = np.column_stack([X[:, 0] ** 2 * X[:, 1], X[:, 1] * np.exp(X[:, 2]), np.full(len(X), 3.0)])
    S = mdr.analyze(problem, X, Y, output_names=["F1", "F2", "F3"], higher_order=2)
    assert S["S2"].shape == (3, 3, 3) and S["S_higher"][("a", "b")].shape == (3,)
    np.testing.assert_array_equal(S["S2"][0, 1], S["S_higher"][("a", "b")])
    assert S["S1"].shape == S["ST"].shape == S["alpha"].shape == (3, 3)
    assert S["F_c"].shape == S["constant"].shape == (3,)
    # F1 = a^2 b: a normal, b uniform
    V_a = normal_moment(2.0, 0.3, 4) / normal_moment(2.0, 0.3, 2) ** 2 - 1
    V_b = uniform_moment(1.0, 4.0, 2) / uniform_moment(1.0, 4.0, 1) ** 2 - 1
    np.testing.assert_allclose(S["ST"][:, 0], product_indices([V_a, V_b, 0.0])[1], rtol=1e-10,
                               atol=1e-14)
    # F2 = b exp(c), ln c ~ N(0.5, 0.1): exp(c) is not a polynomial in ln c; N = 12 converges
    mu, s = 0.5, 0.1
    e1 = sum(w * math.exp(math.exp(mu + s * z)) for z, w in zip(*gauss_hermite(60), strict=True))
    e2 = sum(w * math.exp(2 * math.exp(mu + s * z)) for z, w in zip(*gauss_hermite(60),
                                                                        strict=True))
    np.testing.assert_allclose(S["ST"][:, 1], product_indices([0.0, V_b, e2 / e1**2 - 1])[1],
                               rtol=1e-8, atol=1e-14)
    # F3 constant: documented zeros, flagged
    assert S["constant"].tolist() == [False, False, True]
    assert np.all(S["S1"][:, 2] == 0.0) and np.all(S["ST"][:, 2] == 0.0)
    frames = S.to_df()
    assert len(frames) == 3 and list(frames[0].index) == ["a", "b", "c"]


# ---- Sobol G function: a product with a kink --------------------------------------------

G_A = np.array([0.5, 1.0, 4.5, 9.0])
G_PROBLEM = {"num_vars": 4, "names": ["x1", "x2", "x3", "x4"], "bounds": [[0.0, 1.0]] * 4}


def _g_error(N: int) -> float:
    X = mdr.sample(G_PROBLEM, N)
    S = mdr.analyze(G_PROBLEM, X, g_function(X, G_A))
    return float(np.max(np.abs(S["ST"] - product_indices(g_function_V(G_A))[1])))


def test_g_function_converges_in_N():
    """The G function is a product, so MDR's only error is Gauss-Legendre's on |4x - 2|.

    The kink at x = 0.5 limits the rule to algebraic convergence (measured: max ST error
    9.7e-3 at N = 4, 1.7e-3 at N = 10, 7.0e-4 at N = 16, about N^-2 for even N); N = 2 puts
    the two nodes symmetric about the kink, every cut is constant and all indices are 0.
    """
    err4, err10, err16 = _g_error(4), _g_error(10), _g_error(16)
    assert err16 < err10 < err4
    assert err16 < 1e-3
    assert err4 > 5e-3  # the kink really limits convergence (a smooth g would be ~1e-12)


# ---- Ishigami: a documented limitation ----------------------------------------------------


def test_ishigami_interaction_missed():
    """MDR with the cut point at the mean misses the x1-x3 interaction entirely.

    On both cuts through c = 0 the term b x3^4 sin(x1) vanishes, so the x3 cut is constant and
    MDR gives S1_3 = ST_3 = 0 where the analytic ST_3 = 0.2437; the remaining cuts are those of
    10 + sin(x1) and 10 + 7 sin^2(x2), whose V_k are known in closed form.
    """
    problem = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-math.pi, math.pi]] * 3}
    X = mdr.sample(problem, 16)
    S = mdr.analyze(problem, X, ishigami(X, shift=10.0))
    S1_true, ST_true = ishigami_indices()
    assert S1_true[2] == 0.0  # x3 has no first-order effect; all of ST_3 is interaction
    assert ST_true[2] == pytest.approx(0.2437, abs=1e-4)
    assert S["ST"][2] == S["S1"][2] == 0.0
    V_mdr = [0.5 / 100.0, (100 + 70 + 49 * 3 / 8) / 13.5**2 - 1.0, 0.0]
    np.testing.assert_allclose(S["V"], V_mdr, rtol=1e-9, atol=1e-15)
    # MDR's multiplicative structure: ST_i / S1_i = prod_{k != i}(1 + V_k), close to 1 here
    np.testing.assert_allclose(S["ST"][:2] / S["S1"][:2], [1 + V_mdr[1], 1 + V_mdr[0]],
                               rtol=1e-9)
    # ... so x1, whose true ST_1 = 0.558 is mostly interaction, is far underestimated
    assert ST_true[0] == pytest.approx(0.5576, abs=1e-4)
    assert S["ST"][0] < 0.2
    # ... and x2's share overestimated (true S1_2 = 0.442), as the variance is misattributed
    assert S["S1"][1] > S1_true[1] + 0.3


# ---- undefined cases ----------------------------------------------------------------------


def test_zero_at_cut_point_is_an_error():
    problem = {"num_vars": 2, "names": ["u", "v"], "bounds": [[0.0, 1.0], [2.0, 0.1]],
               "dists": ["norm", "norm"]}
    X = mdr.sample(problem, 5)
    with pytest.raises(mdr.MDRUndefinedError, match=r"F_c\['torque'\]"):
        mdr.analyze(problem, X, X[:, 0] * X[:, 1], output_names=["torque"])


def test_zero_mean_cut_is_an_error_naming_input_and_output():
    problem = {"num_vars": 2, "names": ["u", "v"], "bounds": [[0.0, 1.0], [2.0, 0.1]],
               "dists": ["norm", "norm"]}
    X = mdr.sample(problem, 5, cut_point=[1.0, 2.0])  # F(c) = 2, but E[u] = 0
    Y = np.column_stack([X[:, 1], X[:, 0] * X[:, 1]])
    with pytest.raises(mdr.MDRUndefinedError, match=r"alpha\['u', 'F2'\]") as info:
        mdr.analyze(problem, X, Y, output_names=["F1", "F2"])
    assert isinstance(info.value, InputError)


def test_constant_output_policy(normal_problem):
    X = mdr.sample(normal_problem, 4)
    Y = np.full(len(X), 2.5)
    S = mdr.analyze(normal_problem, X, Y)
    assert S["constant"] is True
    assert np.all(S["S1"] == 0.0) and np.all(S["ST"] == 0.0) and S["var"] == 0.0
    with pytest.raises(mdr.MDRUndefinedError, match="constant"):
        mdr.analyze(normal_problem, X, Y, on_constant="raise")


# ---- bad input ----------------------------------------------------------------------------


def _problem(**changes):
    base = {"num_vars": 2, "names": ["a", "b"], "bounds": [[1.0, 0.1], [0.0, 1.0]],
            "dists": ["norm", "unif"]}
    base.update(changes)
    return base


@pytest.mark.parametrize(("problem", "match"), [
    (_problem(dists=["norm", "gamma"]), "gamma"),
    (_problem(dists=["norm", 3]), "dists"),
    (_problem(bounds=[[1.0, 0.1, 5.0], [0.0, 1.0]]), "2 values"),
    (_problem(dists=["norm", "truncnorm"]), "4 values"),
    (_problem(bounds=[[1.0, 0.0], [0.0, 1.0]]), "sd"),
    (_problem(bounds=[[1.0, -0.1], [0.0, 1.0]]), "sd"),
    (_problem(bounds=[[1.0, 0.1], [0.0, 1.0, 2.0, 0.0]], dists=["norm", "truncnorm"]), "sd"),
    (_problem(bounds=[[1.0, 0.1], [0.0, 0.0]], dists=["lognorm", "lognorm"]), "sigma"),
    (_problem(bounds=[[1.0, 0.1], [1.0, 1.0]]), "lower < upper"),
    (_problem(bounds=[[1.0, 0.1], [2.0, 1.0]]), "lower < upper"),
    (_problem(bounds=[[1.0, 0.1], [2.0, 1.0, 0.0, 1.0]], dists=["norm", "truncnorm"]),
     "lower < upper"),
    (_problem(bounds=[[math.inf, 0.1], [0.0, 1.0]]), "finite"),
    (_problem(num_vars=3), "names"),
    (_problem(names=["a"]), "names"),
    (_problem(names=["a", "a"]), "unique"),
    (_problem(bounds=[[1.0, 0.1]]), "bounds"),
    (_problem(dists=["norm"]), "dists"),
    (_problem(num_vars=0), "num_vars"),
    (_problem(groups=["g", "g"]), "groups"),
    (_problem(bound=[]), "problem key"),
    ({"num_vars": 1, "names": ["a"]}, "bounds"),
    ([1, 2], "problem"),
])
def test_bad_problem(problem, match):
    with pytest.raises(InputError, match=match):
        mdr.sample(problem, 4)
    with pytest.raises(InputError, match=match):
        mdr.analyze(problem, np.zeros((9, 2)), np.ones(9))


@pytest.mark.parametrize("N", [1, 0, -3, 2.5, True, 101, "10"])
def test_bad_number_of_nodes(N):
    with pytest.raises(InputError, match="N"):
        mdr.sample(_problem(), N)


def test_analyze_checks_X_and_Y():
    problem = _problem()
    X = mdr.sample(problem, 4)
    Y = X[:, 0] + X[:, 1] + 1.0
    mdr.analyze(problem, X, Y)  # the valid case
    bad_point = X.copy()
    bad_point[6, 1] += 1e-3
    cases = [
        (dict(X=X, Y=Y[:-1]), "Y.shape"),
        (dict(X=X, Y=Y[:, None, None]), "Y.shape"),
        (dict(X=X, Y=np.column_stack([Y, Y])[:-2]), "Y.shape"),
        (dict(X=X[:-1], Y=Y[:-1]), "X.shape"),
        # m N + 1 rows for N = 1 and N = 0: X's shape is wrong, not an N the caller gave
        (dict(X=X[:3], Y=Y[:3]), r"X.shape = \(3, 2\) .*N >= 2"),
        (dict(X=X[:1], Y=Y[:1]), r"X.shape = \(1, 2\) .*N >= 2"),
        (dict(X=X[:, :1], Y=Y), "X.shape"),
        (dict(X=bad_point, Y=Y), r"X\[6, 1\]"),
        (dict(X=X, Y=Y, N=3), "X.shape"),
        (dict(X=X, Y=Y, cut_point=[1.0, 0.6]), r"X\[0, 1\]"),
        (dict(X=X, Y=np.where(np.arange(9) == 4, np.nan, Y)), r"Y\[4, 0\]"),
        (dict(X=X, Y=Y, higher_order=3), "higher_order"),
        (dict(X=X, Y=Y, higher_order=1), "higher_order"),
        (dict(X=X, Y=Y, on_constant="ignore"), "on_constant"),
        (dict(X=X, Y=Y, output_names=["a", "b"]), "output_names"),
    ]
    for kwargs, match in cases:
        with pytest.raises(InputError, match=match):
            mdr.analyze(problem, **kwargs)


@pytest.mark.parametrize(
    "cut_point", [[1.0], [1.0, math.nan], {"a": 1.0}, {"a": 1, "b": 0, "z": 1}]
)
def test_bad_cut_point(cut_point):
    with pytest.raises(InputError, match="cut_point"):
        mdr.sample(_problem(), 4, cut_point=cut_point)
