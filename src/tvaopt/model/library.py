"""The absorber models: each is a few lines on the generic network of :mod:`.network`.

Register a new absorber in :data:`MODELS` (an explicit literal registry, no scanning).
"""

from __future__ import annotations

from collections.abc import Callable

from tvaopt.errors import unknown_name
from tvaopt.model.couplings import DRIVE, Coupling, TwoStageCoupling
from tvaopt.model.network import Drivetrain, Inertia

LOAD_DEFAULTS = {"kv": 1.0e5, "cv": 0.1}
"""Load transmission system of Eq. 22: :math:`k_v` [N m/rad], :math:`c_v` [N m s/rad]."""


def dmf() -> Drivetrain:
    """Dual mass flywheel (Eqs. 17-19): primary ``p`` -(k1, c1)- secondary ``s`` -(kv, cv)- drive.

    Signals: ``Tf`` (Eq. 17), ``Tg`` (Eq. 22), ``twist`` = :math:`\\varphi_p - \\varphi_s`.
    """
    return Drivetrain(
        name="dmf",
        inertias=(Inertia("p", "Jp"), Inertia("s", "Js")),
        couplings=(Coupling("Tf", "p", "s", "k1", "c1"), Coupling("Tg", "s", DRIVE, "kv", "cv")),
        engine_on="p",
        defaults=LOAD_DEFAULTS,
        aliases={"twist": "twist_Tf"},
    )


def dmf_tmd() -> Drivetrain:
    """DMF with a tuned mass damper ``t`` on the secondary flywheel (Eqs. 31-33, 38).

    Signals: ``Tf``, ``Tg``, ``Tf0`` = :math:`k_0(\\varphi_0-\\varphi_s)+c_0(\\dot\\varphi_0-
    \\dot\\varphi_s)` (Eq. 38), ``twist``.
    """
    base = dmf()
    return Drivetrain(
        name="dmf_tmd",
        inertias=(*base.inertias, Inertia("t", "J0")),
        couplings=(*base.couplings, Coupling("Tf0", "t", "s", "k0", "c0")),
        engine_on="p",
        defaults=LOAD_DEFAULTS,
        aliases=base.aliases,
    )


def tmf() -> Drivetrain:
    """Triple mass flywheel: ``p`` -(k1, c1)- intermediate ``m`` -(k2, c2)- ``s`` -(kv, cv)- drive.

    Not in the paper; shows that a new absorber is a short definition. ``twist`` is the total
    :math:`\\varphi_p - \\varphi_m` of the first stage; ``twist_T2`` the second.
    """
    return Drivetrain(
        name="tmf",
        inertias=(Inertia("p", "Jp"), Inertia("m", "Jm"), Inertia("s", "Js")),
        couplings=(Coupling("Tf", "p", "m", "k1", "c1"), Coupling("T2", "m", "s", "k2", "c2"),
                   Coupling("Tg", "s", DRIVE, "kv", "cv")),
        engine_on="p",
        defaults=LOAD_DEFAULTS,
        aliases={"twist": "twist_Tf"},
    )


def dmf_two_stage() -> Drivetrain:
    """DMF with a two-stage (piecewise linear) arc spring: stiffness ``k1`` up to a twist of
    ``theta1`` [rad], ``k2`` beyond (:class:`~tvaopt.model.couplings.TwoStageCoupling`).

    Nonlinear: the ``ivp`` solver only. The paper names nonlinear DMFs as future work.
    """
    base = dmf()
    return Drivetrain(
        name="dmf_two_stage",
        inertias=base.inertias,
        couplings=(TwoStageCoupling("Tf", "p", "s", "k1", "c1", k2="k2", theta1="theta1"),
                   base.couplings[1]),
        engine_on="p",
        defaults=LOAD_DEFAULTS,
        aliases=base.aliases,
    )


MODELS: dict[str, Callable[[], Drivetrain]] = {
    "dmf": dmf, "dmf_tmd": dmf_tmd, "tmf": tmf, "dmf_two_stage": dmf_two_stage}


def get_model(name: str) -> Drivetrain:
    """Build a registered model by name."""
    if name not in MODELS:
        raise unknown_name("model", name, MODELS)
    return MODELS[name]()
