"""Gauss rules of the input distributions (paper Eq. 9) against analytic moments."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.stats as st
from scipy.integrate import quad
from sensitivity_oracles import normal_moment, uniform_moment

from tvaopt.sensitivity.distributions import (
    LogNormal,
    Normal,
    TruncatedNormal,
    Uniform,
    gauss_hermite,
    truncnorm_gauss,
)


@pytest.mark.parametrize("N", [2, 5, 10])
def test_normal_rule_exact_to_degree_2N_minus_1(N):
    nodes, w = Normal(1.5, 0.4).gauss(N)
    assert w.sum() == pytest.approx(1.0, abs=1e-15)
    for n in range(2 * N):
        assert w @ nodes**n == pytest.approx(normal_moment(1.5, 0.4, n), rel=1e-12)
    # degree 2N is not exact: it really is an N-point rule, of the standardised density too
    z, wz = Normal(0.0, 1.0).gauss(N)
    assert wz @ z ** (2 * N) != pytest.approx(normal_moment(0.0, 1.0, 2 * N), rel=1e-3)


def test_normal_rule_outer_node_at_N10():
    """The paper's N = 10: outer nodes 4.859 sd from the mean (can leave optimisation bounds)."""
    z, _ = gauss_hermite(10)
    assert z.max() == pytest.approx(4.859462828332312, rel=1e-12)


@pytest.mark.parametrize("N", [2, 4, 9])
def test_uniform_rule_exact_to_degree_2N_minus_1(N):
    nodes, w = Uniform(2.0, 5.0).gauss(N)
    assert np.all((nodes > 2.0) & (nodes < 5.0))
    for n in range(2 * N):
        assert w @ nodes**n == pytest.approx(uniform_moment(2.0, 5.0, n), rel=1e-12)


TRUNCATIONS = [(-1.0, 2.0), (0.0, math.inf), (-math.inf, 0.5), (3.0, math.inf), (-0.1, 0.1),
               (-2.0, -1.5)]


@pytest.mark.parametrize(("a", "b"), TRUNCATIONS)
def test_truncnorm_rule_moments_against_scipy(a, b):
    """Standardised truncations, low degree (where scipy's moments are accurate)."""
    N = 5
    z, w = truncnorm_gauss(N, a, b)
    assert np.all((z >= a) & (z <= b))
    assert w.sum() == pytest.approx(1.0, abs=1e-14)
    for n in range(2 * N):
        assert w @ z**n == pytest.approx(st.truncnorm.moment(n, a, b), rel=1e-10, abs=1e-13)


@pytest.mark.parametrize(("a", "b"), TRUNCATIONS)
def test_truncnorm_rule_smooth_integrand_against_quad(a, b):
    """E[cos(3u)] under the truncated density, N = 16, against adaptive quadrature."""
    z, w = truncnorm_gauss(16, a, b)
    dist = st.truncnorm(a, b)
    lo, hi = max(a, dist.ppf(1e-16)), min(b, dist.isf(1e-16))
    exact = quad(lambda u: math.cos(3 * u) * dist.pdf(u), lo, hi, epsabs=1e-14, limit=200)[0]
    assert w @ np.cos(3 * z) == pytest.approx(exact, abs=1e-10)


@pytest.mark.parametrize("N", [10, 40, 100])
def test_truncnorm_without_truncation_is_gauss_hermite(N):
    z, w = truncnorm_gauss(N, -math.inf, math.inf)
    zh, wh = gauss_hermite(N)
    np.testing.assert_allclose(z, zh, atol=1e-12)
    np.testing.assert_allclose(w, wh, atol=1e-14)


def test_truncnorm_distribution_scaling_and_mean():
    d = TruncatedNormal(0.0, math.inf, 1.0, 2.0)  # SALib: [lower, upper, mean, sd]
    nodes, w = d.gauss(8)
    assert np.all(nodes > 0.0)
    ref = st.truncnorm(-0.5, math.inf, loc=1.0, scale=2.0)
    assert d.mean() == pytest.approx(ref.mean(), rel=1e-12)
    assert w @ nodes**2 == pytest.approx(ref.moment(2), rel=1e-10)


def test_lognormal_rule():
    d = LogNormal(0.2, 0.3)  # ln X ~ N(0.2, 0.3)
    nodes, w = d.gauss(20)
    assert d.mean() == pytest.approx(math.exp(0.2 + 0.045), rel=1e-14)
    for k in (1, 2, 3):
        assert w @ nodes**k == pytest.approx(math.exp(0.2 * k + 0.5 * (0.3 * k) ** 2), rel=1e-12)
