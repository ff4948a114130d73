"""MDR GSA of the other real problems (paper Figs. 10-11, 15, 17), physical limits, chunking."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from helpers import count_measure_rows
from tvaopt.errors import InputError
from tvaopt.problems import load_problem
from tvaopt.sensitivity import (
    DMF_FUNCTIONALS,
    RANGE_FUNCTIONALS,
    TMD_FUNCTIONALS,
    BatchedProblem,
    positive_inputs,
    run_gsa,
)

TMD_NAMES = ["k1", "c1", "Jp", "Js", "k0", "J0", "c0"]
TABLE3_INITIAL = dict(zip(TMD_NAMES, [10501.0, 51.0, 3.6, 0.1, 8000.0, 0.1, 0.02], strict=True))
TABLE5_NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}
TABLE6_INITIAL = dict(zip(TMD_NAMES, [12732.0, 30.0, 1.8, 0.9, 7785.0, 0.31, 0.05],
                          strict=True))




def test_functional_sets_are_the_papers():
    assert TMD_FUNCTIONALS == ("std_Tg", "std_Tf", "std_twist", "std_Tf0",
                               "ptp_Tg", "ptp_Tf", "ptp_twist", "ptp_Tf0")  # Eqs. 35-36
    assert RANGE_FUNCTIONALS == ("std_Tg", "std_Tf")  # Eq. 44
    assert set(DMF_FUNCTIONALS) < set(TMD_FUNCTIONALS)


@pytest.mark.parametrize("speed", [800, 1200])
def test_dmf_tmd_eight_functionals(speed, monkeypatch):
    problem = load_problem("dmf_tmd", speed=speed)
    rows = count_measure_rows(problem, monkeypatch)
    S = run_gsa(problem, "nominal", TMD_FUNCTIONALS)
    assert rows == [7 * 10 + 1] and S["evaluations"] == 71
    assert S["design"] == TABLE3_INITIAL
    assert S["ST"].shape == (7, 8) and np.all((S["ST"] >= 0) & (S["ST"] <= 1))
    # each functional depends on something (no output is flat)
    assert not np.any(S["constant"]) and np.all(S["ST"].max(axis=0) > 0.1)
    # the TMD's own torque Tf0 (Eq. 38; F4, F8) is governed by the TMD tuning k0, J0
    for j in (3, 7):
        assert TMD_NAMES[int(np.argmax(S["ST"][:, j]))] in ("k0", "J0")


@pytest.mark.parametrize(("name", "nominal"), [("dmf_range", TABLE5_NOMINAL),
                                               ("dmf_tmd_range", TABLE6_INITIAL)])
def test_range_problems_two_functionals(name, nominal, monkeypatch):
    problem = load_problem(name)
    x0 = np.array([list(nominal.values())])
    per_speed = problem.measure_by_speed(x0, list(RANGE_FUNCTIONALS))
    rows = count_measure_rows(problem, monkeypatch)
    S = run_gsa(problem, "nominal", RANGE_FUNCTIONALS)
    m = len(nominal)
    assert rows == [m * 10 + 1] and S["evaluations"] == m * 10 + 1
    assert S["design"] == nominal
    # the analysed outputs are the speed integrals of Eq. 44 (cut point = nominal design)
    for j, meas in enumerate(RANGE_FUNCTIONALS):
        assert S["F_c"][j] == pytest.approx(trapezoid(per_speed[meas][0], problem.speeds),
                                            rel=1e-12)
    assert S["ST"].shape == (m, 2) and np.all((S["ST"] >= 0) & (S["ST"] <= 1))
    # Section 6: the integrals are most sensitive to k1 and Jp (Figs. 15, 17)
    for j in range(2):
        top2 = {S["names"][i] for i in np.argsort(S["ST"][:, j])[-2:]}
        assert top2 == {"k1", "Jp"}


def test_inertias_must_stay_positive(monkeypatch):
    problem = load_problem("dmf", speed=800)
    assert positive_inputs(problem).tolist() == [False, False, True, True]
    rows = count_measure_rows(problem, monkeypatch)
    # a loosened lower limit does not make a non-positive inertia physical
    with pytest.raises(InputError, match=r"Js sample point.*> 0 \('Js' is an inertia\)"):
        run_gsa(problem, "nominal", ["std_Tg"], sd={"Js": 0.5}, lower_limits={"Js": -1.0})
    assert rows == []
    # truncated at the physical limit the same spread is fine: nodes > 0
    S = run_gsa(problem, "nominal", ["std_Tg"], sd={"Js": 0.5}, dist="truncnorm")
    assert rows == [41] and S["problem"]["bounds"][3] == [0.0, math.inf, 0.9, 0.5]


def test_zero_damping_design_needs_an_absolute_sd(monkeypatch):
    problem = load_problem("dmf", speed=1200)
    undamped = {**problem.named_designs["nominal"], "c1": 0.0}
    rows = count_measure_rows(problem, monkeypatch)
    with pytest.raises(InputError, match=r"sd\['c1'\].*absolute sd"):
        run_gsa(problem, undamped, ["std_Tg"])
    assert rows == []
    S = run_gsa(problem, undamped, ["std_Tg", "std_twist"], sd={"c1": 3.0}, dist="truncnorm")
    assert rows == [41] and S["design"]["c1"] == 0.0
    assert S["ST"][1, 1] > 0.01  # damping still matters for the DMF twist


def test_batched_problem_matches_one_batch():
    problem = load_problem("dmf", speed=1400)
    chunks: list[int] = []

    def recording_map(func, parts):
        for X in parts:
            chunks.append(len(X))
            yield func(X)

    batched = BatchedProblem(problem, batch_size=16, mapper=recording_map)
    assert batched.var_names == problem.var_names and batched.model is problem.model
    S1 = run_gsa(problem, "nominal", ["std_Tf", "ptp_Tf"])
    S2 = run_gsa(batched, "nominal", ["std_Tf", "ptp_Tf"])
    assert chunks == [16, 16, 9] and batched.calls == 3
    np.testing.assert_array_equal(S1["ST"], S2["ST"])
    with pytest.raises(InputError, match="batch_size"):
        BatchedProblem(problem, batch_size=0)
