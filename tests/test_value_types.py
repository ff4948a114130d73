"""Scenarios, models, their matrices and results are immutable values: safe to share between
studies, processes and caches (nothing can change them behind a caller's back)."""

from __future__ import annotations

import pytest

import tvaopt
from tvaopt.model import EngineOrder, EngineTorque, LoadDrive
from tvaopt.problems.robust import parse_robust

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
