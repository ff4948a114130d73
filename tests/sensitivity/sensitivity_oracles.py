"""Analytic oracles for the sensitivity tests, independent of any quadrature.

Product functions F = prod_i g_i(x_i) of independent inputs have, with
V_i = E[g_i^2] / E[g_i]^2 - 1 and D = prod_k (1 + V_k) - 1 = Var(F) / E[F]^2,

    S_A = prod_{i in A} V_i / D,    ST_i = V_i prod_{k != i} (1 + V_k) / D.

The Sobol G function and the Ishigami function are the usual test functions
(Saltelli et al., Global Sensitivity Analysis: The Primer, 2008).
"""

from __future__ import annotations

import math

import numpy as np


def normal_moment(mu: float, sd: float, n: int) -> float:
    """E[X^n] for X ~ N(mu, sd^2): sum_j C(n, j) mu^(n-j) sd^j (j-1)!! over even j."""
    return sum(math.comb(n, j) * mu ** (n - j) * sd**j * _double_factorial(j - 1)
               for j in range(0, n + 1, 2))


def _double_factorial(n: int) -> int:
    return 1 if n <= 0 else n * _double_factorial(n - 2)


def uniform_moment(a: float, b: float, n: int) -> float:
    """E[X^n] for X ~ U(a, b)."""
    return (b ** (n + 1) - a ** (n + 1)) / ((n + 1) * (b - a))


def poly_V(coeffs: list[float], moment) -> float:
    """V = E[g^2]/E[g]^2 - 1 for g(x) = sum_p coeffs[p] x^p, from raw moments ``moment(n)``."""
    mean = sum(c * moment(p) for p, c in enumerate(coeffs))
    square = sum(c * d * moment(p + q) for p, c in enumerate(coeffs) for q, d in enumerate(coeffs))
    return square / mean**2 - 1.0


def poly_mean(coeffs: list[float], moment) -> float:
    return sum(c * moment(p) for p, c in enumerate(coeffs))


def product_indices(V: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(S1, ST, D) of a product function with cut variances V."""
    V = np.asarray(V, dtype=float)
    prod = np.prod(1.0 + V)
    D = prod - 1.0
    return V / D, V * prod / (1.0 + V) / D, D


def g_function(X: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Sobol G function on [0, 1]^m."""
    return np.prod((np.abs(4.0 * X - 2.0) + a) / (1.0 + a), axis=1)


def g_function_V(a: np.ndarray) -> np.ndarray:
    """V_i = 1 / (3 (1 + a_i)^2) of the G function."""
    return 1.0 / (3.0 * (1.0 + np.asarray(a, dtype=float)) ** 2)


ISHIGAMI_A = 7.0
ISHIGAMI_B = 0.1


def ishigami(X: np.ndarray, shift: float = 0.0) -> np.ndarray:
    """Ishigami function (a = 7, b = 0.1) plus a constant, inputs U(-pi, pi)."""
    x1, x2, x3 = X.T
    return shift + np.sin(x1) + ISHIGAMI_A * np.sin(x2) ** 2 + ISHIGAMI_B * x3**4 * np.sin(x1)


def ishigami_indices() -> tuple[np.ndarray, np.ndarray]:
    """Analytic (S1, ST) of the Ishigami function."""
    a, b, pi = ISHIGAMI_A, ISHIGAMI_B, math.pi
    V1 = 0.5 * (1 + b * pi**4 / 5) ** 2
    V2 = a**2 / 8
    V13 = b**2 * pi**8 * (1 / 18 - 1 / 50)
    V = V1 + V2 + V13
    return np.array([V1, V2, 0.0]) / V, np.array([V1 + V13, V2, V13]) / V
