"""Bad input gets a clear error naming the field and the value."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import NOMINAL, one_line
from tvaopt.errors import InputError, SimulationError
from tvaopt.model import EngineOrder, LoadDrive, dmf
from tvaopt.scenario import Scenario
from tvaopt.solvers import evaluate, simulate


@pytest.mark.parametrize(("change", "field", "value"), [
    ({"Jp": 0.0}, "Jp", "0.0"),
    ({"Js": -0.5}, "Js", "-0.5"),
    ({"k1": -1.0}, "k1", "-1.0"),
    ({"c1": -3.0}, "c1", "-3.0"),
    ({"c1": float("nan")}, "c1", "nan"),
    ({"k1": float("inf")}, "k1", "inf"),
    ({"kv": -1.0}, "kv", "-1.0"),
    ({"Jq": 1.0}, "parameter", "Jq"),
    ({"k1": "soft"}, "k1", "soft"),
])
def test_bad_parameters(change, field, value):
    with pytest.raises(InputError) as exc:
        evaluate(dmf(), {**NOMINAL, **change}, 1000, ["std_Tg"])
    msg = str(exc.value)
    assert field in msg and value in msg and "allowed" in msg


def test_bad_value_inside_a_batch_is_named():
    with pytest.raises(InputError, match=r"Jp = -0\.1"):
        evaluate(dmf(), {**NOMINAL, "Jp": np.array([1.0, -0.1, 2.0])}, 1000, ["std_Tg"])


def test_missing_parameter():
    with pytest.raises(InputError, match=r"parameter = \['Js'\]"):
        evaluate(dmf(), {"k1": 1e4, "c1": 1.0, "Jp": 1.0}, 1000, ["std_Tg"])


@pytest.mark.parametrize("speed", [0.0, -800.0, float("nan"), [800, -1]])
def test_bad_speed(speed):
    with pytest.raises(InputError, match="speed"):
        evaluate(dmf(), NOMINAL, speed, ["std_Tg"])


def test_unknown_signal_and_measure_and_solver():
    with pytest.raises(InputError, match=r"measure = 'std_Tq'.*std_Tg"):
        evaluate(dmf(), NOMINAL, 1000, ["std_Tq"])
    with pytest.raises(InputError, match=r"measure = 'std_Tf0'"):
        evaluate(dmf(), NOMINAL, 1000, ["std_Tf0"])
    with pytest.raises(InputError, match=r"solver = 'rk4'.*exact, compiled, ivp, steady"):
        evaluate(dmf(), NOMINAL, 1000, ["std_Tg"], solver="rk4")
    with pytest.raises(InputError, match=r"signal = 'Tx'"):
        simulate(dmf(), NOMINAL, 1000, signals=["Tx"])
    with pytest.raises(InputError, match=r"method = 'Euler'"):
        evaluate(dmf(), NOMINAL, 1000, ["std_Tg"], solver="ivp", method="Euler")
    with pytest.raises(InputError, match=r"option = 'rtl'"):
        evaluate(dmf(), NOMINAL, 1000, ["std_Tg"], solver="ivp", rtl=1e-6)


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"t_end": 0.0}, "t_end"),
    ({"t_end": -1.0}, "t_end"),
    ({"t_end": float("nan")}, "t_end"),
    ({"t_start": 0.7}, "t_start"),
    ({"t_start": -0.1}, "t_start"),
    ({"response": "periodic"}, "response"),
    ({"sample_rate": 0.0}, "sample_rate"),
])
def test_bad_scenario(kwargs, field):
    with pytest.raises(InputError, match=field):
        Scenario(**kwargs)


def test_bad_excitation():
    with pytest.raises(InputError, match="order"):
        EngineOrder(order=0.0)
    with pytest.raises(InputError, match="amplitude"):
        EngineOrder(amplitude=float("nan"))
    with pytest.raises(InputError, match="frequency_ratio"):
        LoadDrive(frequency_ratio=-1.0)
    with pytest.raises(InputError, match=r"option = 'tend'"):
        Scenario.from_dict({"tend": 1.0})


def test_ivp_failure_raises_with_solver_message(monkeypatch):
    import tvaopt.solvers.ivp as ivp_mod

    real = ivp_mod.solve_ivp

    def failing(*args, **kwargs):
        sol = real(*args, **kwargs)
        sol.success, sol.message = False, "Required step size is less than spacing between numbers."
        return sol

    monkeypatch.setattr(ivp_mod, "solve_ivp", failing)
    with pytest.raises(SimulationError,
                       match=r"design 0 at 800 rpm: solve_ivp \(RK45\) failed: Required step"):
        evaluate(dmf(), NOMINAL, 800, ["std_Tg"], solver="ivp")
    vals, ok = evaluate(dmf(), NOMINAL, [800], ["std_Tg"], solver="ivp", errors="nan")
    assert not ok[0] and np.isnan(vals["std_Tg"][0, 0])


def test_non_finite_dynamics_raise():
    """A coupling that breaks (infinite torque past a twist) is a failure, not a number."""
    from dataclasses import dataclass

    from tvaopt.model import Coupling, Drivetrain

    @dataclass(frozen=True)
    class Breaking(Coupling):
        linear = False

        def torque(self, params, twist, rate):
            t = params[self.k] * twist + params[self.c] * rate
            return np.where(np.abs(twist) > 0.03, np.inf, t)

    base = dmf()
    model = Drivetrain("breaking", base.inertias,
                       (Breaking("Tf", "p", "s", "k1", "c1"), base.couplings[1]), "p",
                       base.defaults, base.aliases)
    with pytest.raises(SimulationError,
                       match=r"design 0 at 800 rpm: .*(non-finite|step size is less)"):
        evaluate(model, NOMINAL, 800, ["std_Tg"], solver="ivp")
    vals, ok = evaluate(model, NOMINAL, [800, 1000], ["std_Tg"], solver="ivp", errors="nan")
    assert not ok[0] and np.isnan(vals["std_Tg"][0, 0])


def test_zero_stiffness_fails_cleanly_or_solves():
    """A TMD without a spring (k0 = 0) has a static equilibrium and is solved; a primary held
    by nothing (k1 = c1 = 0) has none: a clear SimulationError, or NaN by policy."""
    from tvaopt.model import dmf_tmd
    tmd = {**NOMINAL, "k0": 0.0, "J0": 0.1, "c0": 0.5}
    ex, _ = evaluate(dmf_tmd(), tmd, 800, ["std_Tg", "ptp_Tg"])
    iv, _ = evaluate(dmf_tmd(), tmd, 800, ["std_Tg", "ptp_Tg"], solver="ivp",
                     method="DOP853", rtol=1e-10, atol=1e-12)
    for m in ex:
        np.testing.assert_allclose(ex[m], iv[m], rtol=1e-6)
    loose = {**NOMINAL, "k1": 0.0, "c1": 0.0}
    with pytest.raises(SimulationError, match="no accurate closed-form response"):
        evaluate(dmf(), loose, 800, ["std_Tg"])
    vals, ok = evaluate(dmf(), {**loose, "k1": np.array([0.0, 1e4])}, 800, ["std_Tg"],
                        errors="nan")
    assert list(ok) == [False, True] and np.isnan(vals["std_Tg"][0, 0])
    with pytest.raises(SimulationError, match="no static equilibrium"):
        evaluate(dmf(), loose, 800, ["std_Tg"], solver="ivp")


@pytest.mark.parametrize(("table", "match"), [
    ('t_end = "0.6"', r"t_end = '0.6'"),
    ("engine = 300", r"engine = 300.*a table"),
    ("drive = [1]", r"drive = \[1\].*a table"),
    ('engine = { mean = "300" }', r"engine.mean = '300'"),
    ('engine = { orders = [{ order = "3" }] }', r"engine.orders.order = '3'"),
])
def test_malformed_scenario_table_in_a_problem_file(tmp_path, table, match):
    from tvaopt.problems import list_problems, load_problem
    text = list_problems()["dmf"].read_text().replace(
        '[scenario]\nresponse = "transient"\nt_end = 0.6\n', "")
    key, _, value = table.partition(" = ")
    text = text.replace("[parameters]", f"[scenario]\n{key} = {value}\n\n[parameters]")
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError, match=match):
        load_problem(f, speed=800)



def test_speed_limit_holds_exactly_for_lists_and_grids():
    """At most MAX_SPEEDS speeds, whichever way they are given: a list of exactly that many is
    taken, one more is refused; a grid whose stop lies off the grid gets the stop appended,
    which counts."""
    from tvaopt._validate import MAX_SPEEDS
    from tvaopt.problems.spec import parse_speeds
    assert len(parse_speeds(list(range(1, MAX_SPEEDS + 1)), "t")) == MAX_SPEEDS
    with pytest.raises(InputError) as exc:
        parse_speeds(list(range(1, MAX_SPEEDS + 2)), "t")
    one_line(exc, f"{MAX_SPEEDS + 1} speeds", f"at most {MAX_SPEEDS:,}")
    assert len(parse_speeds({"start": 1, "stop": MAX_SPEEDS, "step": 1}, "t")) == MAX_SPEEDS
    grid = parse_speeds({"start": 1, "stop": MAX_SPEEDS - 0.5, "step": 1}, "t")
    assert len(grid) == MAX_SPEEDS and grid[-2:] == (MAX_SPEEDS - 1.0, MAX_SPEEDS - 0.5)
    with pytest.raises(InputError) as exc:
        parse_speeds({"start": 1, "stop": MAX_SPEEDS + 0.5, "step": 1}, "t")
    one_line(exc, f"at most {MAX_SPEEDS:,} speeds (this one: {MAX_SPEEDS + 1:,})")
