"""MDR convergence study in the number of Gauss nodes."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
from sensitivity_oracles import g_function, g_function_V, product_indices

from tvaopt.errors import InputError
from tvaopt.sensitivity import mdr
from tvaopt.sensitivity.convergence import DEFAULT_NS, convergence_study

A = np.array([0.5, 1.0, 4.5, 9.0])
PROBLEM = {"num_vars": 4, "names": ["x1", "x2", "x3", "x4"], "bounds": [[0.0, 1.0]] * 4}


def _g(X):
    return np.column_stack([g_function(X, A), 1.0 + X[:, 0]])


def test_study_on_g_function():
    calls = []

    def func(X):
        calls.append(len(X))
        return _g(X)

    study = convergence_study(PROBLEM, func, output_names=["G", "lin"])
    assert study.Ns == DEFAULT_NS
    assert calls == [sum(4 * N + 1 for N in DEFAULT_NS)]  # one batch
    assert study.evaluations == tuple(4 * N + 1 for N in DEFAULT_NS)
    assert study.ST.shape == study.S1.shape == (len(DEFAULT_NS), 4, 2)
    # each N is an ordinary MDR analysis
    X = mdr.sample(PROBLEM, 10)
    S = mdr.analyze(PROBLEM, X, _g(X))
    np.testing.assert_array_equal(study.ST[DEFAULT_NS.index(10)], S["ST"])
    # the change to N = 16 shrinks (even N, where the kink at 0.5 is between nodes)
    change = dict(zip(study.Ns, study.max_change, strict=True))
    assert change[16] == 0.0
    assert change[4] > change[8] > change[12]
    # and the N = 16 indices are within the measured 1e-3 of the analytic ones
    exact = product_indices(g_function_V(A))[1]
    assert np.max(np.abs(study.ST[-1, :, 0] - exact)) < 1e-3
    # lin depends on x1 only: ST = [1, 0, 0, 0] for every N
    np.testing.assert_allclose(study.ST[:, :, 1], np.tile([1.0, 0, 0, 0], (len(DEFAULT_NS), 1)))


def test_rows_csv_and_format():
    study = convergence_study(PROBLEM, _g, Ns=[8, 4])
    assert study.Ns == (4, 8)
    rows = study.rows()
    assert len(rows) == 2 * 2 * 4
    assert rows[0] == {"N": 4, "evaluations": 17, "output": "Y0", "input": "x1",
                       "S1": study.S1[0, 0, 0], "ST": study.ST[0, 0, 0],
                       "change": abs(study.ST[0, 0, 0] - study.ST[1, 0, 0])}
    parsed = list(csv.DictReader(io.StringIO(study.to_csv())))
    assert float(parsed[3]["ST"]) == rows[3]["ST"]
    text = study.format()
    assert "Y0:x1" in text and "max change" in text


@pytest.mark.parametrize(("Ns", "match"), [
    ([], "Ns"), ([4, 4], "distinct"), ([1, 4], "Ns"), ("10", "Ns"), ([4, 2.5], "Ns"),
])
def test_bad_Ns(Ns, match):
    with pytest.raises(InputError, match=match):
        convergence_study(PROBLEM, _g, Ns=Ns)
