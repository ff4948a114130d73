"""SALib Sobol' wrapper: accuracy, seeds, non-uniform inputs, comparison with MDR."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest
import scipy.stats as st
from sensitivity_oracles import product_indices

from tvaopt.errors import InputError
from tvaopt.sensitivity import mdr, sobol


def _prod(X: np.ndarray) -> np.ndarray:
    return np.prod(X, axis=1)


def _exact(problem):
    V = np.array([(sd / mu) ** 2 for mu, sd in problem["bounds"]])  # g_i = x_i, normal
    return product_indices(V)[:2]


def test_product_function_within_confidence(normal_problem):
    """N = 2^12 (20480 runs). Measured with seeds 0-5: |error| <= 0.07 x the 95% half-width
    (the bootstrap assumes i.i.d. points; scrambled Sobol' points do better)."""
    S = sobol.run(normal_problem, _prod, 2**12, seed=0)
    S1, ST = _exact(normal_problem)
    assert np.all(np.abs(S["S1"] - S1) <= S["S1_conf"])
    assert np.all(np.abs(S["ST"] - ST) <= S["ST_conf"])
    assert np.all(np.abs(S["ST"] - ST) < 5e-3)
    assert np.all(S["S1_conf"] > 0) and np.all(S["ST_conf"] < 0.05)
    assert S["evaluations"] == 2**12 * (3 + 2)
    assert S["names"] == ["x1", "x2", "x3"]


def test_seed_zero_is_a_seed(normal_problem):
    a = sobol.sample(normal_problem, 64, seed=0)
    np.random.default_rng().random(10)  # unrelated randomness in between changes nothing
    b = sobol.sample(normal_problem, 64, seed=0)
    c = sobol.sample(normal_problem, 64, seed=1)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    r0 = sobol.run(normal_problem, _prod, 256, seed=0)
    np.random.random(5)  # noqa: NPY002 - the global generator SALib falls back to on falsy seeds
    r0b = sobol.run(normal_problem, _prod, 256, seed=0)
    r1 = sobol.run(normal_problem, _prod, 256, seed=1)
    for key in ("S1", "S1_conf", "ST", "ST_conf"):
        np.testing.assert_array_equal(r0[key], r0b[key])
        assert not np.array_equal(r0[key], r1[key])
    assert r0["seeds"] == r0b["seeds"] and min(r0["seeds"]) >= 1


def test_sample_and_analyze_separately_reproduce_run(normal_problem):
    X = sobol.sample(normal_problem, 128, seed=7)
    S = sobol.analyze(normal_problem, _prod(X), seed=7)
    R = sobol.run(normal_problem, _prod, 128, seed=7)
    for key in ("S1", "S1_conf", "ST", "ST_conf"):
        np.testing.assert_array_equal(S[key], R[key])


def test_generator_seed(normal_problem):
    a = sobol.run(normal_problem, _prod, 128, seed=np.random.default_rng(3))
    b = sobol.run(normal_problem, _prod, 128, seed=np.random.default_rng(3))
    np.testing.assert_array_equal(a["ST_conf"], b["ST_conf"])


def test_problem_dict_not_mutated(normal_problem):
    before = {k: list(v) if isinstance(v, list) else v for k, v in normal_problem.items()}
    sobol.run(normal_problem, _prod, 64, seed=0)
    assert normal_problem == before  # SALib's sampler adds "sample_scaled" to its own copy


def test_non_uniform_inputs_through_salib_dists():
    problem = {"num_vars": 3, "names": ["n", "t", "u"],
               "bounds": [[2.0, 0.5], [0.0, math.inf, 1.0, 2.0], [-1.0, 3.0]],
               "dists": ["norm", "truncnorm", "unif"]}
    X = sobol.sample(problem, 2**12, seed=0)
    A = X[:: 3 + 2]  # the "A" matrix rows: an (R)QMC sample of the inputs
    assert A.shape == (2**12, 3)
    assert st.kstest(A[:, 0], st.norm(2.0, 0.5).cdf).pvalue > 0.05
    trunc = st.truncnorm(-0.5, math.inf, loc=1.0, scale=2.0)
    assert A[:, 1].min() > 0.0
    assert st.kstest(A[:, 1], trunc.cdf).pvalue > 0.05
    assert np.mean(A[:, 1]) == pytest.approx(trunc.mean(), rel=5e-3)
    assert A[:, 2].min() > -1.0 and A[:, 2].max() < 3.0


def test_multiple_outputs_and_constant_column(normal_problem):
    def func(X):
        return np.column_stack([_prod(X), np.full(len(X), 4.0), X[:, 1]])

    S = sobol.run(normal_problem, func, 512, seed=0, output_names=["F", "C", "x2"])
    assert S["S1"].shape == (3, 3)
    assert S["constant"].tolist() == [False, True, False]
    assert np.all(S["ST"][:, 1] == 0.0) and np.all(S["ST_conf"][:, 1] == 0.0)
    assert S["ST"][0, 2] == S["ST"][2, 2] == 0.0  # the estimator is exact for absent inputs
    assert S["ST"][1, 2] == pytest.approx(1.0, abs=2e-3)
    assert len(S.to_df()) == 3


def test_compare_table(normal_problem):
    calls = []

    def func(X):
        calls.append(len(X))
        return np.column_stack([_prod(X), X[:, 0] * X[:, 2] ** 2])

    N_mdr, N_sobol = 6, 2**10
    table = sobol.compare(normal_problem, func, N_mdr, N_sobol, seed=0,
                          output_names=["F1", "F2"])
    m = 3
    assert calls == [m * N_mdr + 1 + N_sobol * (m + 2)]  # one batch for both methods
    assert [(r["output"], r["input"]) for r in table.rows] == [
        (o, i) for o in ("F1", "F2") for i in ("x1", "x2", "x3")]
    assert {r["mdr_evaluations"] for r in table.rows} == {m * N_mdr + 1}
    assert {r["sobol_evaluations"] for r in table.rows} == {N_sobol * (m + 2)}
    # the MDR columns are mdr.analyze's, the Sobol' ones sobol.run's with the same seed
    X = mdr.sample(normal_problem, N_mdr)
    M = mdr.analyze(normal_problem, X, func(X))
    R = sobol.run(normal_problem, func, N_sobol, seed=0)
    for r in table.rows:
        i, j = ("x1", "x2", "x3").index(r["input"]), ("F1", "F2").index(r["output"])
        assert r["mdr_S1"] == M["S1"][i, j] and r["mdr_ST"] == M["ST"][i, j]
        assert r["sobol_ST"] == R["ST"][i, j] and r["sobol_S1_conf"] == R["S1_conf"][i, j]
    # MDR is exact on the product F1; Sobol' agrees within its interval
    _, ST = _exact(normal_problem)
    for r in table.rows[:3]:
        i = ("x1", "x2", "x3").index(r["input"])
        assert r["mdr_ST"] == pytest.approx(ST[i], rel=1e-10)
        assert abs(r["sobol_ST"] - ST[i]) <= r["sobol_ST_conf"]
    parsed = list(csv.DictReader(io.StringIO(table.to_csv())))
    assert len(parsed) == 6 and tuple(parsed[0]) == sobol.Comparison.COLUMNS
    assert float(parsed[4]["mdr_ST"]) == table.rows[4]["mdr_ST"]
    text = table.format()
    assert "x3" in text and f"MDR {m * N_mdr + 1}, Sobol {N_sobol * (m + 2)}" in text


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(N=1000), "power of 2"),
    (dict(N=1), "power of 2"),
    (dict(N=64.0), "power of 2"),
    (dict(N=64, seed=-1), "seed"),
    (dict(N=64, seed=1.5), "seed"),
    (dict(N=64, seed=True), "seed"),
    (dict(N=64, conf_level=1.0), "conf_level"),
    (dict(N=64, num_resamples=1), "num_resamples"),
])
def test_bad_sobol_options(normal_problem, kwargs, match):
    with pytest.raises(InputError, match=match):
        sobol.run(normal_problem, _prod, **kwargs)


def test_bad_sobol_outputs(normal_problem):
    with pytest.raises(InputError, match=r"Y\.shape"):
        sobol.analyze(normal_problem, np.ones(64 * 5 + 1), seed=0)
    with pytest.raises(InputError, match="N = rows"):
        sobol.analyze(normal_problem, np.ones(3 * 5), seed=0)
    with pytest.raises(InputError, match="output of func"):
        sobol.run(normal_problem, lambda X: X[:-1, 0], 64, seed=0)
    with pytest.raises(InputError, match=r"Y\[3, 0\]"):
        sobol.run(normal_problem, lambda X: np.where(np.arange(len(X)) == 3, np.inf, 1.0),
                  64, seed=0)
    with pytest.raises(InputError, match="gamma"):
        sobol.sample({**normal_problem, "dists": ["norm", "norm", "gamma"]}, 64, seed=0)
