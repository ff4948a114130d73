"""Modal analysis against the closed-form 2-DOF result; the tuned-absorber antiresonance."""

from __future__ import annotations

import numpy as np

from helpers import NOMINAL, TABLE1_BOUNDS, random_designs
from tvaopt.model import dmf, dmf_tmd
from tvaopt.solvers import modal_analysis

KV = 1.0e5


def closed_form_2dof(k1, Jp, Js, kv=KV):
    """Roots of Jp Js w^4 - (k1 Js + (k1 + kv) Jp) w^2 + k1 kv = 0 (chain clamped at the drive)."""
    a = Jp * Js
    b = -(k1 * Js + (k1 + kv) * Jp)
    c = k1 * kv
    disc = np.sqrt(b * b - 4 * a * c)
    return np.sqrt(np.stack([(-b - disc) / (2 * a), (-b + disc) / (2 * a)], -1)) / (2 * np.pi)


def test_undamped_frequencies_match_closed_form():
    d = random_designs(TABLE1_BOUNDS, 50, 5)
    res = modal_analysis(dmf(), d)
    np.testing.assert_allclose(res.undamped_hz, closed_form_2dof(d["k1"], d["Jp"], d["Js"]),
                               rtol=1e-10)


def test_damped_modes_of_nominal_design():
    res = modal_analysis(dmf(), {**NOMINAL, "c1": 0.0, "cv": 0.0})
    np.testing.assert_allclose(res.damped_hz, res.undamped_hz, rtol=1e-10)
    np.testing.assert_allclose(res.damping_ratio, 0.0, atol=1e-10)
    # nominal DMF: 12.6 Hz (isolation mode) and 56.5 Hz
    np.testing.assert_allclose(res.undamped_hz[0], closed_form_2dof(12732, 1.8, 0.9), rtol=1e-10)


def test_light_damping_ratio_matches_first_order_estimate():
    # single-dof check: Jp huge pins the primary; Js on k1 + kv with c1 + cv
    res = modal_analysis(dmf(), {"k1": 1e4, "c1": 20.0, "Jp": 1e6, "Js": 1.0})
    wn = np.sqrt(1e4 + KV)
    zeta = (20.0 + 0.1) / (2 * wn)
    np.testing.assert_allclose(res.damping_ratio[0, 1], zeta, rtol=1e-4)


def test_tmd_tuned_to_third_order_is_an_antiresonance():
    """Tuned absorber (Frahm; Den Hartog Ch. 3): an undamped TMD tuned to the forcing
    frequency stops its host.

    With sqrt(k0/J0) equal to the 3rd-order frequency and c0 -> 0, the secondary flywheel's
    steady response, hence Tg, vanishes at that speed.
    """
    from tvaopt.solvers import evaluate
    speed = 1200.0
    w3 = 3 * 2 * np.pi * speed / 60
    J0 = 0.1
    design = {**NOMINAL, "J0": J0, "k0": J0 * w3**2, "c0": 0.0}
    tuned, _ = evaluate(dmf_tmd(), design, speed, ["std_Tg"], solver="steady")
    off, _ = evaluate(dmf_tmd(), {**design, "k0": 0.7 * design["k0"]}, speed, ["std_Tg"],
                      solver="steady")
    assert tuned["std_Tg"][0, 0] < 1e-9 * off["std_Tg"][0, 0]


def test_overdamped_mode_does_not_hide_the_oscillating_one():
    # c1 = 195 overdamps the isolation mode; its fast real root is slower than the
    # oscillating mode's |lambda|, so picking the n smallest |lambda| would drop that mode
    d = {"k1": 8824.0, "c1": 195.0, "Jp": 1.17, "Js": 0.44}
    res = modal_analysis(dmf(), d)
    assert res.damped_hz[0, 0] == 0.0 and res.damping_ratio[0, 0] == 1.0
    assert 50.0 < res.damped_hz[0, 1] < 60.0 and res.damping_ratio[0, 1] < 0.6
    # every selected eigenvalue is a root of the characteristic polynomial, one per mode
    assert res.eigenvalues[0, 1].imag > 0 and res.eigenvalues[0, 0].imag == 0


def test_a_pair_with_a_tiny_imaginary_part_is_one_mode():
    """A conjugate pair is one mode however small its imaginary part: with an overdamped mode
    beside it (roots -0.02, -0.05) the pair's upper root and the slower real root are the
    two modes; counting the pair as two real roots took it twice and missed the other."""
    from tvaopt.solvers.modal import _select_modes

    for im in (5e-10, 1e-13, 0.3):
        for order in ([0, 1, 2, 3], [2, 3, 0, 1], [2, 0, 1, 3]):
            lam = np.array([-0.01 + im * 1j, -0.01 - im * 1j, -0.02 + 0j, -0.05 + 0j])[order]
            picked = set(lam[_select_modes(lam, 2)].tolist())
            assert picked == {-0.01 + im * 1j, -0.02 + 0j}
    lam = np.array([-0.05 + 5e-10j, -0.05 - 5e-10j, -0.01, -0.02])  # the pair the faster
    assert set(lam[_select_modes(lam, 2)].tolist()) == {-0.01 + 0j, -0.05 + 5e-10j}


def test_modes_of_a_network_slower_than_1_rad_s_are_the_scaled_modes():
    """Time scaled by 1e4 (inertias x 1e8): every rate / 1e4, the frequencies / 1e4, the
    damping ratios the same; below 1 rad/s no absolute threshold may change the modes."""
    d = {"k1": 8824.0, "c1": 60.0, "Jp": 1.17, "Js": 0.44, "kv": 1e5, "cv": 0.1}
    slow = {**d, "c1": 60.0 * 1e4, "cv": 0.1 * 1e4, "Jp": 1.17 * 1e8, "Js": 0.44 * 1e8}
    fast, scaled = modal_analysis(dmf(), d), modal_analysis(dmf(), slow)
    assert np.max(np.abs(scaled.eigenvalues)) < 1.0
    np.testing.assert_allclose(scaled.eigenvalues * 1e4, fast.eigenvalues, rtol=1e-9)
    np.testing.assert_allclose(scaled.damping_ratio, fast.damping_ratio, rtol=1e-9)


def test_modal_rejects_unknown_parameters():
    import pytest

    from tvaopt.errors import InputError
    with pytest.raises(InputError, match="KV"):
        modal_analysis(dmf(), {**NOMINAL, "KV": 2e5})
