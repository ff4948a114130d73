"""Physics only: inertias, couplings, excitation, assembly (paper Eq. 2). No solvers, no I/O."""

from tvaopt.model.couplings import DRIVE, Coupling, TwoStageCoupling
from tvaopt.model.excitation import EngineOrder, EngineTorque, LoadDrive, rpm_to_rad_s
from tvaopt.model.library import MODELS, dmf, dmf_tmd, dmf_two_stage, get_model, tmf
from tvaopt.model.network import Drivetrain, Inertia, LinearSystem

__all__ = [
    "DRIVE", "MODELS", "Coupling", "Drivetrain", "EngineOrder", "EngineTorque", "Inertia",
    "LinearSystem", "LoadDrive", "TwoStageCoupling", "dmf", "dmf_tmd", "dmf_two_stage",
    "get_model",
    "rpm_to_rad_s", "tmf",
]
