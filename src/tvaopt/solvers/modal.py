"""Modal analysis: natural frequencies, damping ratios and mode shapes.

The kinematic load drive is a fixed end in the coordinates relative to its mean rotation, so
the modes are those of the network clamped at the drive; a network with a road load instead
keeps its rigid-body mode (undamped frequency 0). Pendulums enter linearised, with a stiffness
that grows with the square of the speed, so their modes depend on the engine speed (a Campbell
diagram shows the order-tuned line).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from tvaopt.errors import InputError
from tvaopt.model.excitation import check_speeds, rpm_to_rad_s
from tvaopt.model.network import Drivetrain, LinearSystem
from tvaopt.solvers.exact import eigen


@dataclass(frozen=True)
class ModalResult:
    """Modes of a batch of B designs with n inertias, sorted by frequency.

    Attributes
    ----------
    undamped_hz : ndarray (B, n)
        Undamped natural frequencies [Hz], :math:`\\det(\\mathbf K - \\omega^2 \\mathbf M) = 0`.
    undamped_shapes : ndarray (B, n, n)
        Mass-normalised undamped mode shapes, one per column.
    damped_hz : ndarray (B, n)
        Damped natural frequencies :math:`|\\mathrm{Im}\\,\\lambda|/2\\pi` [Hz] (0 for an
        overdamped mode) of the n modes with :math:`\\mathrm{Im}\\,\\lambda \\ge 0`.
    damping_ratio : ndarray (B, n)
        :math:`\\zeta = -\\mathrm{Re}\\,\\lambda / |\\lambda|` [-].
    eigenvalues : ndarray (B, n), complex
        The selected state-space eigenvalues [1/s].
    damped_shapes : ndarray (B, n, n), complex
        Angle part of the state-space eigenvectors, each column scaled to unit max modulus.
    inertia_names : list of str
        Degrees of freedom (inertias, then pendulums): order of the rows of the shapes.
    speed_rpm : ndarray (S,) or None
        Engine speeds [rpm] when the analysis was made per speed: then every array has a
        speed axis after the design axis, e.g. ``undamped_hz`` (B, S, n).
    """

    undamped_hz: np.ndarray
    undamped_shapes: np.ndarray
    damped_hz: np.ndarray
    damping_ratio: np.ndarray
    eigenvalues: np.ndarray
    damped_shapes: np.ndarray
    inertia_names: list[str]
    speed_rpm: np.ndarray | None = None


def _select_modes(lam: np.ndarray, n: int) -> np.ndarray:
    """Indices of one eigenvalue per mode: each underdamped mode by its upper half-plane root,
    and as many of the slowest real roots as there are overdamped modes.

    The eigenvalues of a real state matrix come from LAPACK as exact conjugate pairs or with
    an imaginary part of exactly 0, so a pair is one mode however small its imaginary part
    (a mode at critical damping, split by rounding, is one mode with a damping ratio of 1 to
    rounding), never two real roots that could both be taken for two modes."""
    upper = np.flatnonzero(lam.imag > 0)
    real = np.flatnonzero(lam.imag == 0)
    n_real_modes = n - upper.size
    real = real[np.argsort(np.abs(lam[real]), kind="stable")][:n_real_modes]
    return np.concatenate([upper, real])


def modal_analysis(model: Drivetrain, params: Mapping[str, Any],
                   speed_rpm: Any = None) -> ModalResult:
    """Modes of ``model`` for a batch of designs ``params`` (see :class:`ModalResult`).

    Nonlinear couplings are linearised (their ``k``, ``c``), pendulums about their vertex.

    Parameters
    ----------
    speed_rpm : float or array (S,), optional
        Engine speeds [rpm]; required for speed-dependent networks (pendulums). With it the
        result has a speed axis.
    """
    resolved = model.resolve(params)  # validates every name and value
    lin = model.linearised()
    if model.speed_dependent and speed_rpm is None:
        raise InputError("speed_rpm", None, "engine speeds [rpm]: the modes of a network with "
                         "pendulums depend on the speed", where=f"model {model.name}")
    speeds = None if speed_rpm is None else check_speeds(speed_rpm, "speed_rpm")
    omega = None if speeds is None else rpm_to_rad_s(speeds)
    system = lin.assemble({k: resolved[k] for k in lin.parameter_names}, omega)
    if speeds is not None and not model.speed_dependent:  # same modes at every speed
        system = _repeat_rows(system, speeds.size)
    R, n = system.batch, system.dof
    und_hz = np.empty((R, n))
    und_shapes = np.empty((R, n, n))
    for b in range(R):
        w2, vec = scipy.linalg.eigh(system.K[b], system.M[b])
        und_hz[b] = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
        und_shapes[b] = vec
    lam, V, _, ok = eigen(system)
    sel = np.stack([_select_modes(lam[b], n) for b in range(R)])
    lam_s = np.take_along_axis(lam, sel, axis=1)
    shapes = np.take_along_axis(V[:, :n, :], sel[:, None, :], axis=2)
    scale = np.max(np.abs(shapes), axis=1, keepdims=True)
    shapes = shapes / np.where(scale > 0, scale, 1.0)
    shapes[~ok] = np.nan  # a defective eigenbasis has no mode shapes
    damped = np.abs(lam_s.imag) / (2 * np.pi)
    zeta = -lam_s.real / np.maximum(np.abs(lam_s), 1e-300)
    idx = np.argsort(np.abs(lam_s), axis=1)
    arrays = [und_hz, und_shapes, np.take_along_axis(damped, idx, 1),
              np.take_along_axis(zeta, idx, 1), np.take_along_axis(lam_s, idx, 1),
              np.take_along_axis(shapes, idx[:, None, :], 2)]
    if speeds is not None:
        arrays = [a.reshape(-1, speeds.size, *a.shape[1:]) for a in arrays]
    return ModalResult(*arrays, inertia_names=model.dof_names, speed_rpm=speeds)


def _repeat_rows(system: LinearSystem, times: int) -> LinearSystem:
    """The same system with each row repeated ``times`` (design x speed rows)."""
    fields = {f.name: getattr(system, f.name) for f in dataclasses.fields(system)}
    for k, v in fields.items():
        if isinstance(v, np.ndarray) and k != "engine":
            fields[k] = np.repeat(v, times, axis=0)
    fields["output_rows"] = lambda rows: tuple(np.repeat(a, times, axis=0)
                                               for a in system.outputs(rows))
    return LinearSystem(**fields)
