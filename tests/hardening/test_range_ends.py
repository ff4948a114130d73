"""Input checks pinned at the ends of their documented ranges.

Each check that compares a value with a boundary is exercised at the boundary itself and at the
nearest representable value on the other side (``np.nextafter``; ``TINY`` is the smallest
positive float), so that a one-character change of the check (``<=`` to ``<``, ``>`` to ``>=``,
a limit off by one) turns one of these cases around. Ranges already pinned on both sides by
other test files are not repeated here.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import tvaopt
from helpers import NOMINAL
from tvaopt import InputError
from tvaopt.model.excitation import EngineOrder, LoadDrive, check_speeds
from tvaopt.model.network import check_value
from tvaopt.model.schema import from_dict
from tvaopt.problems.robust import check_statistic, parse_robust
from tvaopt.problems.spec import parse_speeds
from tvaopt.scenario import Scenario
from tvaopt.sensitivity import mdr
from tvaopt.sensitivity.distributions import Normal
from tvaopt.sensitivity.gsa import run_gsa, salib_problem_about
from tvaopt.sensitivity.problem import parse_problem

TINY = math.ulp(0.0)  # 5e-324, the smallest positive float


def up(x: float) -> float:
    """The next float above ``x``."""
    return float(np.nextafter(x, math.inf))


def down(x: float) -> float:
    """The next float below ``x``."""
    return float(np.nextafter(x, -math.inf))


def raises_on(field: str, allowed: str | None = None):
    """``pytest.raises(InputError)`` whose message names ``field`` (and ``allowed``)."""
    pattern = re.escape(f"{field} = ")
    if allowed is not None:
        pattern += ".*allowed: .*" + re.escape(allowed)
    return pytest.raises(InputError, match=pattern)


# ---- model: check_value and the kinds of parameter checks ------------------------------------
# (check, value, accepted, text of the allowed range)
CHECK_VALUE_ENDS = [
    ("positive", 0.0, False, "a value > 0"),
    ("positive", -0.0, False, "a value > 0"),
    ("positive", TINY, True, ""),
    ("nonnegative", 0.0, True, ""),
    ("nonnegative", -0.0, True, ""),
    ("nonnegative", -TINY, False, "a value >= 0"),
    ("order", 0.0, False, "a tuning order in (0, 20]"),
    ("order", TINY, True, ""),
    ("order", 20.0, True, ""),
    ("order", up(20.0), False, "a tuning order in (0, 20]"),
    ("count", 0.0, False, "an integer >= 1"),
    ("count", 0, False, "an integer >= 1"),
    ("count", down(1.0), False, "an integer >= 1"),
    ("count", 1, True, ""),
    ("count", 1.0, True, ""),
    ("count", up(1.0), False, "an integer >= 1"),
    ("count", 2, True, ""),
]


@pytest.mark.parametrize(("check", "value", "ok", "allowed"), CHECK_VALUE_ENDS)
def test_check_value_at_the_ends_of_each_kind(check, value, ok, allowed):
    if ok:
        arr = check_value(value, check, "par", "here")
        assert arr == value
        return
    with raises_on("here: par", allowed):
        check_value(value, check, "par", "here")


def test_check_value_reports_the_first_value_outside_a_batch():
    with raises_on("par", "a tuning order in (0, 20]") as exc:
        check_value(np.array([20.0, up(20.0), 3.0]), "order", "par", "here")
    assert exc.value.value == up(20.0)


def _host(pend: dict) -> dict:
    return {"name": "host", "engine": "h", "inertias": [{"name": "h", "J": 1.0}],
            "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 1e4, "c": 1.0}],
            "pendulums": [pend]}


# (key, value, accepted, keys dropped from the base pendulum)
PENDULUM_ENDS = [
    ("mass", 0.0, False, ()), ("mass", TINY, True, ()),
    ("inertia", 0.0, False, ("mass",)), ("inertia", TINY, True, ("mass",)),
    ("r", TINY, True, ()),  # r = 0 is rejected in tests/test_cpva.py
    ("R", TINY, True, ("order",)),  # R = 0 likewise
    ("c", 0.0, True, ()), ("c", -TINY, False, ()),
    ("count", 0, False, ()), ("count", 1, True, ()), ("count", down(1.0), False, ()),
    ("order", TINY, True, ()), ("order", up(20.0), False, ()),
]


@pytest.mark.parametrize(("key", "value", "ok", "drop"), PENDULUM_ENDS)
def test_pendulum_parameters_at_their_range_ends(key, value, ok, drop):
    pend = {"name": "p", "on": "h", "mass": 0.5, "order": 3.0, "r": 0.02, "c": 0.0, "count": 4}
    for k in drop:
        del pend[k]
    pend[key] = value
    if ok:
        model = from_dict(_host(pend))
        assert model.defaults[f"p.{key}"] == value
        return
    with raises_on(f"model.pendulums.p.{key}"):
        from_dict(_host(pend))


# The admissible values of every coupling-kind parameter and of the linear part, as documented
# (units and roles in tvaopt.model.kinds; ratio "> 0" in tvaopt.model.couplings).
KIND_CHECKS = [
    ("linear", "k", "nonnegative"), ("linear", "c", "nonnegative"),
    ("linear", "ratio", "positive"),
    ("two_stage", "k2", "nonnegative"), ("two_stage", "theta1", "positive"),
    ("friction", "friction", "nonnegative"), ("friction", "mu_r", "nonnegative"),
    ("friction", "slip", "positive"), ("friction", "clearance", "nonnegative"),
    ("stop", "stop_angle", "positive"), ("stop", "stop_stiffness", "nonnegative"),
]
REQUIRED = {"two_stage": {"k2": 2e4, "theta1": 0.05}, "friction": {"friction": 10.0},
            "stop": {"stop_angle": 0.1}, "linear": {}}


def _two_inertias(coupling: dict) -> dict:
    return {"name": "net", "engine": "e",
            "inertias": [{"name": "e", "J": 1.0}, {"name": "f", "J": 0.5}],
            "couplings": [{"name": "Tf", "between": ["e", "f"], "k": 1e4, "c": 1.0,
                           **coupling},
                          {"name": "Tg", "between": ["f", "drive"], "k": 1e5, "c": 0.1}]}


def _ends(check: str) -> list[tuple[float, bool]]:
    """(value, accepted) at the end of a check's range and just beyond it."""
    return [(0.0, False), (TINY, True)] if check == "positive" else [(0.0, True), (-TINY, False)]


@pytest.mark.parametrize(("kind", "role", "check"), KIND_CHECKS)
def test_coupling_parameters_at_their_range_ends(kind, role, check):
    for value, ok in _ends(check):
        coupling = {**({"kind": kind} if kind != "linear" else {}), **REQUIRED[kind],
                    role: value}
        if ok:
            model = from_dict(_two_inertias(coupling))
            assert model.defaults[f"Tf.{role}"] == value
            assert model.checks[f"Tf.{role}"] == check
        else:
            with raises_on(f"model.couplings.Tf.{role}", "a value " + (
                    "> 0" if check == "positive" else ">= 0")):
                from_dict(_two_inertias(coupling))


@pytest.mark.parametrize(("value", "ok"), _ends("positive"))
def test_inertia_and_road_load_must_be_positive_at_zero(value, ok):
    chain = {"name": "road", "engine": "e",
             "inertias": [{"name": "e", "J": value}, {"name": "v", "J": 1.0}],
             "couplings": [{"name": "Tf", "between": ["e", "v"], "k": 1e4, "c": 1.0}],
             "road_load": {"on": "v", "c": value}}
    if ok:
        model = from_dict(chain)
        assert model.defaults["e.J"] == value and model.defaults["road_load.c"] == value
        return
    with raises_on("model.inertias.e.J"):
        from_dict(chain)
    chain["inertias"][0]["J"] = 1.0
    with raises_on("model.road_load.c", "a value > 0"):
        from_dict(chain)


def test_a_shared_parameter_takes_the_strictest_of_its_checks():
    """A name used by a positive and a nonnegative slot must be > 0, in whichever order the
    slots come: an inertia before a damping, a damping before a pendulum length, a stiffness
    beside a positive element parameter, a gear ratio beside a nonnegative one."""
    net = {"name": "shared", "engine": "e",
           "inertias": [{"name": "e", "J": "x"}, {"name": "f", "J": 0.5}],
           "couplings": [{"name": "Tf", "between": ["e", "f"], "k": "z", "c": "x",
                          "kind": ["two_stage", "friction"], "k2": 2e4, "theta1": "z",
                          "friction": 1.0, "clearance": "w", "ratio": "w"},
                         {"name": "Tg", "between": ["f", "drive"], "k": 1e5, "c": "y"}],
           "pendulums": [{"name": "p", "on": "f", "mass": 0.1, "order": 2.0, "r": "y"}]}
    model = from_dict(net)
    assert {k: model.checks[k] for k in "xyzw"} == dict.fromkeys("xyzw", "positive")
    values = {"x": 1.0, "y": 0.01, "z": 1e4, "w": 1.0}
    for name in "xyzw":
        with raises_on(f"model shared: {name}", "a value > 0"):
            model.resolve({**values, name: 0.0})
        assert model.resolve({**values, name: 1e-300})[name][0] == 1e-300


def _loop(ratio2: float) -> dict:
    return {"name": "loop", "engine": "a",
            "inertias": [{"name": "a", "J": 1.0}, {"name": "b", "J": 1.0}],
            "couplings": [{"name": "T1", "between": ["a", "b"], "k": 1e4, "c": 1.0,
                           "ratio": 2.0},
                          {"name": "T2", "between": ["a", "b"], "k": 1e4, "c": 1.0,
                           "ratio": ratio2},
                          {"name": "Tg", "between": ["b", "drive"], "k": 1e5, "c": 1.0}]}


def test_gear_ratios_around_a_loop_agree_to_the_documented_tolerance():
    """RATIO_RTOL = 1e-9: ratios 0.5e-9 apart (relative) close the loop, 2e-9 apart do not."""
    from tvaopt.model.topology import RATIO_RTOL
    assert RATIO_RTOL == 1e-9
    from_dict(_loop(2.0 * (1 + 0.5e-9))).resolve({})
    with raises_on("couplings.T2.ratio", "agree"):
        from_dict(_loop(2.0 * (1 + 2e-9))).resolve({})


@pytest.mark.parametrize(("length", "ok"), [(1, True), (100, True), (101, False)])
def test_names_in_a_network_table_are_at_most_100_characters(length, ok):
    name = "e" * length
    net = {"name": "n", "engine": name, "inertias": [{"name": name, "J": 1.0}],
           "couplings": [{"name": "Tg", "between": [name, "drive"], "k": 1e4, "c": 1.0}]}
    if ok:
        assert from_dict(net).inertia_names == [name]
        return
    with raises_on("model.inertias[0].name", "at most 100 characters"):
        from_dict(net)


def test_parameter_values_are_scalars_or_one_dimensional():
    model = tvaopt.dmf()
    assert model.resolve({**NOMINAL, "k1": np.array([1e4])})["k1"].shape == (1,)
    with raises_on("k1", "a scalar or a 1-D array"):
        model.resolve({**NOMINAL, "k1": np.array([[1e4]])})


# ---- excitation and scenario ---------------------------------------------------------------
def test_engine_speeds_order_and_drive_frequency_are_positive_at_zero():
    assert check_speeds(TINY).tolist() == [TINY]
    with raises_on("speed", "a value > 0"):
        check_speeds([800.0, 0.0])
    assert EngineOrder(order=TINY).order == TINY
    assert LoadDrive(frequency_ratio=TINY).frequency_ratio == TINY
    with raises_on("drive.frequency_ratio", "a value > 0"):
        LoadDrive(frequency_ratio=0.0)


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"t_start": 0.6, "t_end": 0.6}, "t_start"),  # the window's open end
    ({"t_start": -TINY}, "t_start"),
    ({"t_end": -0.0}, "t_end"),
    ({"sample_rate": -0.0}, "sample_rate"),
])
def test_scenario_window_rejected_at_its_ends(kwargs, field):
    with raises_on(field):
        Scenario(**kwargs)


@pytest.mark.parametrize("kwargs", [
    {"t_start": down(0.6), "t_end": 0.6},
    {"t_start": 0.0}, {"t_start": -0.0},
    {"t_end": TINY},
    {"sample_rate": TINY},
])
def test_scenario_window_accepted_at_its_ends(kwargs):
    sc = Scenario(**kwargs)
    assert sc.duration > 0
    for k, v in kwargs.items():
        assert getattr(sc, k) == v


def test_a_window_of_exactly_the_sample_limit_is_taken():
    """At most MAX_WINDOW_SAMPLES = 1,000,000 samples, t_end x sample_rate + 1."""
    p = tvaopt.load_problem("dmf", speed=800, t_end=999_999.0, scenario={"sample_rate": 1.0})
    assert p.spec.scenario.t_end == 999_999.0
    with raises_on("t_end", "a window of at most 1,000,000 samples"):
        tvaopt.load_problem("dmf", speed=800, t_end=1_000_000.0,
                            scenario={"sample_rate": 1.0})


# ---- problem specs -------------------------------------------------------------------------
def test_speed_grid_needs_stop_above_start_and_a_positive_step():
    with raises_on("speeds", "start < stop and step > 0"):
        parse_speeds({"start": 800.0, "stop": 800.0, "step": 50.0}, "t")
    with raises_on("speeds", "start < stop and step > 0"):
        parse_speeds({"start": 800.0, "stop": 900.0, "step": 0.0}, "t")
    # just inside: these pass that check and are refused later, for another reason
    with raises_on("speeds", "at least 2"):
        parse_speeds({"start": 800.0, "stop": up(800.0), "step": 50.0}, "t")
    with raises_on("speeds", "a grid of at most 10,000 speeds"):
        parse_speeds({"start": 800.0, "stop": 900.0, "step": TINY}, "t")
    assert parse_speeds({"start": 800.0, "stop": 850.0, "step": 50.0}, "t") == (800.0, 850.0)


@pytest.mark.parametrize(("name", "bounds", "field", "allowed"), [
    ("dmf", {"c1": (-TINY, 100.0)}, "lower bound of c1", "a lower bound >= 0"),
    ("dmf_cpva", {"n_p": (0.0, 3.3)}, "lower bound of n_p", "a lower bound > 0"),
    ("dmf_cpva", {"n_p": (2.9, up(20.0))}, "upper bound of n_p", "a tuning order <= 20"),
    ("dmf", {"k1": (1e4, 1e4)}, "bounds of k1", "lower < upper"),
])
def test_variable_bounds_rejected_at_their_ends(name, bounds, field, allowed):
    with raises_on(field, allowed):
        tvaopt.load_problem(name, speed=800, bounds=bounds)


@pytest.mark.parametrize(("name", "bounds"), [
    ("dmf", {"Js": (TINY, 2.0)}),
    ("dmf", {"c1": (0.0, 100.0)}),
    ("dmf_cpva", {"n_p": (TINY, 3.3)}),
    ("dmf_cpva", {"n_p": (2.9, 20.0)}),
    ("dmf", {"k1": (1e4, up(1e4))}),
])
def test_variable_bounds_accepted_at_their_ends(name, bounds):
    p = tvaopt.load_problem(name, speed=800, bounds=bounds)
    (var, (lo, hi)), = bounds.items()
    i = p.var_names.index(var)
    assert (p.xl[i], p.xu[i]) == (lo, hi)


@pytest.mark.parametrize(("limits", "ok"), [
    ({"min": 4.0, "max": 4.0}, True),
    ({"max": 4.0}, True),
    ({"min": 1.0}, True),
    ({"min": up(4.0), "max": 4.0}, False),
])
def test_constraint_limits_may_meet(limits, ok):
    c = {"name": "J", "sum": ["Jp", "Js"], **limits}
    if ok:
        p = tvaopt.load_problem("dmf", speed=800, constraints=[c])
        assert p.spec.constraints[-1].n_rows == len(limits)
        return
    with raises_on("constraints.J", "min <= max"):
        tvaopt.load_problem("dmf", speed=800, constraints=[c])


# ---- robust tables -------------------------------------------------------------------------
@pytest.mark.parametrize(("stat", "ok"), [
    ("q0", False), ("q0.0", False), ("q0.5", True), ("q99.99", True), ("q100", False),
    ("q100.0", False),
])
def test_percentile_statistics_are_in_the_open_range(stat, ok):
    if ok:
        assert check_statistic(stat, "t") == stat
        return
    with raises_on("robust.objectives", "q<p> with 0 < p < 100"):
        check_statistic(stat, "t")


def _robust(scatter: dict, **table) -> object:
    return parse_robust({"scatter": scatter, **table}, tvaopt.dmf(), 2, "t")


@pytest.mark.parametrize(("entry", "field", "ok"), [
    ({"dist": "normal", "abs": 0.0}, "robust.scatter.kv.abs", False),
    ({"dist": "normal", "abs": TINY}, "", True),
    ({"dist": "truncnorm", "rel": 0.05, "clip": 0.0}, "robust.scatter.kv.clip", False),
    ({"dist": "normal", "rel": 0.05, "clip": TINY}, "", True),
    ({"dist": "truncnorm", "rel": 0.05, "clip": 10.0}, "", True),
    ({"dist": "truncnorm", "rel": 0.05, "clip": up(10.0)}, "robust.scatter.kv.clip", False),
])
def test_scatter_widths_and_clips_at_their_ends(entry, field, ok):
    if ok:
        s = _robust({"kv": entry}).scatter[0]
        for k, v in entry.items():
            assert getattr(s, k) == v
        return
    with raises_on(field):
        _robust({"kv": entry})


@pytest.mark.parametrize(("nodes", "ok"), [(1, False), (2, True), (100, True), (101, False)])
def test_robust_nodes_from_2_to_100(nodes, ok):
    if ok:
        r = _robust({"k1": "5%"}, nodes=nodes)
        assert r.nodes == nodes and r.rules()[0].shape == (1, nodes)
        return
    with raises_on("robust.nodes", "2 <= robust.nodes <= 100"):
        _robust({"k1": "5%"}, nodes=nodes)


def test_a_gauss_node_exactly_at_zero_does_not_keep_the_sign():
    """For a normal scatter of N = 10 nodes the lowest node is 1 + rel z_min: at rel =
    -1/z_min it is 0.0 exactly (refused), one float below it is positive (taken)."""
    z_min = Normal(0.0, 1.0).gauss(10)[0].min()
    rel = float(-1.0 / z_min)
    assert Normal(1.0, rel).gauss(10)[0].min() == 0.0  # the case is exact in floats
    assert Normal(1.0, down(rel)).gauss(10)[0].min() > 0.0
    assert _robust({"Jp": {"dist": "normal", "rel": down(rel)}}).scatter[0].rel == down(rel)
    with raises_on("robust.scatter.Jp", "keep the parameter's sign"):
        _robust({"Jp": {"dist": "normal", "rel": rel}})


# ---- sensitivity: MDR, distributions, GSA --------------------------------------------------
PROBLEM = {"num_vars": 2, "names": ["a", "b"], "bounds": [[1.0, 0.1], [2.0, 0.1]],
           "dists": ["norm", "norm"]}


def test_mdr_takes_up_to_100_nodes():
    assert mdr.sample(PROBLEM, 100).shape == (201, 2)


def test_mdr_zero_tolerance_is_inclusive_at_the_boundary():
    """|F(c)| <= zero_tol max|Y| is zero: F(c) = 0.25 against max|Y| = 1 is zero at
    zero_tol = 0.25 and defined one float above F(c)."""
    X = mdr.sample(PROBLEM, 2)
    Y = np.ones(X.shape[0])
    Y[0] = 0.25
    with pytest.raises(mdr.MDRUndefinedError, match=re.escape("F_c['Y0'] = 0.25")):
        mdr.analyze(PROBLEM, X, Y, zero_tol=0.25)
    Y[0] = up(0.25)
    assert mdr.analyze(PROBLEM, X, Y, zero_tol=0.25)["F_c"] == up(0.25)


def test_truncated_normal_bounds_must_differ():
    row = {"num_vars": 1, "names": ["a"], "dists": ["truncnorm"]}
    with raises_on("bounds['a']", "lower < upper for dist 'truncnorm'"):
        parse_problem({**row, "bounds": [[1.0, 1.0, 1.0, 0.1]]}, where="t")
    space = parse_problem({**row, "bounds": [[1.0, up(1.0), 1.0, 0.1]]}, where="t")
    assert space.dists[0].upper == up(1.0)


def test_gsa_coefficient_of_variation_is_finite_and_positive():
    problem = tvaopt.load_problem("dmf", speed=800)
    with raises_on("salib_problem_about: cov", "a finite number > 0"):
        salib_problem_about(problem, "nominal", cov=math.inf)
    with raises_on("salib_problem_about: cov", "a finite number > 0"):
        salib_problem_about(problem, "nominal", cov=0.0)
    salib = salib_problem_about(problem, "nominal", cov=1e-300)
    assert salib["bounds"][0] == [12732.0, 12732.0 * 1e-300]


class _Product:
    """A two-input problem with F = a b (no model: no inertia needs to stay positive)."""

    def __init__(self) -> None:
        self.var_names = ["a", "b"]
        self.xl = np.array([0.5, 1.0])
        self.xu = np.array([1.5, 3.0])
        self.named_designs = {"d": {"a": 1.0, "b": 2.0}}

    def measure(self, X, measures):
        return (X[:, 0] * X[:, 1])[:, None]


def test_gsa_nodes_may_reach_the_physical_lower_limit_exactly():
    """A node at the lower limit is physical (>= the limit); one float above the lowest node
    puts that node below the limit."""
    problem = _Product()
    salib = salib_problem_about(problem, "d")
    low = mdr.sample(salib, 10, cut_point=[1.0, 2.0])[:, 0].min()
    S = run_gsa(problem, "d", ["F"], lower_limits={"a": float(low)})
    assert S["ST"].shape == (2, 1)
    with raises_on("run_gsa: a sample point", "physical lower limit"):
        run_gsa(problem, "d", ["F"], lower_limits={"a": up(float(low))})


def test_compiled_solver_options_at_their_ends():
    """The compiled solver's options each at the end of its documented range (rtol from 100
    machine epsilons, atol and max_step above 0, max_steps from 1) and just past it."""
    from tvaopt.solvers.compiled import MIN_RTOL, check_options

    ends = {"rtol": MIN_RTOL, "atol": TINY, "max_step": TINY, "max_steps": 1}
    check_options(**ends)
    check_options(**{**ends, "max_step": math.inf})  # no limit
    check_options(**{**ends, "max_step": 1, "max_steps": np.int64(1)})  # int, NumPy int
    past = [("rtol", down(MIN_RTOL)), ("atol", 0.0), ("max_step", 0.0), ("max_step", -TINY),
            ("max_step", True), ("max_step", "1"), ("max_steps", 0), ("max_steps", True),
            ("max_steps", 1.0)]
    for field, value in past:
        with pytest.raises(InputError, match=rf"^{field} = "):
            check_options(**{**ends, field: value})
