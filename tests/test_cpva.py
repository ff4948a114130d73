"""Centrifugal pendulum absorbers: closed-form oracles for the linear and nonlinear equations.

- linear: an undamped pendulum tuned to the engine order cancels its host's oscillation at
  every speed (the order-tuned anti-resonance), exactly, in the steady state;
- nonlinear, host at constant speed: the circular path is a simple pendulum in the centrifugal
  field (period by the complete elliptic integral), the epicycloid is tautochronic;
- undamped free motion of host and pendulum conserves the kinetic energy;
- small amplitudes: the nonlinear equations reduce to the linearised element.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import ellipk

import tvaopt
from helpers import COMPILED_KERNELS
from tvaopt.errors import InputError
from tvaopt.model import from_dict
from tvaopt.model.pendulums import path_terms
from tvaopt.solvers._network import encode
from tvaopt.solvers._rhs import NetworkRHS

TIGHT = {"method": "DOP853", "rtol": 1e-11, "atol": 1e-13}


def host_with_pendulum(order: float | None, J: float = 2.0, path: str = "circular",
                       k: float = 2.0e4, c: float = 5.0) -> tvaopt.model.Drivetrain:
    net = {"name": "host", "engine": "h", "inertias": [{"name": "h", "J": J}],
           "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": k, "c": c}]}
    if order is not None:
        net["pendulums"] = [{"name": "p", "on": "h", "mass": 0.5, "order": order, "r": 0.02,
                             "c": 0.0, "count": 4, "path": path}]
    return from_dict(net)


SPEEDS = [600.0, 950.0, 1300.0, 1650.0, 2000.0]


def test_tuned_pendulum_cancels_the_host_oscillation_at_every_speed():
    steady = tvaopt.Scenario(response="steady")
    bare, _ = tvaopt.evaluate(host_with_pendulum(None), {}, SPEEDS, ["std_vel_h", "std_Tg"],
                              scenario=steady)
    tuned, _ = tvaopt.evaluate(host_with_pendulum(3.0), {}, SPEEDS, ["std_vel_h", "std_Tg"],
                               scenario=steady)
    detuned, _ = tvaopt.evaluate(host_with_pendulum(2.9), {}, SPEEDS, ["std_vel_h"],
                                 scenario=steady)
    assert np.all(tuned["std_vel_h"] <= 1e-9 * bare["std_vel_h"])
    assert np.all(tuned["std_Tg"] <= 1e-9 * bare["std_Tg"])
    assert np.all(detuned["std_vel_h"] > 1e-3 * bare["std_vel_h"])


def test_linearised_matrices_by_hand():
    """Host inertia + m R0^2, coupling m r R0, pendulum m r^2, stiffness m n^2 r^2 Omega^2."""
    model = host_with_pendulum(3.0)
    w = 2 * np.pi * 1200 / 60
    s = model.assemble({}, np.array([w]))
    m, r, n = 4 * 0.5, 0.02, 3.0
    R0 = r * (1 + n**2)
    np.testing.assert_allclose(s.M[0], [[2.0 + m * R0**2, m * r * R0], [m * r * R0, m * r**2]],
                               rtol=1e-14)
    np.testing.assert_allclose(s.K[0], [[2.0e4, 0.0], [0.0, m * n**2 * r**2 * w**2]], rtol=1e-14)
    assert s.signals[s.signals.index("phi_p")] == "phi_p"


def _free(path: str, A: float, omega: float = 100.0, t_end: float = 0.5):
    """A pendulum released at ``A`` on a host held at constant speed (an inertia of 1e12)."""
    model = host_with_pendulum(3.0, J=1e12, path=path, k=0.0, c=0.0)
    sc = tvaopt.Scenario.from_dict({"engine": {"mean": 0.0, "orders": [{"order": 3.0,
                                                                        "amplitude": 0.0}]}})
    p = model.resolve({})
    rhs = NetworkRHS(model, encode(model, p), p, omega, sc, ["phi_p"])
    z0 = rhs.z0.copy()
    z0[1] = A
    sol = solve_ivp(lambda t, z: rhs(t, z)[0], (0, t_end), z0, dense_output=True, **TIGHT)
    t = np.linspace(0, t_end, 400001)
    phi = sol.sol(t)[1]
    i = np.flatnonzero((phi[:-1] < 0) & (phi[1:] >= 0))
    crossings = t[i] - phi[i] * (t[i + 1] - t[i]) / (phi[i + 1] - phi[i])
    return 2 * np.pi / np.mean(np.diff(crossings))


@pytest.mark.parametrize("A", [0.1, 0.5, 1.0])
def test_circular_path_is_a_simple_pendulum_in_the_centrifugal_field(A):
    omega = 100.0
    expected = 3.0 * omega * np.pi / (2 * ellipk(np.sin(A / 2) ** 2))
    assert _free("circular", A, omega) == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("A", [0.1, 0.5, 0.9])
def test_epicycloidal_path_is_tautochronic(A):
    assert _free("epicycloidal", A) == pytest.approx(3.0 * 100.0, rel=1e-6)


@pytest.mark.parametrize("path", ["circular", "epicycloidal"])
def test_free_motion_conserves_energy(path):
    """Host free to turn (no spring, no damper, no engine torque) and an undamped pendulum:
    T = J w^2/2 + m (r^2 phi'^2 + 2 B w phi' + A w^2)/2 stays constant, with A and B written
    out here from the module docstring's paths (pivot radius R = n^2 r, vertex R0 = R + r),
    not taken from ``path_terms``: a wrong A or B in the equations of motion (say the
    epicycloid's A without its R0^2, whose slope A' is the same) breaks the balance."""
    model = host_with_pendulum(3.0, J=0.05, path=path, k=0.0, c=0.0)
    sc = tvaopt.Scenario.from_dict({"engine": {"mean": 0.0, "orders": [{"order": 3.0,
                                                                        "amplitude": 0.0}]}})
    p = model.resolve({})
    omega = 80.0
    rhs = NetworkRHS(model, encode(model, p), p, omega, sc, ["phi_p"])
    z0 = rhs.z0.copy()
    z0[1], z0[3] = 0.7, 5.0  # pendulum angle [rad] and rate [rad/s]
    sol = solve_ivp(lambda t, z: rhs(t, z)[0], (0, 0.4), z0, dense_output=True, **TIGHT)
    m, r, n = 2.0, 0.02, 3.0
    R = n * n * r
    R0 = R + r

    def energy(z):
        phi, w, dphi = z[1], omega + z[2], z[3]
        if path == "circular":
            A = R * R + r * r + 2 * R * r * np.cos(phi)
            B = r * r + R * r * np.cos(phi)
        else:
            A = R0 * R0 - n * n * r * r * phi * phi
            B = r * np.sqrt(R0 * R0 - n * n * (1 + n * n) * r * r * phi * phi)
        return 0.5 * 0.05 * w**2 + 0.5 * m * (r * r * dphi**2 + 2 * B * w * dphi + A * w**2)

    z = sol.sol(np.linspace(0, 0.4, 2001))
    e = np.array([energy(z[:, i]) for i in range(z.shape[1])])
    assert np.ptp(e) <= 1e-8 * e[0]
    assert np.ptp(z[2]) > 1e-3  # the host does exchange energy
    assert np.max(np.abs(z[1])) > 0.5  # a large swing: A and B far from their vertex values


@pytest.mark.parametrize(("solver", "options"), [
    ("ivp", TIGHT), ("compiled", {"rtol": 1e-11, "atol": 1e-13})])
@pytest.mark.parametrize(("amplitude", "rtol"), [(25.0, 1e-3), (2.5, 1e-5)])
@COMPILED_KERNELS
def test_small_amplitude_nonlinear_response_is_the_linear_one(solver, options, amplitude,
                                                              rtol):
    """Each integrating solver's own full pendulum equations tend to the linearised ones
    (assembled apart, matrices checked by hand above): the difference falls with the square
    of the pendulum's amplitude."""
    p = tvaopt.load_problem("dmf_cpva", speed=1000)
    sc = p.spec.scenario.with_(engine=tvaopt.model.EngineTorque(orders=(
        tvaopt.model.EngineOrder(amplitude=amplitude),)))
    params = p.decode(p.design_vector("nominal")[None])
    lin, _ = tvaopt.evaluate(p.model, params, [1000], ["std_Tg", "peak_phi_cpva"], scenario=sc)
    full, _ = tvaopt.evaluate(p.model, params, [1000], ["std_Tg", "peak_phi_cpva"], scenario=sc,
                              solver=solver, **options)
    assert lin["peak_phi_cpva"][0, 0] < 0.02 * amplitude / 25.0
    np.testing.assert_allclose(full["std_Tg"], lin["std_Tg"], rtol=rtol)
    np.testing.assert_allclose(full["peak_phi_cpva"], lin["peak_phi_cpva"], rtol=10 * rtol)


def test_campbell_shows_the_order_tuned_mode():
    p = tvaopt.load_problem("dmf_cpva", speed=1000)
    params = p.decode(p.design_vector("nominal")[None])
    speeds = np.array([600.0, 1500.0, 2000.0])
    modes = tvaopt.modal_analysis(p.model, params, speed_rpm=speeds)
    assert modes.undamped_hz.shape == (1, 3, 3)
    # one mode per speed lies within a few percent of the tuning order (3.05) line (near the
    # DMF's 56 Hz mode, at 1000-1100 rpm, the two modes veer apart: not tested there)
    ratio = modes.undamped_hz[0] / (speeds[:, None] / 60)
    near = np.abs(ratio / 3.05 - 1).min(axis=1)
    assert np.all(near < 0.05)
    with pytest.raises(InputError, match="speed_rpm"):
        tvaopt.modal_analysis(p.model, params)


@pytest.mark.parametrize(("change", "match"), [
    ({"r": 0.0}, r"pendulums.p.r = 0.0.*> 0"),
    ({"r": -0.02}, r"pendulums.p.r = -0.02.*> 0"),
    ({"order": None, "R": 0.0}, r"pendulums.p.R = 0.0.*> 0"),
    ({"order": 0.0}, r"pendulums.p.order = 0.0.*\(0, 20\]"),
    ({"order": 25.0}, r"pendulums.p.order = 25.0.*\(0, 20\]"),
    ({"on": "x"}, r"pendulums.p.on = 'x'.*one of h"),
    ({"path": "spiral"}, r"pendulums.p.path = 'spiral'"),
    ({"count": 2.5}, r"pendulums.p.count = 2.5.*integer >= 1"),
    ({"order": None}, r"exactly one of order or R"),
])
def test_bad_pendulums(change, match):
    pend = {"name": "p", "on": "h", "mass": 0.5, "order": 3.0, "r": 0.02, "c": 0.0}
    pend.update(change)
    pend = {k: v for k, v in pend.items() if v is not None}
    net = {"name": "host", "engine": "h", "inertias": [{"name": "h", "J": 1.0}],
           "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 1e4, "c": 1.0}],
           "pendulums": [pend]}
    with pytest.raises(InputError, match=match):
        from_dict(net)


@pytest.mark.parametrize("order", [1e-3, 0.5, 1.0, 20.0])
def test_pendulum_orders_anywhere_in_the_range_are_taken(order):
    """A tuning order anywhere in (0, 20], its ends and orders at or below 1 included (a
    pendulum tuned below the firing order is unusual, not wrong), is taken as given: the
    linearised network's pendulum stiffness is m (r n Omega)^2 for n = order (one pendulum,
    host at the engine speed)."""
    pend = {"name": "p", "on": "h", "mass": 0.5, "order": order, "r": 0.02, "c": 0.0}
    net = {"name": "host", "engine": "h", "inertias": [{"name": "h", "J": 1.0}],
           "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 1e4, "c": 1.0}],
           "pendulums": [pend]}
    model = from_dict(net)
    omega = 2 * np.pi * 1200.0 / 60
    s = model.assemble(model.resolve({}), np.array([omega]))
    assert s.K[0, 1, 1] == pytest.approx(0.5 * (0.02 * order * omega) ** 2, rel=1e-12)


def test_rotating_inertia_by_hand():
    """Jp + Js + the pendulums' mass at their vertex radius R0 = r (1 + n^2)."""
    p = tvaopt.load_problem("dmf_cpva", speed=1000)
    d = p.decode(p.design_vector("nominal")[None])
    q = p.model.resolve(d)
    R0 = q["r_p"] * (1 + q["n_p"] ** 2)
    expected = q["Jp"] + q["Js"] + q["N_p"] * q["m_p"] * R0**2
    assert q["N_p"] * q["m_p"] * R0**2 > 0.01  # the pendulums' share is not negligible
    np.testing.assert_allclose(p.model.rotating_inertia(d), expected, rtol=1e-14)


@COMPILED_KERNELS
def test_two_pendulum_sets_through_both_integrators():
    """Two sets of different mass, radius, order and path on one host: each integrator's
    own equations (the compiled right-hand side indexes every set's values)."""
    net = {"name": "two_sets", "engine": "h", "inertias": [{"name": "h", "J": 0.3}],
           "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 3.0e4, "c": 8.0}],
           "pendulums": [
               {"name": "a", "on": "h", "mass": 0.4, "order": 3.0, "r": 0.02, "c": 0.002,
                "count": 2, "path": "circular"},
               {"name": "b", "on": "h", "mass": 0.15, "order": 2.2, "r": 0.035, "c": 0.01,
                "count": 3, "path": "epicycloidal"}]}
    model = from_dict(net)
    ms = ["std_Tg", "ptp_Tg", "std_phi_a", "ptp_phi_a", "std_phi_b", "ptp_phi_b"]
    speeds = [800.0, 1500.0]
    iv, _ = tvaopt.evaluate(model, {}, speeds, ms, solver="ivp", **TIGHT)
    co, _ = tvaopt.evaluate(model, {}, speeds, ms, solver="compiled", rtol=1e-11, atol=1e-13)
    assert np.min(iv["ptp_phi_b"]) > 0.01  # the second set swings
    for m in ms:
        np.testing.assert_allclose(co[m], iv[m], rtol=1e-6, err_msg=m)


@pytest.mark.parametrize("path", ["circular", "epicycloidal"])
def test_path_slopes_are_the_derivatives_of_the_path_terms(path):
    """A' and B' of every path against central differences of A and B in phi (the
    equations of motion use both: a wrong slope is a wrong Coriolis-like term)."""
    from tvaopt.model.pendulums import PATH_IDS
    pid = PATH_IDS[path]
    for r, order, phi in ((0.03, 3.0, 0.2), (0.05, 1.5, -0.35), (0.02, 6.0, 0.05)):
        h = 1e-6
        _, da, _, db = path_terms(pid, phi, r, order)
        ap, _, bp, _ = path_terms(pid, phi + h, r, order)
        am, _, bm, _ = path_terms(pid, phi - h, r, order)
        assert da == pytest.approx((ap - am) / (2 * h), rel=1e-6, abs=1e-12)
        assert db == pytest.approx((bp - bm) / (2 * h), rel=1e-6, abs=1e-12)


def geared_host_with_pendulum() -> tvaopt.model.Drivetrain:
    """Engine inertia e, a gear stage of speed ratio 2.5 (omega_e / omega_h), host inertia h
    with a pendulum tuned to 3 orders of h's own speed, then the drive."""
    return from_dict({
        "name": "geared", "engine": "e",
        "inertias": [{"name": "e", "J": 0.6}, {"name": "h", "J": 1.5}],
        "couplings": [{"name": "Tgear", "between": ["e", "h"], "k": 6.0e4, "c": 20.0,
                       "ratio": 2.5},
                      {"name": "Tg", "between": ["h", "drive"], "k": 3.0e4, "c": 10.0}],
        "pendulums": [{"name": "p", "on": "h", "mass": 0.5, "order": 3.0, "r": 0.02,
                       "c": 0.01, "count": 4}]})


@pytest.mark.parametrize(("solver", "options"), [
    ("ivp", TIGHT), ("compiled", {"rtol": 1e-11, "atol": 1e-13})])
@COMPILED_KERNELS
def test_pendulum_behind_a_gear_stage_turns_at_its_hosts_speed(solver, options):
    """The host turns at omega / 2.5: the pendulum's centrifugal field (and its tuning, in
    orders of the host's speed) follows the host, not the engine. At small amplitude each
    integrating solver's full equations equal the linearised network of the exact solver
    (whose stiffness m (r n s_h Omega)^2 the by-hand test above checks for s_h = 1)."""
    model = geared_host_with_pendulum()
    sc = tvaopt.Scenario.from_dict({"engine": {"mean": 300.0, "orders": [
        {"order": 7.5, "amplitude": 2.5}]}, "t_end": 0.4})  # 3 orders of the host's speed
    lin, _ = tvaopt.evaluate(model, {}, [1300.0], ["std_Tg", "std_phi_p"], scenario=sc)
    full, _ = tvaopt.evaluate(model, {}, [1300.0], ["std_Tg", "std_phi_p"], scenario=sc,
                              solver=solver, **options)
    np.testing.assert_allclose(full["std_Tg"], lin["std_Tg"], rtol=1e-5)
    np.testing.assert_allclose(full["std_phi_p"], lin["std_phi_p"], rtol=1e-4)
    w_h = 2 * np.pi * 1300.0 / 60 / 2.5
    s = model.assemble({}, np.array([2 * np.pi * 1300.0 / 60]))
    m, r, n = 4 * 0.5, 0.02, 3.0
    assert s.K[0, 2, 2] == pytest.approx(m * (r * n * w_h) ** 2, rel=1e-12)


def test_rotating_inertia_of_a_geared_host_and_its_pendulum_by_hand():
    """Behind the gear stage everything turns at omega / 2.5, so the host and its pendulums'
    mass at the vertex radius R0 = r (1 + n^2) count with 1 / 2.5^2 (the kinetic energy of
    steady rotation at the engine speed; the network's numbers written out)."""
    R0 = 0.02 * (1 + 3.0**2)
    expected = 0.6 + (1.5 + 4 * 0.5 * R0**2) / 2.5**2
    got = geared_host_with_pendulum().rotating_inertia({})
    np.testing.assert_allclose(got, expected, rtol=1e-14)


@pytest.mark.parametrize("solver", ["exact", "ivp"])
def test_simulated_absolute_motion_of_a_geared_host_and_its_pendulum(solver):
    """``simulate``'s absolute angles and rates: each inertia turns at its own steady speed
    (the engine's omega, the host's omega / 2.5 behind the gear stage) plus its oscillation,
    and a pendulum's angle is relative to its host, so it adds no steady rotation."""
    r = tvaopt.simulate(geared_host_with_pendulum(), {}, 1300.0, solver=solver)
    w = 2 * np.pi * 1300.0 / 60
    assert r.inertia_names == ["e", "h", "p"]
    steady = np.array([w, w / 2.5, 0.0])  # [rad/s], written out from the network above
    np.testing.assert_allclose(r.rates - r.v, np.repeat(steady[:, None], r.t.size, 1),
                               rtol=1e-15)
    np.testing.assert_allclose(r.angles - r.x, steady[:, None] * r.t, rtol=1e-15, atol=0)


def _pivot_net(R: object, r: object = 0.02) -> dict:
    return {"name": "host", "engine": "h", "inertias": [{"name": "h", "J": 1.0}],
            "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 1e4, "c": 1.0}],
            "pendulums": [{"name": "p", "on": "h", "mass": 0.5, "R": R, "r": r, "c": 0.0}]}


def test_an_order_given_by_the_pivot_radius_is_capped_like_a_given_order():
    """With R instead of an order the tuning order is sqrt(R / r): R = 400 r (order 20, the
    cap) is taken and gives the pendulum stiffness m (r n Omega)^2 with n = 20; R a hair
    above it is refused naming R, the order it gives and the range, as an order of 20.01
    would be."""
    omega = 2 * np.pi * 1200.0 / 60
    model = from_dict(_pivot_net("Rp"))
    s = model.assemble(model.resolve({"Rp": 400 * 0.02}), np.array([omega]))
    assert s.K[0, 1, 1] == pytest.approx(0.5 * (0.02 * 20.0 * omega) ** 2, rel=1e-12)
    with pytest.raises(InputError, match=r"Rp = 8\.01 .*order sqrt\(R / r\) = 20\.01.*"
                                         r"\(0, 20\]"):
        model.resolve({"Rp": np.array([1.0, 8.01])})


def test_a_name_shared_by_an_inertia_and_an_order_keeps_the_order_cap():
    """A parameter read as an inertia (> 0) and as a tuning order ((0, 20]) takes the
    stricter check, whichever element reads it first."""
    net = {"name": "shared", "engine": "h", "inertias": [{"name": "h", "J": "x"}],
           "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 1e4, "c": 1.0}],
           "pendulums": [{"name": "p", "on": "h", "mass": 0.5, "order": "x", "r": 0.02,
                          "c": 0.0}]}
    model = from_dict(net)
    assert model.checks["x"] == "order"
    model.resolve({"x": 20.0})
    with pytest.raises(InputError, match=r"x = 25\.0 .*a tuning order in \(0, 20\]"):
        model.resolve({"x": 25.0})


def test_a_pendulum_given_by_its_inertia_or_pivot_radius_is_the_one_given_by_mass_and_order():
    """The schema's alternatives: ``inertia`` = m r^2 [kg m^2] for ``mass``, ``R`` = n^2 r
    [m] for ``order``; the four combinations assemble the same linearised network (the
    pendulum's stiffness m (r n Omega)^2, its vertex radius R0 = r (1 + n^2) in the
    rotating inertia) and the same response."""
    m, r, n = 0.6, 0.0167, 3.1
    base = {"name": "p", "on": "h", "r": r, "c": 0.01, "count": 4}
    given = {"mass": {"mass": m}, "inertia": {"inertia": m * r**2},
             "order": {"order": n}, "R": {"R": n**2 * r}}
    omega = np.array([2 * np.pi * 1300.0 / 60])
    out = {}
    for a in ("mass", "inertia"):
        for b in ("order", "R"):
            net = {"name": "host", "engine": "h", "inertias": [{"name": "h", "J": 1.2}],
                   "couplings": [{"name": "Tg", "between": ["h", "drive"], "k": 2e4,
                                  "c": 1.0}],
                   "pendulums": [{**base, **given[a], **given[b]}]}
            model = from_dict(net)
            q = model.resolve({})
            s = model.assemble(q, omega)
            out[a, b] = (s.M[0], s.K[0], model.rotating_inertia(q),
                         tvaopt.evaluate(model, {}, [1300.0], ["std_Tg"])[0]["std_Tg"])
    M0, K0, J0, std0 = out["mass", "order"]
    assert K0[1, 1] == pytest.approx(4 * m * (r * n * omega[0]) ** 2, rel=1e-12)
    assert J0[0] == pytest.approx(1.2 + 4 * m * (r * (1 + n**2)) ** 2, rel=1e-12)
    for key, (M, K, J, std) in out.items():
        np.testing.assert_allclose(M, M0, rtol=1e-12, err_msg=str(key))
        np.testing.assert_allclose(K, K0, rtol=1e-12, err_msg=str(key))
        np.testing.assert_allclose(J, J0, rtol=1e-12, err_msg=str(key))
        np.testing.assert_allclose(std, std0, rtol=1e-10, err_msg=str(key))
