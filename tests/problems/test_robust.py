"""Robust design: MDR statistics under scatter against Monte Carlo, their limits, bad input.

Oracles: Monte Carlo with the exact solver (independent draws, no quadrature), a closed-form
case where MDR's multiplicative form is exact and one where it provably is not.
"""

from __future__ import annotations

import numpy as np
import pytest

import tvaopt
from helpers import TABLE1_BOUNDS, TABLE3_BOUNDS, random_designs
from tvaopt.errors import InputError
from tvaopt.problems.robust import monte_carlo, parse_robust
from tvaopt.sensitivity import mdr
from tvaopt.sensitivity.problem import parse_problem

DMF_SCATTER = {"k1": "5%", "c1": "5%", "Jp": "2%", "Js": "2%"}
TMD_SCATTER = {**DMF_SCATTER, "k0": "5%", "c0": "5%", "J0": "2%"}
CASES = [("dmf", TABLE1_BOUNDS, DMF_SCATTER), ("dmf_tmd", TABLE3_BOUNDS, TMD_SCATTER)]


def _mdr_and_mc(name, bounds, scatter, speed, n_designs, samples, seed=3):
    p = tvaopt.load_problem(name, speed=speed, objectives=["std_Tg"] * 4, robust={
        "scatter": scatter, "objectives": ["mean", "std", "q95", "mean+2std"]})
    D = random_designs(bounds, n_designs, seed=seed)
    X = np.column_stack([D[k] for k in p.var_names])
    F = p.measure(X, p.objective_names)
    rows = monte_carlo(p.spec.robust, p.decode(X), samples, seed=1)
    vals, _ = tvaopt.evaluate(p.model, rows, [speed], ["std_Tg"])
    y = vals["std_Tg"][:, 0].reshape(n_designs, samples)
    mc = np.stack([y.mean(1), y.std(1, ddof=1), np.quantile(y, 0.95, axis=1)], axis=1)
    return D, F, mc


def _tmd_detuning(D, speed):
    """Relative distance of each design's TMD frequency from the 3rd engine order."""
    if "k0" not in D:
        return np.full(len(next(iter(D.values()))), np.inf)
    return np.abs(np.sqrt(D["k0"] / D["J0"]) / (2 * np.pi) / (3 * speed / 60) - 1)


@pytest.mark.parametrize(("name", "bounds", "scatter"), CASES)
def test_mdr_moments_match_monte_carlo(name, bounds, scatter):
    """A quick version of the slow test below (3 designs, 5000 draws): mean within 1%, std
    within 5%, 95th percentile (Cornish-Fisher) within 2%."""
    for speed in (800.0, 1300.0, 1900.0):
        D, F, mc = _mdr_and_mc(name, bounds, scatter, speed, 3, 5000, seed=5)
        tuned = _tmd_detuning(D, speed) < 0.05
        np.testing.assert_allclose(F[~tuned, 0], mc[~tuned, 0], rtol=0.01)
        np.testing.assert_allclose(F[~tuned, 1], mc[~tuned, 1], rtol=0.05)
        np.testing.assert_allclose(F[~tuned, 2], mc[~tuned, 2], rtol=0.02)
        np.testing.assert_allclose(F[:, 3], F[:, 0] + 2 * F[:, 1], rtol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "bounds", "scatter"), CASES)
def test_mdr_moments_match_monte_carlo_20000(name, bounds, scatter):
    """10 random designs at 3 speeds, 20 000 draws each. A TMD tuned within 5% of the 3rd
    order sits on a sharp anti-resonance whose position depends on k0/J0: an interaction MDR
    cannot see (see test_mdr_misses_the_tuned_tmd_interaction); those designs are excluded
    and counted."""
    excluded = 0
    for speed in (800.0, 1300.0, 1900.0):
        D, F, mc = _mdr_and_mc(name, bounds, scatter, speed, 10, 20000)
        tuned = _tmd_detuning(D, speed) < 0.05
        excluded += int(tuned.sum())
        np.testing.assert_allclose(F[~tuned, 0], mc[~tuned, 0], rtol=0.01)
        np.testing.assert_allclose(F[~tuned, 1], mc[~tuned, 1], rtol=0.05)
    assert excluded <= 1  # seed 3: one dmf_tmd design at 800 rpm, 3.5% from tuning


def test_mdr_misses_the_tuned_tmd_interaction():
    """The built failing case: a lightly damped TMD tuned exactly to the 3rd order at
    800 rpm. Its std(Tg) depends on sqrt(k0/J0) through a sharp minimum, an interaction of
    k0 and J0; MDR's standard deviation is far from Monte Carlo's."""
    speed = 800.0
    J0 = 0.1
    k0 = J0 * (2 * np.pi * 3 * speed / 60) ** 2
    p = tvaopt.load_problem("dmf_tmd", speed=speed, objectives=["std_Tg"] * 2, robust={
        "scatter": {"k0": "5%", "J0": "5%"}, "objectives": ["mean", "std"]})
    x = p.design_vector({**p.named_designs["nominal"], "k0": k0, "J0": J0, "c0": 0.01})[None]
    F = p.measure(x, p.objective_names)[0]
    rows = monte_carlo(p.spec.robust, p.decode(x), 20000, seed=2)
    y = tvaopt.evaluate(p.model, rows, [speed], ["std_Tg"])[0]["std_Tg"][:, 0]
    assert abs(F[1] / y.std(ddof=1) - 1) > 0.2


def test_mdr_is_exact_for_products_and_misses_a_difference():
    """F = g1(d1) g2(d2): MDR's mean and variance are exact. F = 1 + (d1 - d2)^2 about the
    mean: the cross term vanishes on both cuts and MDR gives half the variance."""
    sd = 0.05
    problem = {"num_vars": 2, "names": ["a", "b"], "bounds": [[1.0, sd], [1.0, sd]],
               "dists": ["norm", "norm"]}
    X = mdr.sample(problem, N=10)
    _, w = parse_problem(problem, where="test").gauss(10)
    prod = (X[:, 0] ** 2 * np.exp(X[:, 1]))[:, None]
    _, _, _, mean, total = mdr.cut_moments(w, prod)
    m_a2, m_a4 = 1 + sd**2, 1 + 6 * sd**2 + 3 * sd**4  # E[a^2], E[a^4] for a ~ N(1, sd)
    m_e, m_e2 = np.exp(1 + sd**2 / 2), np.exp(2 + 2 * sd**2)  # lognormal moments
    np.testing.assert_allclose(mean, m_a2 * m_e, rtol=1e-12)
    np.testing.assert_allclose(mean**2 * total, m_a4 * m_e2 - (m_a2 * m_e) ** 2, rtol=1e-9)
    diff = (1 + (X[:, 0] - X[:, 1]) ** 2)[:, None]
    _, _, _, mean, total = mdr.cut_moments(w, diff)
    true_var = 8 * sd**4  # Var[(a - b)^2], a - b ~ N(0, 2 sd^2)
    np.testing.assert_allclose(mean, 1 + 2 * sd**2, rtol=1e-4)
    np.testing.assert_allclose(mean**2 * total / true_var, 0.5, rtol=0.01)


def test_robust_population_is_one_solver_call(monkeypatch):
    import tvaopt.problems.absorber as absorber
    calls = []
    real = absorber.evaluate

    def counting(model, params, *args, **kwargs):
        calls.append(len(next(iter(params.values()))))
        return real(model, params, *args, **kwargs)

    monkeypatch.setattr(absorber, "evaluate", counting)
    p = tvaopt.load_problem("dmf_tmd", speed=800, robust={"scatter": TMD_SCATTER,
                                                          "objectives": ["mean+2std", "mean"]})
    X = np.random.default_rng(0).uniform(p.xl, p.xu, (40, p.n_var))
    out = p.evaluate(X, return_as_dictionary=True)
    assert calls == [40 * (7 * 10 + 1)]
    assert p.objective_names == ["std_Tg@mean+2std", "std_Tf@mean"]
    assert out["F"].shape == (40, 2) and np.all(np.isfinite(out["F"]))
    # the first MDR point of each design is the design itself
    nominal = p.measure(X[:3], ["std_Tg", "std_Tf"])
    assert np.all(out["F"][:3, 0] > nominal[:3, 0])


def test_range_problem_statistic_is_of_the_speed_integral():
    p = tvaopt.load_problem("dmf_range", robust={"scatter": DMF_SCATTER,
                                                 "objectives": ["mean", "std"]})
    assert p.objective_names == ["F_std_Tg@mean", "F_std_Tf@std"]
    x = p.design_vector("nominal")[None]
    nominal = p.measure(x, ["std_Tg"])[0, 0]
    F = p.measure(x, p.objective_names)[0]
    assert F[0] == pytest.approx(nominal, rel=0.02) and F[1] > 0


@pytest.mark.parametrize(("robust", "match"), [
    ({"scatter": {"kx": "5%"}}, r"robust.scatter = 'kx'.*one of Jp, Js, c1, cv, k1, kv"),
    ({"scatter": {"k1": "-5%"}}, r"robust.scatter.k1 = '-5%'"),
    ({"scatter": {"k1": "60%"}}, r"robust.scatter.k1.rel = 0.6.*\(0, 0.5\]"),
    ({"scatter": {"k1": {"dist": "normal", "rel": -0.05}}}, r"rel = -0.05"),
    ({"scatter": {"k1": {"dist": "cauchy", "rel": 0.05}}}, r"dist = 'cauchy'"),
    ({"scatter": {"k1": {"rel": 0.05, "abs": 10.0}}}, r"exactly one of rel"),
    ({"scatter": {"k1": "5%"}, "objectives": "median"}, r"robust.objectives = 'median'"),
    ({"scatter": {"k1": "5%"}, "objectives": ["mean"]}, r"one statistic, or a list of 2"),
    ({"scatter": {"k1": "5%"}, "objectives": "q100"}, r"q100"),
    ({"scatter": {"Jp": "30%"}}, r"robust.scatter.Jp.*keep the parameter's sign"),
    ({"scatter": {"k1": "5%"}, "nodes": 1}, r"robust.nodes = 1"),
    ({"scatters": {}}, r"robust.scatters"),
])
def test_bad_robust_input(robust, match):
    with pytest.raises(InputError, match=match):
        tvaopt.load_problem("dmf", speed=800, robust=robust)


def test_a_relative_scatter_of_exactly_50_percent_is_allowed():
    """The documented range of ``rel`` is (0, 0.5]: its upper end is taken (a uniform
    scatter keeps every node's sign there), anything above is an error."""
    scatter = {"k1": {"dist": "uniform", "rel": 0.5}}
    p = tvaopt.load_problem("dmf", speed=800, robust={"scatter": scatter})
    assert p.spec.robust.scatter[0].rel == 0.5
    with pytest.raises(InputError, match=r"robust.scatter.k1.rel = 0.5000001.*\(0, 0.5\]"):
        tvaopt.load_problem("dmf", speed=800, robust={"scatter": {
            "k1": {"dist": "uniform", "rel": 0.5000001}}})
    with pytest.raises(InputError, match=r"robust.scatter.k1.rel = 0.0.*\(0, 0.5\]"):
        tvaopt.load_problem("dmf", speed=800, robust={"scatter": {  # its open end
            "k1": {"dist": "uniform", "rel": 0.0}}})


@pytest.mark.parametrize("samples", [1, 0, 2.0, True])
def test_monte_carlo_needs_two_draws_or_more(samples):
    robust = parse_robust({"scatter": {"k1": "5%"}}, tvaopt.dmf(), 2, "test")
    design = {"k1": np.array([12732.0]), "c1": np.array([30.0])}
    with pytest.raises(InputError, match=r"samples = .*an integer >= 2"):
        monte_carlo(robust, design, samples, seed=0)
    assert monte_carlo(robust, design, 2, seed=0)["k1"].shape == (2,)


def test_truncated_normal_draws_by_hand():
    """``truncnorm`` at +-1.5 sd: every draw within the clip, symmetric about the nominal,
    with the truncated normal's standard deviation, sd sqrt(1 - 2 c phi(c) / (2 Phi(c) - 1))
    for c = 1.5 (written out here with math.erf)."""
    import math
    c, rel = 1.5, 0.05
    robust = parse_robust({"scatter": {"k1": {"dist": "truncnorm", "rel": rel, "clip": c}}},
                          tvaopt.dmf(), 2, "test")
    u = monte_carlo(robust, {"k1": np.array([1.0])}, 40000, seed=2)["k1"]
    assert np.all(np.abs(u - 1.0) <= c * rel * (1 + 1e-12))
    phi = math.exp(-c * c / 2) / math.sqrt(2 * math.pi)
    mass = math.erf(c / math.sqrt(2))  # 2 Phi(c) - 1
    sd = rel * math.sqrt(1 - 2 * c * phi / mass)
    assert u.mean() == pytest.approx(1.0, abs=4 * sd / np.sqrt(u.size))
    assert u.std() == pytest.approx(sd, rel=0.02)
    assert np.mean(u > 1.0) == pytest.approx(0.5, abs=0.01)


def test_constraint_statistic_needs_a_robust_problem():
    with pytest.raises(InputError, match=r"statistic = 'q95'.*robust problem"):
        tvaopt.load_problem("dmf", speed=800, constraints=[
            {"name": "twist", "measure": "ptp_twist", "max": 0.1, "statistic": "q95"}])
    p = tvaopt.load_problem("dmf", speed=800, robust={"scatter": DMF_SCATTER}, constraints=[
        {"name": "twist", "measure": "peak_twist", "max": 0.1, "statistic": "q95"}])
    out = p.evaluate(p.design_vector("nominal")[None], return_as_dictionary=True)
    assert out["G"].shape == (1, 1) and out["G"][0, 0] < 0


def test_absolute_and_relative_scatter_by_hand():
    """``abs``: value + u, u ~ N(0, 2000); ``rel``: value u, u ~ N(1, 0.05). Three Gauss-Hermite
    nodes of N(mu, sd) are mu and mu +- sd sqrt(3)."""
    robust = parse_robust({"nodes": 3, "objectives": ["mean", "mean"],
                           "scatter": {"kv": {"dist": "normal", "abs": 2000.0},
                                       "k1": "5%"}}, tvaopt.dmf(), 2, "test")
    design = {"k1": np.array([12732.0]), "c1": np.array([30.0]), "Jp": np.array([1.8]),
              "Js": np.array([0.9]), "kv": np.array([1e5]), "cv": np.array([0.1])}
    rows = robust.expand(design)
    s3 = np.sqrt(3.0)
    np.testing.assert_allclose(np.unique(rows["kv"].round(6)),
                               [1e5 - 2000 * s3, 1e5, 1e5 + 2000 * s3], rtol=1e-9)
    np.testing.assert_allclose(np.unique(rows["k1"].round(6)),
                               [12732 * (1 - 0.05 * s3), 12732.0, 12732 * (1 + 0.05 * s3)],
                               rtol=1e-9)
    draws = monte_carlo(robust, design, 20000, seed=0)
    assert draws["kv"].mean() == pytest.approx(1e5, abs=50.0)
    assert draws["kv"].std() == pytest.approx(2000.0, rel=0.03)
    assert draws["k1"].std() == pytest.approx(0.05 * 12732, rel=0.03)


@pytest.mark.parametrize("p", [0.95, 0.05, 0.5])
def test_cornish_fisher_quantile_by_hand(p):
    """The quantile of ln F from its first four cumulants, the expansion typed out here
    (Cornish-Fisher to the order of the kurtosis): skewness and excess kurtosis each move it,
    and a zero variance leaves exp(mean)."""
    from scipy.special import ndtri

    from tvaopt.problems.robust import _quantile
    k1, k2, k3, k4 = 0.3, 0.04, 0.002, 0.0003
    z = float(ndtri(p))
    sd = k2 ** 0.5
    g1, g2 = k3 / sd ** 3, k4 / sd ** 4
    w = z + (z**2 - 1) * g1 / 6 + (z**3 - 3 * z) * g2 / 24 - (2 * z**3 - 5 * z) * g1**2 / 36
    got = _quantile(np.array([[k1], [k2], [k3], [k4]]), p)
    assert got[0] == pytest.approx(np.exp(k1 + sd * w), rel=1e-14)
    no_kurtosis = _quantile(np.array([[k1], [k2], [k3], [0.0]]), p)
    assert abs(no_kurtosis[0] / got[0] - 1) > 1e-5 or abs(z**3 - 3 * z) < 1e-12
    assert _quantile(np.array([[k1], [0.0], [k3], [k4]]), p)[0] == pytest.approx(np.exp(k1),
                                                                                  rel=1e-15)
