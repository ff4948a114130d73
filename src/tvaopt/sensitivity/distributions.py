"""Input distributions of a sensitivity problem and their Gauss quadrature rules.

The MDR method (paper Eq. 9) needs, for every input :math:`d_k`, an :math:`N`-point Gauss rule
for the expectation under the input's probability density,

.. math::

    E[g(d_k)] \\approx \\sum_{l=1}^{N} w_{kl}\\, g(d_{kl}), \\qquad \\sum_l w_{kl} = 1,

exact for polynomials :math:`g` of degree :math:`\\le 2N - 1`. The parametrisations are SALib's
(``bounds`` row of the problem dict), so one problem dict serves both MDR and SALib's Sobol
sampler:

=============  =================================  ============================================
``dists``      ``bounds`` row                     Gauss rule
=============  =================================  ============================================
``norm``       ``[mean, sd]``                     Gauss-Hermite (probabilists')
``unif``       ``[lower, upper]``                 Gauss-Legendre
``truncnorm``  ``[lower, upper, mean, sd]``       Gauss rule of the truncated normal weight
``lognorm``    ``[mu, sigma]`` (of ``ln d``)      Gauss-Hermite in ``ln d``
=============  =================================  ============================================

For ``truncnorm`` ``mean`` and ``sd`` are those of the parent normal (SALib's and scipy's
``loc``/``scale``), and ``lower``/``upper`` may be infinite.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.polynomial.hermite_e import hermegauss
from numpy.polynomial.legendre import leggauss

from tvaopt.errors import InputError

__all__ = [
    "DISTRIBUTIONS",
    "Distribution",
    "LogNormal",
    "Normal",
    "TruncatedNormal",
    "Uniform",
    "gauss_hermite",
    "truncnorm_gauss",
]

#: The truncated-normal density is discretised where it exceeds exp(-(_TAIL + _TAIL_PER_NODE N))
#: times its maximum: the mass left out is below 1e-30, and the N-th orthogonal polynomials, whose
#: oscillatory region grows like sqrt(8 N), stay well inside the discretised interval.
_TAIL = 72.0
_TAIL_PER_NODE = 8.0
#: Composite Gauss-Legendre discretisation: at least _PANELS panels of at most _PANEL_WIDTH
#: standard deviations, each with _PANEL_NODES nodes.
_PANELS = 16
_PANEL_WIDTH = 1.0
_PANEL_NODES = 32
#: Largest number of Gauss nodes per input (the rules are verified up to here).
MAX_NODES = 100


def gauss_hermite(N: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss rule of the standard normal density (probabilists' Gauss-Hermite).

    Parameters
    ----------
    N : int
        Number of nodes.

    Returns
    -------
    nodes, weights : ndarray, shape (N,)
        Nodes :math:`z_l` [-] and weights summing to 1, so that
        :math:`E[g(Z)] \\approx \\sum_l w_l g(z_l)` for :math:`Z \\sim N(0, 1)`.
    """
    z, w = hermegauss(N)
    return z, w / w.sum()


def truncnorm_gauss(N: int, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss rule of the standard normal density truncated to ``[a, b]``.

    The recurrence coefficients of the polynomials orthogonal under the weight
    :math:`\\varphi(u)\\,1_{[a, b]}(u)` are computed by the discretised Stieltjes procedure
    (Gautschi, *Orthogonal Polynomials: Computation and Approximation*, 2004, Sec. 2.2): the weight
    is discretised by a composite Gauss-Legendre rule (panels of at most one standard deviation,
    32 nodes each) on the part of ``[a, b]`` where the density exceeds
    :math:`e^{-(72 + 8N)}` times its maximum, and a Lanczos iteration with full
    reorthogonalisation gives the Jacobi matrix, whose eigen-decomposition gives the nodes and
    weights (Golub-Welsch). This avoids the ill-conditioned Hankel matrix of a moment-based
    construction, works for one-sided (infinite) bounds and far-tail intervals, and reduces to
    Gauss-Hermite for :math:`a \\to -\\infty, b \\to \\infty`.

    Parameters
    ----------
    N : int
        Number of nodes.
    a, b : float
        Standardised truncation bounds :math:`(\\text{lower} - \\mu)/\\sigma`,
        :math:`(\\text{upper} - \\mu)/\\sigma`, ``a < b``; may be infinite.

    Returns
    -------
    nodes, weights : ndarray, shape (N,)
        Standardised nodes in ``(a, b)`` and weights summing to 1.
    """
    mode = min(max(0.0, a), b)
    half = math.sqrt(mode * mode + 2.0 * (_TAIL + _TAIL_PER_NODE * N))
    lo, hi = max(a, -half), min(b, half)
    panels = max(_PANELS, math.ceil((hi - lo) / _PANEL_WIDTH))
    t, tw = leggauss(_PANEL_NODES)
    edges = np.linspace(lo, hi, panels + 1)
    mid = 0.5 * (edges[1:] + edges[:-1])[:, None]
    rad = 0.5 * (edges[1:] - edges[:-1])[:, None]
    u = (mid + rad * t).ravel()
    # Density relative to its maximum: no underflow for far-tail intervals.
    wu = (rad * tw).ravel() * np.exp(-0.5 * (u * u - mode * mode))
    wu /= wu.sum()

    diag = np.empty(N)
    off = np.empty(N - 1)
    basis = np.empty((N, u.size))
    basis[0] = np.sqrt(wu)
    for k in range(N):
        v = u * basis[k]
        diag[k] = basis[k] @ v
        if k == N - 1:
            break
        v -= basis[: k + 1].T @ (basis[: k + 1] @ v)
        v -= basis[: k + 1].T @ (basis[: k + 1] @ v)  # twice is enough (Kahan-Parlett)
        off[k] = np.linalg.norm(v)
        basis[k + 1] = v / off[k]
    jacobi = np.diag(diag) + np.diag(off, 1) + np.diag(off, -1)
    nodes, vectors = np.linalg.eigh(jacobi)
    weights = vectors[0] ** 2
    return np.clip(nodes, lo, hi), weights / weights.sum()


@dataclass(frozen=True)
class Distribution(ABC):
    """An input distribution: SALib name, parameters, mean and Gauss rule."""

    name: ClassVar[str]
    param_names: ClassVar[tuple[str, ...]]

    @classmethod
    def from_params(cls, params: Sequence[float], *, field: str, where: str) -> Distribution:
        """Build from a SALib ``bounds`` row, raising :class:`InputError` on bad values."""
        if len(params) != len(cls.param_names):
            raise InputError(
                field,
                list(params),
                f"{len(cls.param_names)} values [{', '.join(cls.param_names)}] for "
                f"dist {cls.name!r}",
                where=where,
            )
        values = []
        for p in params:
            try:
                values.append(float(p))
            except (TypeError, ValueError):
                raise InputError(field, list(params), "numbers", where=where) from None
        dist = cls(*values)
        dist._check(field=field, where=where)
        return dist

    @abstractmethod
    def _check(self, *, field: str, where: str) -> None:
        """Raise :class:`InputError` if the parameters are invalid."""

    @abstractmethod
    def mean(self) -> float:
        """Mean of the distribution [units of the input]."""

    @abstractmethod
    def gauss(self, N: int) -> tuple[np.ndarray, np.ndarray]:
        """Nodes [units of the input] and weights (summing to 1) of the N-point Gauss rule."""


def _check_sd(sd: float, field: str, where: str, what: str = "sd") -> None:
    if not (math.isfinite(sd) and sd > 0):
        raise InputError(f"{field} {what}", sd, "a finite number > 0", where=where)


def _check_finite(value: float, field: str, where: str) -> None:
    if not math.isfinite(value):
        raise InputError(field, value, "a finite number", where=where)


@dataclass(frozen=True)
class Normal(Distribution):
    """Normal input, ``bounds = [mean, sd]``; Gauss-Hermite nodes ``mean + sd z_l``."""

    mu: float
    sd: float
    name: ClassVar[str] = "norm"
    param_names: ClassVar[tuple[str, ...]] = ("mean", "sd")

    def _check(self, *, field: str, where: str) -> None:
        _check_finite(self.mu, f"{field} mean", where)
        _check_sd(self.sd, field, where)

    def mean(self) -> float:
        return self.mu

    def gauss(self, N: int) -> tuple[np.ndarray, np.ndarray]:
        z, w = gauss_hermite(N)
        return self.mu + self.sd * z, w


@dataclass(frozen=True)
class Uniform(Distribution):
    """Uniform input, ``bounds = [lower, upper]``; Gauss-Legendre nodes mapped to the interval."""

    lower: float
    upper: float
    name: ClassVar[str] = "unif"
    param_names: ClassVar[tuple[str, ...]] = ("lower", "upper")

    def _check(self, *, field: str, where: str) -> None:
        _check_finite(self.lower, f"{field} lower", where)
        _check_finite(self.upper, f"{field} upper", where)
        if not self.lower < self.upper:
            raise InputError(
                field, [self.lower, self.upper], "lower < upper for dist 'unif'", where=where
            )

    def mean(self) -> float:
        return 0.5 * (self.lower + self.upper)

    def gauss(self, N: int) -> tuple[np.ndarray, np.ndarray]:
        t, w = leggauss(N)
        return self.mean() + 0.5 * (self.upper - self.lower) * t, w / w.sum()


@dataclass(frozen=True)
class TruncatedNormal(Distribution):
    """Normal ``N(mean, sd)`` truncated to ``[lower, upper]`` (SALib's ``truncnorm``).

    The Gauss rule is the one of the truncated weight itself (see :func:`truncnorm_gauss`),
    so it is exact for polynomials of degree :math:`\\le 2N - 1` under the truncated density.
    """

    lower: float
    upper: float
    mu: float
    sd: float
    name: ClassVar[str] = "truncnorm"
    param_names: ClassVar[tuple[str, ...]] = ("lower", "upper", "mean", "sd")

    def _check(self, *, field: str, where: str) -> None:
        _check_finite(self.mu, f"{field} mean", where)
        _check_sd(self.sd, field, where)
        if math.isnan(self.lower) or math.isnan(self.upper) or not self.lower < self.upper:
            raise InputError(
                field, [self.lower, self.upper], "lower < upper for dist 'truncnorm'", where=where
            )

    def _standard(self) -> tuple[float, float]:
        return (self.lower - self.mu) / self.sd, (self.upper - self.mu) / self.sd

    def mean(self) -> float:
        # The one-node Gauss rule is the mean; same discretisation as the rules of any N.
        z, _ = truncnorm_gauss(1, *self._standard())
        return float(self.mu + self.sd * z[0])

    def gauss(self, N: int) -> tuple[np.ndarray, np.ndarray]:
        z, w = truncnorm_gauss(N, *self._standard())
        return np.clip(self.mu + self.sd * z, self.lower, self.upper), w


@dataclass(frozen=True)
class LogNormal(Distribution):
    """Log-normal input, ``ln d ~ N(mu, sigma)`` (SALib's ``lognorm``, natural log).

    Gauss-Hermite in :math:`\\ln d`: nodes :math:`e^{\\mu + \\sigma z_l}`, exact for
    polynomials of degree :math:`\\le 2N - 1` in :math:`\\ln d`.
    """

    mu: float
    sigma: float
    name: ClassVar[str] = "lognorm"
    param_names: ClassVar[tuple[str, ...]] = ("mu", "sigma")

    def _check(self, *, field: str, where: str) -> None:
        _check_finite(self.mu, f"{field} mu", where)
        _check_sd(self.sigma, field, where, what="sigma")

    def mean(self) -> float:
        return math.exp(self.mu + 0.5 * self.sigma**2)

    def gauss(self, N: int) -> tuple[np.ndarray, np.ndarray]:
        z, w = gauss_hermite(N)
        return np.exp(self.mu + self.sigma * z), w


#: Registry of the supported distributions, by SALib name.
DISTRIBUTIONS: dict[str, type[Distribution]] = {
    "norm": Normal,
    "unif": Uniform,
    "truncnorm": TruncatedNormal,
    "lognorm": LogNormal,
}
