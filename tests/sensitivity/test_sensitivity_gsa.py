"""GSA of an optimisation problem through its batch ``measure`` interface (fake problem)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
from sensitivity_oracles import normal_moment, product_indices

from tvaopt.errors import InputError
from tvaopt.sensitivity import mdr
from tvaopt.sensitivity.gsa import compare_on_problem, run_gsa, salib_problem_about

NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}  # paper Table 1
POWERS = {"prod": (1, 1, 1, 1), "mixed": (1, 2, 3, 1)}  # measure = prod_i x_i^p_i


class FakeProblem:
    """The problems layer's interface; measures are analytic product functions."""

    def __init__(self) -> None:
        self.var_names = ["k1", "c1", "Jp", "Js"]
        self.xl = np.array([10312.0, 0.0, 0.2, 0.1])
        self.xu = np.array([26242.0, 100.0, 3.6, 2.0])
        self.named_designs = {"nominal": dict(NOMINAL), "no_damping": {**NOMINAL, "c1": 0.0}}
        self.calls: list[tuple[int, list[str]]] = []

    def measure(self, X: np.ndarray, measures: Sequence[str]) -> np.ndarray:
        self.calls.append((len(X), list(measures)))
        if np.any(X[:, [0, 2, 3]] <= 0) or np.any(X[:, 1] < 0):
            raise InputError("design", "non-physical", "k1, Jp, Js > 0 and c1 >= 0",
                             where="FakeProblem.measure")
        return np.column_stack([np.prod(X ** np.array(POWERS[m]), axis=1) for m in measures])


def _analytic_ST(powers, means, sds):
    V = [normal_moment(mu, s, 2 * p) / normal_moment(mu, s, p) ** 2 - 1
         for p, mu, s in zip(powers, means, sds, strict=True)]
    return product_indices(V)[1]


def test_mdr_gsa_about_nominal_is_one_batch_and_exact():
    problem = FakeProblem()
    S = run_gsa(problem, "nominal", ["prod", "mixed"])  # paper setting: normal, CoV 0.1, N 10
    assert problem.calls == [(4 * 10 + 1, ["prod", "mixed"])]
    assert S["method"] == "mdr" and S["output_names"] == ["prod", "mixed"]
    assert S["evaluations"] == 41 and S["design"] == NOMINAL
    means = list(NOMINAL.values())
    sds = [0.1 * m for m in means]
    for j, name in enumerate(("prod", "mixed")):
        np.testing.assert_allclose(S["ST"][:, j], _analytic_ST(POWERS[name], means, sds),
                                   rtol=1e-9)
    # all CoVs equal and linear: ST equal for "prod"
    np.testing.assert_allclose(S["ST"][:, 0], S["ST"][0, 0], rtol=1e-12)
    assert S["problem"]["dists"] == ["norm"] * 4
    assert S["problem"]["bounds"][2] == [1.8, pytest.approx(0.18)]


def test_outer_nodes_may_leave_the_optimisation_bounds():
    problem = FakeProblem()
    S = run_gsa(problem, {**NOMINAL, "k1": 10400.0}, ["prod"])
    X = mdr.sample(S["problem"], 10, cut_point=list(S["design"].values()))
    assert X[:, 0].min() < problem.xl[0]  # 10400 (1 - 0.486) < 10312: intended
    assert len(problem.calls) == 1


def test_sobol_gsa_one_batch_within_confidence():
    problem = FakeProblem()
    S = run_gsa(problem, "nominal", ["mixed"], method="sobol", sobol_N=2**12, seed=0)
    assert problem.calls == [(2**12 * 6, ["mixed"])]
    means = list(NOMINAL.values())
    exact = _analytic_ST(POWERS["mixed"], means, [0.1 * m for m in means])
    assert np.all(np.abs(S["ST"][:, 0] - exact) <= S["ST_conf"][:, 0])
    again = run_gsa(FakeProblem(), "nominal", ["mixed"], method="sobol", sobol_N=2**12, seed=0)
    np.testing.assert_array_equal(again["ST_conf"], S["ST_conf"])


def test_compare_on_problem_one_batch():
    problem = FakeProblem()
    table = compare_on_problem(problem, "nominal", ["prod", "mixed"], N_mdr=10, N_sobol=2**10,
                               seed=0)
    assert problem.calls == [(41 + 2**10 * 6, ["prod", "mixed"])]
    assert len(table.rows) == 8
    assert {r["mdr_evaluations"] for r in table.rows} == {41}
    assert {r["sobol_evaluations"] for r in table.rows} == {2**10 * 6}


def test_uniform_inputs_on_the_optimisation_bounds():
    problem = FakeProblem()
    salib = salib_problem_about(problem, "no_damping", dist="unif")
    assert salib["dists"] == ["unif"] * 4
    assert salib["bounds"] == [[10312.0, 26242.0], [0.0, 100.0], [0.2, 3.6], [0.1, 2.0]]
    # c1 = 0 is a fine cut point for a uniform input... but F(c) = 0 for a product
    with pytest.raises(mdr.MDRUndefinedError, match="F_c"):
        run_gsa(problem, "no_damping", ["prod"], dist="unif")
    S = run_gsa(problem, "no_damping", ["prod"], dist="unif", cut_point="mean")
    V = [(hi - lo) ** 2 / 12 / ((hi + lo) / 2) ** 2 for lo, hi in salib["bounds"]]
    np.testing.assert_allclose(S["ST"][:, 0], product_indices(V)[1], rtol=1e-9)


def test_zero_mean_needs_an_absolute_sd_or_a_uniform_input():
    problem = FakeProblem()
    with pytest.raises(InputError, match=r"c1.*absolute sd.*unif"):
        run_gsa(problem, "no_damping", ["prod"])
    assert problem.calls == []
    salib = salib_problem_about(problem, "no_damping", sd={"c1": 5.0}, dist="truncnorm")
    assert salib["bounds"][1] == [0.0, math.inf, 0.0, 5.0]


def test_non_physical_nodes_are_an_error_naming_the_input():
    problem = FakeProblem()
    # Jp: 1.8 - 4.86 x 0.5 < 0
    with pytest.raises(InputError, match="Jp"):
        run_gsa(problem, "nominal", ["prod"], sd={"Jp": 0.5})
    with pytest.raises(InputError, match="k1"):
        run_gsa(problem, "nominal", ["prod"], cov=0.25)  # every input: k1 is named first
    assert problem.calls == []
    # truncated at the physical limit (0) instead: fine, one batch
    S = run_gsa(problem, "nominal", ["prod"], sd={"Jp": 0.5}, dist="truncnorm")
    assert len(problem.calls) == 1 and problem.calls[0][0] == 41
    assert S["problem"]["bounds"][2] == [0.0, math.inf, 1.8, 0.5]
    assert S["ST"][2, 0] > S["ST"][0, 0]


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(design="tuned"), "design"),
    (dict(design={"k1": 1.0}), "design"),
    (dict(design={**NOMINAL, "J0": 1.0}), "J0"),
    (dict(design=[1.0, 2.0]), "design"),
    (dict(method="fast"), "method"),
    (dict(dist="beta"), "dist"),
    (dict(cov=0.0), "cov"),
    (dict(cov=-0.1), "cov"),
    (dict(sd={"J0": 1.0}), "sd"),
    (dict(sd={"Jp": 1.0}, dist="unif"), "sd"),
    (dict(N=1), "N"),
    (dict(measures="prod"), "measures"),
    (dict(cut_point="median"), "cut_point"),
    (dict(method="sobol", sobol_N=1000), "power of 2"),
])
def test_bad_gsa_input(kwargs, match):
    args = {"design": "nominal", "measures": ["prod"], **kwargs}
    problem = FakeProblem()
    with pytest.raises(InputError, match=match):
        run_gsa(problem, args.pop("design"), args.pop("measures"), **args)
    assert problem.calls == []
