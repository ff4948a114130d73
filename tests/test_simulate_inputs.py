"""simulate() output times: one clear InputError naming ``t`` for every bad grid."""

from __future__ import annotations

import numpy as np
import pytest

import tvaopt
from helpers import COMPILED_KERNELS

NOMINAL = {"k1": 12732.0, "c1": 30.0, "Jp": 1.8, "Js": 0.9}


@pytest.mark.parametrize(("t", "shown"), [
    ([[0.0, 0.1], [0.2, 0.3]], "t = 'an array of shape (2, 2)'"),  # not 1-D
    ([0.1], "t = [0.1]"),                                            # a single time
    ([], "t = []"),
    ([0.0, 0.2, 0.1], "t[2] = 0.1 is invalid"),                      # not increasing
    ([0.0, 0.1, 0.1], "t[2] = 0.1 is invalid"),                      # repeated
    ([-0.1, 0.2], "t[0] = -0.1"),                                    # before the start
    ([0.0, np.nan, 0.2], "t[1] = nan"),
    ([0.0, 0.1, np.inf], "t[2] = inf"),
    (["0", "a"], "t = array(['0', 'a']"),                            # not numbers
])
@pytest.mark.parametrize("solver", ["exact", "ivp"])
def test_bad_output_times(t, shown, solver):
    with pytest.raises(tvaopt.InputError) as exc:
        tvaopt.simulate(tvaopt.dmf(), NOMINAL, 1000.0, solver=solver, t=np.array(t))
    message = str(exc.value)
    assert message.startswith(shown) and "\n" not in message
    assert "a 1-D increasing array of at least 2 finite times >= 0 [s]" in message
    if "[2] = 0.1" in shown:
        assert message.endswith("a time after t[1] = " + ("0.2" if t[1] == 0.2 else "0.1"))


def test_good_output_times_from_a_late_start_and_the_fewest_from_zero():
    r = tvaopt.simulate(tvaopt.dmf(), NOMINAL, 1000.0, t=np.array([0.05, 0.1, 0.3]))
    assert r.t.tolist() == [0.05, 0.1, 0.3] and r["Tg"].shape == (3,)
    r = tvaopt.simulate(tvaopt.dmf(), NOMINAL, 1000.0, t=np.array([0.0, 0.1]))  # the fewest
    assert r.t.tolist() == [0.0, 0.1] and r["Tg"].shape == (2,)


def test_mean_rotation_is_the_engine_speed_without_gears():
    r = tvaopt.simulate(tvaopt.dmf(), NOMINAL, 600.0, t=np.linspace(0, 0.2, 401))
    omega = 2 * np.pi * 600 / 60
    np.testing.assert_array_equal(r.mean_speeds, [omega, omega])
    np.testing.assert_allclose(r.angles, omega * r.t + r.x, rtol=1e-15)


@pytest.mark.parametrize("solver", ["exact", "steady", "compiled", "ivp"])
@COMPILED_KERNELS
def test_no_signals_gives_the_states_alone(solver):
    """``signals=[]`` asks for the states only: every solver returns them, equal to those of
    a call with signals, and no signal (the closed-form solvers used to fail on an empty
    output matrix)."""
    t = np.linspace(0.0, 0.1, 11)
    opts = {"rtol": 1e-10, "atol": 1e-12} if solver in ("compiled", "ivp") else {}
    alone = tvaopt.simulate(tvaopt.dmf(), NOMINAL, 1200.0, solver=solver, signals=[], t=t,
                            **opts)
    full = tvaopt.simulate(tvaopt.dmf(), NOMINAL, 1200.0, solver=solver, signals=["Tg"], t=t,
                           **opts)
    assert alone.signals == {} and alone.x.shape == (2, 11)
    np.testing.assert_allclose(alone.x, full.x, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(alone.v, full.v, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("speeds", [[800.0, 1000.0], np.array([[800.0], [1000.0]])])
def test_several_speeds_are_refused_by_name(speeds):
    """simulate() takes one engine speed: several are an error naming speed_rpm (never the
    first of them taken silently); one speed in a list or array is that speed."""
    with pytest.raises(tvaopt.InputError, match=r"^speed_rpm = .*one engine speed") as exc:
        tvaopt.simulate(tvaopt.dmf(), NOMINAL, speeds)
    assert "\n" not in str(exc.value)
    # a list is shown as given, an array of more than one dimension by its shape
    shown = "[800.0, 1000.0]" if isinstance(speeds, list) else "'an array of shape (2, 1)'"
    assert str(exc.value).startswith(f"speed_rpm = {shown} ")
    t = np.array([0.0, 0.05, 0.1])
    one = tvaopt.simulate(tvaopt.dmf(), NOMINAL, 800.0, t=t)
    for given in ([800.0], np.array([[800.0]])):
        np.testing.assert_array_equal(tvaopt.simulate(tvaopt.dmf(), NOMINAL, given, t=t)["Tg"],
                                      one["Tg"])
