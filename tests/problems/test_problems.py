"""Absorber problems as pymoo Problems: loading, evaluation, algorithms, failure policy."""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.optimize import minimize

from helpers import COMPILED_KERNELS
from tvaopt.compare.algorithms import make_algorithm
from tvaopt.errors import InputError
from tvaopt.model import dmf
from tvaopt.problems import FAILED_OBJECTIVE, list_problems, load_problem
from tvaopt.solvers import evaluate


def test_shipped_problems():
    assert {"dmf", "dmf_tmd", "dmf_range", "dmf_tmd_range"} <= set(list_problems())
    p = load_problem("dmf", speed=800)
    assert p.var_names == ["k1", "c1", "Jp", "Js"]
    np.testing.assert_array_equal(p.xl, [10312, 0, 0.2, 0.1])  # Table 1
    np.testing.assert_array_equal(p.xu, [26242, 100, 3.6, 2.0])
    q = load_problem("dmf_tmd_range")
    np.testing.assert_array_equal(q.xu, [26242, 100, 2.7, 1.35, 12732, 0.9, 0.2])  # Table 6
    assert q.speeds[0] == 600 and q.speeds[-1] == 2000 and q.speeds.size == 29
    assert q.objective_units == ["N m rpm", "N m rpm"]


def test_evaluate_is_one_vectorised_call_equal_to_the_solver(monkeypatch):
    import tvaopt.problems.absorber as absorber
    calls = []
    real = absorber.evaluate
    monkeypatch.setattr(absorber, "evaluate", lambda *a, **k: calls.append(1) or real(*a, **k))
    p = load_problem("dmf", speed=1400)
    X = np.random.default_rng(0).uniform(p.xl, p.xu, (50, 4))
    out = p.evaluate(X, return_as_dictionary=True)
    assert len(calls) == 1
    ref, _ = evaluate(dmf(), {n: X[:, i] for i, n in enumerate(p.var_names)}, 1400,
                      ["std_Tg", "std_Tf"])
    np.testing.assert_allclose(out["F"][:, 0], ref["std_Tg"][:, 0], rtol=1e-14)
    assert "G" not in out or out["G"].size == 0  # no constraints declared


def test_range_objective_is_the_speed_integral():
    p = load_problem("dmf_range")
    x = p.design_vector("nominal")
    by_speed = p.measure_by_speed(x[None], ["std_Tg"])["std_Tg"][0]
    np.testing.assert_allclose(p.measure(x[None], ["std_Tg"])[0, 0],
                               np.trapezoid(by_speed, p.speeds), rtol=1e-14)


def test_measure_evaluates_the_objectives_only_when_asked_for_one(monkeypatch):
    """``measure`` of measures that are not objectives leaves the objectives (their
    evaluation, range reduction and constraints) alone; asked for one, it computes them."""
    p = load_problem("dmf", speed=800)
    X = p.design_vector("nominal")[None]
    calls = []
    objectives = p._objectives

    def counted(*args, **kwargs):
        calls.append(1)
        return objectives(*args, **kwargs)

    monkeypatch.setattr(p, "_objectives", counted)
    plain = p.measure(X, ["ptp_Tg", "std_twist"])
    assert plain.shape == (1, 2) and calls == []
    both = p.measure(X, ["ptp_Tg", "std_Tf"])
    assert calls == [1] and both[0, 0] == plain[0, 0]


def test_measure_ignores_bounds_but_not_physics():
    p = load_problem("dmf", speed=800)
    x = p.design_vector("nominal")
    outside = x.copy()
    outside[2] = 10.0  # Jp far above its bound: still a physical design
    assert np.isfinite(p.measure(outside[None], ["std_Tg"])).all()
    outside[2] = -1.0
    with pytest.raises(InputError, match="Jp"):
        p.measure(outside[None], ["std_Tg"])


def test_overrides():
    p = load_problem("dmf", speed=1000, objectives=["std_Tg", "ptp_twist", "std_Tf"],
                     response="steady", bounds={"Jp": (0.5, 2.0)},
                     constraints=[{"name": "inertia", "sum": ["Jp", "Js"], "max": 2.5},
                                  {"name": "twist", "measure": "peak_twist", "max": 0.05}])
    assert p.n_obj == 3 and p.xl[2] == 0.5 and p.xu[2] == 2.0
    assert p.constraint_names == ["inertia_max", "twist_max"]
    X = np.array([[12732, 30, 1.8, 0.9], [12732, 30, 1.9, 0.9]])
    out = p.evaluate(X, return_as_dictionary=True)
    np.testing.assert_allclose(out["G"][:, 0], [0.2, 0.3])
    peak, _ = evaluate(dmf(), {"k1": 12732, "c1": 30, "Jp": 1.8, "Js": 0.9}, 1000,
                       ["peak_twist"], solver="steady")
    np.testing.assert_allclose(out["G"][0, 1], peak["peak_twist"][0, 0] - 0.05, rtol=1e-12)
    assert p.metadata()["scenario"]["response"] == "steady"


def test_constraint_from_problem_file(tmp_path):
    text = list_problems()["dmf_tmd"].read_text()
    text += '\n[[constraints]]\nname = "total_inertia"\nsum = ["Jp", "Js", "J0"]\nmax = 3.0\n'
    f = tmp_path / "capped.toml"
    f.write_text(text.replace('name = "dmf_tmd"', 'name = "capped"'))
    p = load_problem(f, speed=800)
    out = p.evaluate(p.design_vector("nominal")[None], return_as_dictionary=True)
    np.testing.assert_allclose(out["G"][0, 0], 3.6 + 0.1 + 0.1 - 3.0)


ALGOS = [("nsga2", {"pop_size": 20}), ("nsga3", {"pop_size": 20}),
         ("smsemoa", {"pop_size": 20}), ("agemoea2", {"pop_size": 20}),
         ("moead", {"pop_size": 20, "n_neighbors": 5})]


@pytest.mark.parametrize(("name", "params"), ALGOS, ids=[a[0] for a in ALGOS])
def test_algorithms_run_and_same_seed_same_front(name, params):
    p = load_problem("dmf", speed=1200)
    fronts = []
    for _ in range(2):
        res = minimize(p, make_algorithm(name, 2, **params), ("n_gen", 6), seed=7)
        fronts.append(res.F)
    np.testing.assert_array_equal(fronts[0], fronts[1])
    assert np.all(np.isfinite(fronts[0])) and fronts[0].shape[1] == 2
    other = minimize(p, make_algorithm(name, 2, **params), ("n_gen", 6), seed=8).F
    assert other.shape != fronts[0].shape or not np.array_equal(other, fronts[0])


def test_failed_simulation_is_infeasible_not_a_crash(monkeypatch):
    import tvaopt.solvers.exact as exact
    real = exact.eigen

    def flaky(system):
        lam, V, Vinv, ok = real(system)
        ok = ok.copy()
        ok[::3] = False  # every third design "defective"
        return lam, V, Vinv, ok

    monkeypatch.setattr(exact, "eigen", flaky)
    p = load_problem("dmf", speed=900)
    X = np.random.default_rng(1).uniform(p.xl, p.xu, (9, 4))
    out = p.evaluate(X, return_as_dictionary=True)
    assert np.all(out["F"][::3] == FAILED_OBJECTIVE)
    assert np.all(out["F"][1::3] < 1e4)
    q = load_problem("dmf", speed=900, constraints=[{"name": "J", "sum": ["Jp"], "max": 9.0}])
    g = q.evaluate(X, return_as_dictionary=True)["G"]
    assert np.all(g[::3] >= 1) and np.all(g[1::3] < 0)
    assert p.n_failed == 3
    res = minimize(p, make_algorithm("nsga2", 2, pop_size=12), ("n_gen", 3), seed=1)
    assert np.all(res.F < 1e4)  # failed designs never reach the final front
    with pytest.raises(Exception, match="defective"):
        p.measure(X, ["std_Tg"])


def test_ivp_solver_is_elementwise_and_agrees_with_exact():
    from multiprocessing.pool import ThreadPool

    from pymoo.parallelization.starmap import StarmapParallelization
    X = np.array([[12732, 30, 1.8, 0.9], [10501, 51, 3.6, 0.1], [20000, 80, 1.0, 1.5]])
    exact_p = load_problem("dmf", speed=1400)
    with ThreadPool(2) as pool:
        ivp_p = load_problem("dmf", speed=1400, solver="ivp",
                             solver_options={"method": "DOP853", "rtol": 1e-10, "atol": 1e-12},
                             elementwise_runner=StarmapParallelization(pool.starmap))
        assert ivp_p.elementwise
        Fi = ivp_p.evaluate(X, return_as_dictionary=True)["F"]
    Fe = exact_p.evaluate(X, return_as_dictionary=True)["F"]
    np.testing.assert_allclose(Fi, Fe, rtol=1e-7)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"name_or_path": "dmff"},
     r"problem = 'dmff'.*dmf, dmf_arc_spring, dmf_arc_spring_range, dmf_cpva, dmf_cpva_range, "
     r"dmf_range, dmf_tmd, dmf_tmd_range"),
    ({"name_or_path": "nope.toml"}, r"problem file = 'nope.toml'"),
    ({"name_or_path": "dmf"}, r"speed = None.*prescribed-speed problem 'dmf'"),
    ({"name_or_path": "dmf", "speed": -5}, r"speed = -5"),
    ({"name_or_path": "dmf", "speed": 800, "objectives": ["std_Tx"]},
     r"objectives = 'std_Tx'.*std_Tg"),
    ({"name_or_path": "dmf", "speed": 800, "objectives": ["std_Tf0"]}, r"std_Tf0"),
    ({"name_or_path": "dmf", "speed": 800, "bounds": {"Jp": (2.0, 1.0)}},
     r"bounds of Jp = \[2.0, 1.0\].*lower < upper"),
    ({"name_or_path": "dmf", "speed": 800, "bounds": {"Js": (0.0, 1.0)}},
     r"lower bound of Js = 0.0.*inertia must be > 0"),
    ({"name_or_path": "dmf", "speed": 800, "bounds": {"c1": (-1.0, 1.0)}},
     r"lower bound of c1 = -1.0.*>= 0"),
    ({"name_or_path": "dmf", "speed": 800, "bounds": {"Jx": (1.0, 2.0)}},
     r"bounds = 'Jx'.*k1, c1, Jp, Js"),
    ({"name_or_path": "dmf", "speed": 800, "solver": "rk4"}, r"solver = 'rk4'"),
    ({"name_or_path": "dmf", "speed": 800, "sped": 800}, r"option = 'sped'"),
    ({"name_or_path": "dmf_range", "speed": 800}, r"speed = 800.0.*range problem"),
    ({"name_or_path": "dmf_range", "speeds": [800]}, r"at least 2"),
])
def test_bad_input(kwargs, match):
    name = kwargs.pop("name_or_path")
    with pytest.raises(InputError, match=match):
        load_problem(name, **kwargs)


@pytest.mark.parametrize(("text", "match"), [
    ("", r"non-empty TOML"),
    ("version = 1\nname = [", r"TOML = .*valid TOML"),
    ('version = 1\nname = "x"\nmodel = "dmf"\nkind = "prescribed"\nvariables = []\nfoo = 1',
     r"key = 'foo'.*constraints"),
    ('version = 2\nname = "x"', r"version = 2.*1"),
    ('version = 1\nname = "x"\nmodel = "dmf"\nkind = "prescribed"', r"variables = None"),
    ('version = 1\nname = "x"\nmodel = "dmx"\nkind = "prescribed"\nvariables = []',
     r"model = 'dmx'.*dmf, dmf_arc_spring, dmf_cpva, dmf_tmd, dmf_two_stage, tmf"),
    # a model that is neither a name, a file nor a table (non-empty, or empty)
    ('version = 1\nname = "x"\nmodel = 42\nkind = "prescribed"\nvariables = []',
     r"model = 42.*a registered model name, a \[model\] table"),
    ('version = 1\nname = "x"\nmodel = ["dmf"]\nkind = "prescribed"\nvariables = []',
     r"model = \['dmf'\].*a registered model name, a \[model\] table"),
    ('version = 1\nname = "x"\nmodel = ""\nkind = "prescribed"\nvariables = []',
     r"model = ''.*a registered model name, a \[model\] table"),
    ('version = 1\nname = "x"\nmodel = "dmf"\nkind = "prescribed"\n[[variables]]\nname = "k1"'
     '\nunit = "N m/rad"\nlower = "a"\nupper = 2.0', r"variables\[0\].lower = 'a'.*a number"),
    ('version = 1\nname = "x"\nmodel = "dmf"\nkind = "prescribed"\n[[variables]]\nname = "k1"'
     '\nunit = "N m/rad"\nlower = 1.0\nupper = 2.0', r"parameters = 'Jp'"),
])
def test_malformed_problem_file(tmp_path, text, match):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError, match=match) as exc:
        load_problem(f, speed=800)
    assert str(f) in str(exc.value) or "problem file" in str(exc.value)


def test_min_constraint_uses_the_worst_speed():
    p = load_problem("dmf_range", constraints=[
        {"name": "tg", "measure": "std_Tg", "min": 30.0, "max": 80.0}])
    x = p.design_vector("eq47_min_F1")[None]
    by_speed = p.measure_by_speed(x, ["std_Tg"])["std_Tg"][0]
    g = p.evaluate(x, return_as_dictionary=True)["G"][0]
    np.testing.assert_allclose(g, [by_speed.max() - 80.0, 30.0 - by_speed.min()])
    with pytest.raises(InputError, match="min <= max"):
        load_problem("dmf_range", constraints=[{"name": "x", "measure": "std_Tg",
                                                "min": 2.0, "max": 1.0}])


def test_fixed_parameters_are_checked_at_load():
    with pytest.raises(InputError, match=r"parameters.kv = -1.0"):
        load_problem("dmf", speed=800, parameters={"kv": -1.0})


def test_failed_rows_never_reach_a_pareto_file(tmp_path):
    from types import SimpleNamespace

    from tvaopt.io import read_pareto, write_pareto
    p = load_problem("dmf", speed=800)
    F = np.array([[FAILED_OBJECTIVE, FAILED_OBJECTIVE], [40.0, 30.0]])
    res = SimpleNamespace(X=np.array([p.design_vector("nominal")] * 2), F=F)
    csv, _ = write_pareto(res, tmp_path / "f.csv", problem=p)
    front = read_pareto(csv)
    assert len(front) == 1 and front.F[0, 0] == 40.0


@pytest.mark.parametrize(("solver", "options"), [
    ("ivp", {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}),
    ("compiled", {"rtol": 1e-10, "atol": 1e-12})])
@COMPILED_KERNELS
def test_nonlinear_problem_file_runs_through_both_integrators(solver, options):
    p = load_problem("dmf_two_stage", speed=900, solver=solver, solver_options=options)
    assert p.elementwise == (solver == "ivp") and p.spec.solver == solver
    X = np.array([p.design_vector("nominal_linear"), p.design_vector("nominal_two_stage")])
    F = p.evaluate(X, return_as_dictionary=True)["F"]
    lin = load_problem("dmf", speed=900)
    ref = lin.evaluate(lin.design_vector("nominal")[None], return_as_dictionary=True)["F"][0]
    np.testing.assert_allclose(F[0], ref, rtol=1e-7)  # second stage never engaged
    assert not np.allclose(F[1], ref, rtol=1e-3)  # engaged: a different response
    with pytest.raises(InputError, match="compiled, ivp for the nonlinear model dmf_two_stage"):
        load_problem("dmf_two_stage", speed=900, solver="exact")


def test_a_design_missing_variables_names_them_all():
    p = load_problem("dmf", speed=800)
    with pytest.raises(InputError, match=r"design = \['Jp', 'Js'\].*missing: Jp, Js"):
        p.design_vector({"k1": 1e4, "c1": 30.0})


@pytest.mark.parametrize("extra", [{"name": "J", "sum": ["Jp"], "max": 9.0}, "J <= 9"])
def test_constraints_override_must_be_a_list_of_tables(extra):
    """A single table or a string is not a list of constraints (a string is a sequence:
    iterating it would read each character as a table)."""
    with pytest.raises(InputError) as info:
        load_problem("dmf", speed=900, constraints=extra)
    assert info.value.field == "constraints" and info.value.value == extra
    assert "a list of constraint tables" in str(info.value)


def test_str_is_pymoos_header_format():
    """``str(problem)`` is pymoo's Problem header, one '# key: value' line each, every line
    ended by a newline as pymoo's own ``Problem.__str__``."""
    assert str(load_problem("dmf", speed=800)) == (
        "# name: dmf (dmf, at 800 rpm, solver exact)\n# n_var: 4 (k1, c1, Jp, Js)\n"
        "# n_obj: 2 (std_Tg, std_Tf)\n# n_ieq_constr: 0\n# n_eq_constr: 0\n")
    from pymoo.problems import get_problem
    assert str(get_problem("zdt1")).endswith("\n")


def test_problem_files_are_read_once_within_a_pass_and_again_after_it(tmp_path):
    """``reading_once`` (config validation) reads each problem file once; outside it, and in
    the next pass, an edited file is read again."""
    from tvaopt.problems import spec as spec_module
    src = list_problems()["dmf"].read_text(encoding="utf-8")
    path = tmp_path / "mine.toml"
    path.write_text(src, encoding="utf-8")
    with spec_module.reading_once():
        first = spec_module.load_spec(path)
        with spec_module.reading_once():  # re-entrant: the outer pass's files
            assert spec_module.load_spec(tmp_path / "." / "mine.toml") is first
        path.write_text(src.replace('objectives = ["std_Tg", "std_Tf"]',
                                    'objectives = ["std_Tf", "std_Tg"]'), encoding="utf-8")
        assert spec_module.load_spec(path) is first  # the file as first read, in one pass
    assert first.objectives == ("std_Tg", "std_Tf")
    assert spec_module.load_spec(path).objectives == ("std_Tf", "std_Tg")
    with spec_module.reading_once():
        assert spec_module.load_spec(path).objectives == ("std_Tf", "std_Tg")
