"""Scenarios, models, their matrices and results are immutable values: safe to share between
studies, processes and caches (nothing can change them behind a caller's back)."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest

import tvaopt
from helpers import tvaopt_modules
from tvaopt.measures import parse_measure
from tvaopt.model import EngineOrder, EngineTorque, LoadDrive
from tvaopt.model.kinds import KINDS
from tvaopt.problems.robust import parse_robust
from tvaopt.solvers import _forcing, _network, exact

NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}
ROBUST = parse_robust({"scatter": {"k1": "5%"}, "objectives": ["mean", "mean"]}, tvaopt.dmf(),
                      2, "test")


@pytest.mark.parametrize(("obj", "field"), [
    (tvaopt.Scenario(), "t_end"), (EngineTorque(), "mean"), (EngineOrder(), "amplitude"),
    (LoadDrive(), "amplitude"), (tvaopt.dmf(), "engine_on"),
    (tvaopt.dmf().assemble(NOMINAL), "K"), (tvaopt.modal_analysis(tvaopt.dmf(), NOMINAL),
                                            "undamped_hz"),
    (tvaopt.simulate(tvaopt.dmf(), NOMINAL, 900.0, t=[0.0, 0.1]), "x"),
    (ROBUST, "nodes"), (ROBUST.scatter[0], "rel"),
    (tvaopt.load_problem("dmf", speed=800).spec, "solver"),
])
def test_cannot_be_changed_in_place(obj, field):
    with pytest.raises(AttributeError):
        setattr(obj, field, getattr(obj, field))


def test_scenarios_are_hashable_values():
    a = tvaopt.Scenario(engine=EngineTorque(250.0, (EngineOrder(3.0, 400.0, 0.2),)))
    b = tvaopt.Scenario(engine=EngineTorque(250.0, (EngineOrder(3.0, 400.0, 0.2),)))
    assert a == b and hash(a) == hash(b) and len({a, b, tvaopt.Scenario()}) == 2


VALUE_MODULES = ("tvaopt.scenario", "tvaopt.measures", "tvaopt.model", "tvaopt.solvers",
                 "tvaopt.problems")


def _dataclasses_of(packages):
    """Every dataclass defined in these modules and packages (their submodules too)."""
    return {c for m in tvaopt_modules()
            if m.__name__ in packages or m.__name__.startswith(tuple(f"{p}." for p in packages))
            for _, c in inspect.getmembers(m, inspect.isclass)
            if dataclasses.is_dataclass(c) and c.__module__ == m.__name__}


def _reached(roots):
    """Every dataclass instance reachable from ``roots`` through dataclass fields, tuples,
    lists and dict values (by class)."""
    seen, out, todo = set(), {}, list(roots)
    while todo:
        obj = todo.pop()
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
            out.setdefault(type(obj), obj)
            todo += [getattr(obj, f.name) for f in dataclasses.fields(obj)]
        elif isinstance(obj, (tuple, list)):
            todo += list(obj)
        elif isinstance(obj, dict):
            todo += list(obj.values())
    return out


def test_every_value_type_of_models_problems_and_results_is_immutable():
    """Not only the types named above: every dataclass of the scenario, measures, model,
    solvers and problems modules, reached from real objects (a road-loaded truck driveline,
    pendulums, nonlinear elements, a robust problem, a simulation and its internal forms),
    refuses a change of each of its fields."""
    truck = tvaopt.load_problem("truck_driveline", speed=1400)
    cpva = tvaopt.load_problem("dmf_cpva", speed=1400)
    arc = tvaopt.load_problem("dmf_arc_spring", speed=1400)
    model = tvaopt.dmf()
    system = model.assemble(NOMINAL)
    out = _forcing.Outputs.signals(system, system.signal_rows(["Tg"]))
    scenario = tvaopt.Scenario(t_start=0.3)
    es, _ = exact.transient_expsum(system, np.array([[900.0]]) * np.pi / 30, scenario, out)
    p_arc = arc.decode(((arc.xl + arc.xu) / 2)[None])
    roots = [truck.model, truck.spec, cpva.model, cpva.spec, arc.model, arc.spec,
             tvaopt.load_problem("dmf_tmd", speed=1200).spec, ROBUST, scenario, system,
             parse_measure("std_Tg", model), list(KINDS.values()), out,
             _forcing.harmonics(scenario), es, _network.encode(arc.model, p_arc),
             tvaopt.modal_analysis(model, NOMINAL),
             tvaopt.simulate(model, NOMINAL, 900.0, t=[0.0, 0.1]), LoadDrive()]
    reached = _reached(roots)
    missing = _dataclasses_of(VALUE_MODULES) - set(reached)
    assert not missing, f"no instance reached for {sorted(c.__qualname__ for c in missing)}"
    for obj in reached.values():
        for f in dataclasses.fields(obj):
            with pytest.raises(AttributeError):
                setattr(obj, f.name, getattr(obj, f.name))
