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


def modal_analysis(model: Drivetrain, params: Mapping[str, Any]) -> ModalResult:
    """Modes of ``model`` for a batch of designs ``params`` (see :class:`ModalResult`)."""
    system = model.linearised().assemble(
        {k: v for k, v in params.items() if k in model.linearised().parameter_names})
    B, n = system.batch, system.dof
    und_hz = np.empty((B, n))
    und_shapes = np.empty((B, n, n))
    for b in range(B):
        w2, vec = scipy.linalg.eigh(system.K[b], system.M[b])
        und_hz[b] = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
        und_shapes[b] = vec
    lam, V, _, _ = eigen(system)
    # one eigenvalue per mode: the upper half-plane ones, and for overdamped (real) pairs the
    # slower of each pair, ordered by |lambda|
    order = np.argsort(np.where(lam.imag < -1e-9 * np.abs(lam), np.inf, np.abs(lam)), axis=1)
    sel = order[:, :n]
    lam_s = np.take_along_axis(lam, sel, axis=1)
    shapes = np.take_along_axis(V[:, :n, :], sel[:, None, :], axis=2)
    scale = np.max(np.abs(shapes), axis=1, keepdims=True)
    shapes = shapes / np.where(scale > 0, scale, 1.0)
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
