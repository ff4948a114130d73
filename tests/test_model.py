"""The network model: assembly, a third absorber, and nonlinear couplings through ivp."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from helpers import NOMINAL
from tvaopt.model import DRIVE, Coupling, Drivetrain, TwoStageCoupling, dmf, dmf_tmd, tmf
from tvaopt.solvers import evaluate

TIGHT = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}


def test_dmf_matrices_are_eqs_18_19():
    s = dmf().assemble({"k1": 1.0e4, "c1": 20.0, "Jp": 1.5, "Js": 0.7})
    np.testing.assert_array_equal(s.M[0], np.diag([1.5, 0.7]))
    np.testing.assert_array_equal(s.K[0], [[1e4, -1e4], [-1e4, 1e4 + 1e5]])
    np.testing.assert_array_equal(s.C[0], [[20.0, -20.0], [-20.0, 20.1]])
    np.testing.assert_array_equal(s.drive_k[0], [0.0, 1e5])
    assert s.signals == ("Tf", "twist_Tf", "Tg", "twist_Tg", "vel_p", "acc_p", "vel_s", "acc_s",
                         "twist")


def test_dmf_tmd_matrices_are_eqs_31_33():
    s = dmf_tmd().assemble({**NOMINAL, "k0": 8000.0, "J0": 0.1, "c0": 0.02})
    # order p, s, t; Eq. 32: k0 (phi0 - phis) acts on the secondary, Eq. 33 on the TMD
    np.testing.assert_array_equal(s.K[0], [[12732, -12732, 0], [-12732, 12732 + 1e5 + 8000,
                                                                -8000], [0, -8000, 8000]])


def test_tmf_is_a_short_definition_and_solvers_agree():
    p = {"k1": 9000.0, "c1": 10.0, "Jp": 1.2, "Jm": 0.3, "k2": 20000.0, "c2": 15.0, "Js": 0.6}
    ms = ["std_Tg", "ptp_Tg", "std_T2", "ptp_twist"]
    ex, _ = evaluate(tmf(), p, [900, 1700], ms)
    iv, _ = evaluate(tmf(), p, [900, 1700], ms, solver="ivp", **TIGHT)
    for m in ms:
        np.testing.assert_allclose(ex[m], iv[m], rtol=1e-6)


@dataclass(frozen=True)
class GenericLinear(Coupling):
    """A linear torque forced through the generic (nonlinear) ivp path."""

    linear = False


def test_generic_coupling_path_equals_linear_path():
    base = dmf()
    model = Drivetrain("generic", base.inertias,
                       (GenericLinear("Tf", "p", "s", "k1", "c1"),
                        GenericLinear("Tg", "s", DRIVE, "kv", "cv")),
                       "p", base.defaults, base.aliases)
    ms = ["std_Tg", "ptp_Tf", "std_twist"]
    lin, _ = evaluate(base, NOMINAL, [1100], ms, solver="ivp", **TIGHT)
    gen, _ = evaluate(model, NOMINAL, [1100], ms, solver="ivp", **TIGHT)
    for m in ms:
        np.testing.assert_allclose(gen[m], lin[m], rtol=1e-8)
    with pytest.raises(ValueError, match="linear couplings only"):
        evaluate(model, NOMINAL, 1100, ms)


def test_two_stage_spring_runs_through_ivp():
    base = dmf()
    model = Drivetrain("dmf2", base.inertias,
                       (TwoStageCoupling("Tf", "p", "s", "k1", "c1", k2="k2", theta1="th1"),
                        base.couplings[1]), "p", base.defaults, base.aliases)
    ms = ["std_Tg", "ptp_twist"]
    lin, _ = evaluate(base, NOMINAL, [800], ms)
    # second stage never engaged: same as the linear DMF
    far, _ = evaluate(model, {**NOMINAL, "k2": 5e4, "th1": 1.0}, [800], ms, solver="ivp",
                      **TIGHT)
    np.testing.assert_allclose(far["std_Tg"], lin["std_Tg"], rtol=1e-7)
    # engaged (twist reaches ~0.038 rad at 800 rpm): the stiffer stage cuts the twist range
    near, _ = evaluate(model, {**NOMINAL, "k2": 5e4, "th1": 0.03}, [800], ms, solver="ivp")
    assert near["ptp_twist"][0, 0] < 0.95 * lin["ptp_twist"][0, 0]


def test_excitation_at_one_time_equals_eqs_21_22_written_out():
    """Engine torque (Eq. 21, two orders with phases) and drive oscillation (Eq. 22), the
    array form and the one-time form the integrators call at every stage, against the
    formulas written out here."""
    from tvaopt.model.excitation import EngineOrder, EngineTorque, LoadDrive
    eng = EngineTorque(280.0, (EngineOrder(3.0, 500.0, 0.4), EngineOrder(1.5, 120.0, -1.1)))
    drv = LoadDrive(amplitude=2e-3, frequency_ratio=0.7, phase=0.9)
    w = 1300 * np.pi / 30
    t = np.random.default_rng(5).uniform(0.0, 2.0, 25)
    Te = 280.0 + 500.0 * np.sin(3.0 * w * t + 0.4) + 120.0 * np.sin(1.5 * w * t - 1.1)
    phi = 2e-3 * np.sin(0.7 * w * t + 0.9)
    rate = 2e-3 * 0.7 * w * np.cos(0.7 * w * t + 0.9)
    np.testing.assert_allclose(eng.torque(t, w), Te, rtol=1e-13)
    np.testing.assert_allclose(drv.oscillation(t, w), (phi, rate), rtol=1e-13)
    for i, ti in enumerate(t):
        assert isinstance(eng.torque_at(float(ti), w), float)
        np.testing.assert_allclose(eng.torque_at(float(ti), w), Te[i], rtol=1e-13)
        np.testing.assert_allclose(drv.oscillation_at(float(ti), w), (phi[i], rate[i]),
                                   rtol=1e-13)
