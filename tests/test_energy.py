"""Energy balance of the ivp response: work in minus dissipated equals the change of energy."""

from __future__ import annotations

import numpy as np
from scipy.integrate import simpson

from tvaopt.model import LoadDrive, dmf_tmd
from tvaopt.scenario import Scenario
from tvaopt.solvers import simulate


def test_energy_balance_on_ivp_output():
    model = dmf_tmd()
    p = {"k1": 11000.0, "c1": 40.0, "Jp": 2.0, "Js": 0.6, "k0": 9000.0, "J0": 0.15,
         "c0": 0.5, "kv": 1e5, "cv": 0.1}
    sc = Scenario(drive=LoadDrive(amplitude=1e-4, phase=0.2), t_end=0.3)
    speed = 1100.0
    t = np.linspace(0.0, sc.t_end, 60001)
    r = simulate(model, p, speed, scenario=sc, solver="ivp", t=t, method="DOP853",
                 rtol=1e-11, atol=1e-12)
    w = 2 * np.pi * speed / 60
    phi, rate = r.angles, r.rates  # absolute
    ip, is_, it = (r.inertia_names.index(n) for n in ("p", "s", "t"))
    dphi, drate = sc.drive.oscillation(t, w)
    phi_v, rate_v = w * t + dphi, w + drate
    Te = sc.engine.torque(t, w)
    Tg = r["Tg"]
    # power in: engine on the primary; the drive end takes Tg from the shaft
    p_in = Te * rate[ip] - Tg * rate_v
    tw = {"Tf": (phi[ip] - phi[is_], rate[ip] - rate[is_], p["k1"], p["c1"]),
          "Tf0": (phi[it] - phi[is_], rate[it] - rate[is_], p["k0"], p["c0"]),
          "Tg": (phi[is_] - phi_v, rate[is_] - rate_v, p["kv"], p["cv"])}
    p_diss = sum(c * dr**2 for _, dr, _, c in tw.values())
    J = np.array([p["Jp"], p["Js"], p["J0"]])
    idx = [ip, is_, it]
    e_kin = 0.5 * np.sum(J[:, None] * rate[idx] ** 2, axis=0)
    e_pot = sum(0.5 * k * th**2 for th, _, k, _ in tw.values())
    energy = e_kin + e_pot
    work = simpson(p_in - p_diss, x=t)
    change = energy[-1] - energy[0]
    dissipated = simpson(p_diss, x=t)
    # the residual is judged against the dissipated energy, the smallest term (about 2.7 J
    # against 1.2e4 J of transmitted work): dropping dissipation would break this by 1e6x
    assert dissipated > 1.0
    assert abs(work - change) < 1e-5 * dissipated
