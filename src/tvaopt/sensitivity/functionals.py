"""The paper's sets of functionals for the GSA (objective functions of problem GSA, Eq. 11).

Each set is a tuple of measure names (:mod:`tvaopt.measures`), in the paper's F1, F2, ...
order, so that column ``j`` of an analysis of the set is the paper's :math:`F_{j+1}`.

=====================  ==========================================  ======================
constant               functionals                                 paper
=====================  ==========================================  ======================
``DMF_FUNCTIONALS``    std and ptp of Tg, Tf, twist                Eqs. 26-27, Figs. 4-6
``TMD_FUNCTIONALS``    std and ptp of Tg, Tf, twist, Tf0           Eqs. 35-36, Figs. 10-11
``RANGE_FUNCTIONALS``  speed integrals of std Tg, std Tf           Eq. 44, Figs. 15, 17
=====================  ==========================================  ======================

``twist`` is the DMF twist :math:`\\varphi_p - \\varphi_s` [rad]; the torques are in [N m].
For the range problems (``dmf_range``, ``dmf_tmd_range``) ``problem.measure`` already returns
the speed integral (Eq. 44, [N m rpm]), so ``RANGE_FUNCTIONALS`` are the per-speed names.
"""

from __future__ import annotations

__all__ = ["DMF_FUNCTIONALS", "RANGE_FUNCTIONALS", "TMD_FUNCTIONALS"]

#: Eqs. 26-27: F1 = std Tg, F2 = std Tf, F3 = std twist, F4 = ptp Tg, F5 = ptp Tf,
#: F6 = ptp twist (DMF, Figs. 4-6).
DMF_FUNCTIONALS: tuple[str, ...] = (
    "std_Tg", "std_Tf", "std_twist", "ptp_Tg", "ptp_Tf", "ptp_twist",
)
#: Eqs. 35-36: F1..F4 = std of Tg, Tf, twist, Tf0 (the TMD coupling torque, Eq. 38);
#: F5..F8 = ptp of the same (DMF with TMD, Figs. 10-11).
TMD_FUNCTIONALS: tuple[str, ...] = (
    "std_Tg", "std_Tf", "std_twist", "std_Tf0", "ptp_Tg", "ptp_Tf", "ptp_twist", "ptp_Tf0",
)
#: Eq. 44: F1 = integral of std Tg, F2 = integral of std Tf over 600-2000 rpm (Figs. 15, 17).
RANGE_FUNCTIONALS: tuple[str, ...] = ("std_Tg", "std_Tf")
