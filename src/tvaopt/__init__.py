"""tvaopt: design optimisation of torsional vibration absorbers in drivetrains.

After V. Berbyuk, "Design Optimization of Torsional Vibration Absorbers for Heavy-Duty Truck
Drivetrain Systems", Vibration 2019, 2(3), 240-264. Equation and table numbers in the
docstrings are the paper's.
"""

from __future__ import annotations

from tvaopt.errors import InputError, SimulationError, TvaoptError
from tvaopt.model import MODELS, dmf, dmf_tmd, get_model, tmf
from tvaopt.problems import load_problem
from tvaopt.scenario import Scenario
from tvaopt.solvers import evaluate, modal_analysis, simulate

__version__ = "0.1.0"

__all__ = [
    "MODELS", "InputError", "Scenario", "SimulationError", "TvaoptError", "__version__",
    "dmf", "dmf_tmd", "evaluate", "get_model", "load_problem", "modal_analysis", "simulate",
    "tmf",
]
