"""The operating scenario: loads, response type and observation window.

The paper does not state its time span or initial state. Measured here: starting at static
equilibrium at the mean speed (every inertia spinning at :math:`\\omega_v`, every spring
pre-twisted by the mean torque it carries) and observing :math:`t \\in [0, 0.6]` s reproduces
Table 2 within 20% in every entry, while the periodic steady state does not (it lacks the
start-up transient). So two responses:

``"transient"``
    That start, measures over the window :math:`[t_{start}, t_{end}]` (default [0, 0.6] s).
``"steady"``
    The periodic steady state (frequency response only).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from tvaopt._validate import as_finite_array, check_choice, check_positive
from tvaopt.errors import InputError, pop_options
from tvaopt.model.excitation import EngineOrder, EngineTorque, LoadDrive

RESPONSES = ("transient", "steady")


@dataclass(frozen=True)
class Scenario:
    """Operating scenario (paper Eqs. 1, 6, 21-24) and observation window.

    Parameters
    ----------
    engine : EngineTorque
        Engine torque (default: :math:`T_m = 300` N m, 3rd order, 500 N m).
    drive : LoadDrive
        Kinematic load drive (default: at engine speed, no oscillation).
    response : {"transient", "steady"}
        See the module docstring.
    t_start, t_end : float
        Observation window [s] of the transient response (default 0 and 0.6).
    sample_rate : float
        Rate [Hz] of the uniform grid for time series, and the coarsest grid for locating
        extrema: the search grid is refined to 16 points per period of the fastest mode or
        forcing present, and the extrema are then refined in continuous time (Newton), so
        peak-to-peak values do not depend on it. Default 2000 Hz; ``tests/test_measures.py``
        shows ptp at 500 Hz, 2 kHz and 50 kHz agree to 1e-10.
    """

    engine: EngineTorque = field(default_factory=EngineTorque)
    drive: LoadDrive = field(default_factory=LoadDrive)
    response: str = "transient"
    t_start: float = 0.0
    t_end: float = 0.6
    sample_rate: float = 2000.0

    def __post_init__(self) -> None:
        check_choice(self.response, "response", RESPONSES)
        check_positive(self.t_end, "t_end")
        t0 = float(as_finite_array(self.t_start, "t_start"))
        if t0 < 0 or t0 >= self.t_end:
            raise InputError("t_start", t0, f"0 <= t_start < t_end = {self.t_end}")
        check_positive(self.sample_rate, "sample_rate")

    @property
    def duration(self) -> float:
        """Length of the observation window [s]."""
        return self.t_end - self.t_start

    def time_grid(self) -> np.ndarray:
        """The default output times [s]: uniform at :attr:`sample_rate` over ``[0, t_end]``."""
        return np.linspace(0.0, self.t_end, round(self.t_end * self.sample_rate) + 1)

    def with_(self, **changes: Any) -> Scenario:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (for metadata and configs)."""
        d = asdict(self)
        d["engine"]["orders"] = [dict(o) for o in d["engine"]["orders"]]
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, where: str = "scenario") -> Scenario:
        """Build from plain data, rejecting unknown keys.

        ``engine = {mean, orders = [{order, amplitude, phase}]}``, ``drive = {amplitude,
        frequency_ratio, phase}``, and the scalar fields of this class.
        """
        try:
            return cls._from_dict(data, where)
        except InputError as exc:
            if exc.where is not None:
                raise
            raise InputError(exc.field, exc.value, exc.allowed, where=where) from None

    @classmethod
    def _from_dict(cls, data: Mapping[str, Any], where: str) -> Scenario:
        data = dict(data)
        pop_options(data, ("engine", "drive", "response", "t_start", "t_end", "sample_rate"),
                    where=where)
        kwargs: dict[str, Any] = {k: v for k, v in data.items() if k not in ("engine", "drive")}
        for key in ("engine", "drive"):
            if key in data and not isinstance(data[key], Mapping):
                raise InputError(key, data[key], f"a table [{where}.{key}]", where=where)
        if "engine" in data:
            eng = dict(data["engine"])
            pop_options(eng, ("mean", "orders"), where=f"{where}.engine")
            orders = eng.pop("orders", None)
            if orders is not None:
                if not isinstance(orders, list | tuple) or not orders:
                    raise InputError("orders", orders, "a non-empty list of {order, amplitude, "
                                     "phase} tables", where=f"{where}.engine")
                built = []
                for o in orders:
                    if not isinstance(o, Mapping):
                        raise InputError("orders", o, "a table {order, amplitude, phase}",
                                         where=f"{where}.engine")
                    pop_options(dict(o), ("order", "amplitude", "phase"),
                                where=f"{where}.engine.orders")
                    built.append(EngineOrder(**o))
                eng["orders"] = tuple(built)
            kwargs["engine"] = EngineTorque(**eng)
        if "drive" in data:
            drv = dict(data["drive"])
            pop_options(drv, ("amplitude", "frequency_ratio", "phase"), where=f"{where}.drive")
            kwargs["drive"] = LoadDrive(**drv)
        if "response" in kwargs and not isinstance(kwargs["response"], str):
            raise InputError("response", kwargs["response"], "one of " + ", ".join(RESPONSES),
                             where=where)
        return cls(**kwargs)
