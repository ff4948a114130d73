"""tvaopt: design optimisation of torsional vibration absorbers in drivetrains.

After V. Berbyuk, "Design Optimization of Torsional Vibration Absorbers for Heavy-Duty Truck
Drivetrain Systems", Vibration 2019, 2(3), 240-264. Equation and table numbers in the
docstrings are the paper's.
"""

from __future__ import annotations

__version__ = "0.1.0"
