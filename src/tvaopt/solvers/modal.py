"""Modal analysis: natural frequencies, damping ratios and mode shapes.

The kinematic load drive is a fixed end in the coordinates relative to its mean rotation, so
the modes are those of the chain clamped at the drive.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from tvaopt.model.network import Drivetrain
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
        Order of the rows of the shapes.
    """

    undamped_hz: np.ndarray
    undamped_shapes: np.ndarray
    damped_hz: np.ndarray
    damping_ratio: np.ndarray
    eigenvalues: np.ndarray
    damped_shapes: np.ndarray
    inertia_names: list[str]


def _select_modes(lam: np.ndarray, n: int) -> np.ndarray:
    """Indices of one eigenvalue per mode: each underdamped mode by its upper half-plane root,
    each overdamped mode (two real roots) by the slower root, slowest modes first."""
    scale = max(float(np.max(np.abs(lam))), 1.0)
    upper = np.flatnonzero(lam.imag > 1e-9 * scale)
    real = np.flatnonzero(np.abs(lam.imag) <= 1e-9 * scale)
    n_real_modes = n - upper.size
    real = real[np.argsort(np.abs(lam[real]))][:n_real_modes]
    return np.concatenate([upper, real])


def modal_analysis(model: Drivetrain, params: Mapping[str, Any]) -> ModalResult:
    """Modes of ``model`` for a batch of designs ``params`` (see :class:`ModalResult`).

    Nonlinear couplings are linearised (their ``k``, ``c``).
    """
    resolved = model.resolve(params)  # validates every name and value
    lin = model.linearised()
    system = lin.assemble({k: resolved[k] for k in lin.parameter_names})
    B, n = system.batch, system.dof
    und_hz = np.empty((B, n))
    und_shapes = np.empty((B, n, n))
    for b in range(B):
        w2, vec = scipy.linalg.eigh(system.K[b], system.M[b])
        und_hz[b] = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
        und_shapes[b] = vec
    lam, V, _, ok = eigen(system)
    sel = np.stack([_select_modes(lam[b], n) for b in range(B)])
    lam_s = np.take_along_axis(lam, sel, axis=1)
    shapes = np.take_along_axis(V[:, :n, :], sel[:, None, :], axis=2)
    scale = np.max(np.abs(shapes), axis=1, keepdims=True)
    shapes = shapes / np.where(scale > 0, scale, 1.0)
    shapes[~ok] = np.nan  # a defective eigenbasis has no mode shapes
    damped = np.abs(lam_s.imag) / (2 * np.pi)
    zeta = -lam_s.real / np.abs(lam_s)
    idx = np.argsort(np.abs(lam_s), axis=1)
    return ModalResult(
        undamped_hz=und_hz, undamped_shapes=und_shapes,
        damped_hz=np.take_along_axis(damped, idx, 1),
        damping_ratio=np.take_along_axis(zeta, idx, 1),
        eigenvalues=np.take_along_axis(lam_s, idx, 1),
        damped_shapes=np.take_along_axis(shapes, idx[:, None, :], 2),
        inertia_names=model.inertia_names,
    )
