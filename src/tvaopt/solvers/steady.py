"""The ``steady`` solver: the periodic steady state by frequency response only.

.. math:: s(t) = s_{st} + \\sum_h \\mathrm{Re}(S_h e^{i\\Omega_h t}), \\qquad
          \\mathrm{std}(s) = \\sqrt{\\textstyle\\sum_h |S_h|^2 / 2}

(equal frequencies merged first), and the peak-to-peak value is :math:`2|S_h|` for a single
harmonic, otherwise the continuous-time extrema over one common period.
"""

from __future__ import annotations

import numpy as np

from tvaopt.model.network import LinearSystem
from tvaopt.scenario import Scenario
from tvaopt.solvers._expsum import ExpSum
from tvaopt.solvers._forcing import (
    Outputs,
    common_period_ratio,
    harmonic_response,
    harmonics,
    static_state,
)


def _amplitudes(system: LinearSystem, omega: np.ndarray, scenario: Scenario, out: Outputs
                ) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
    x_st, _ = static_state(system, scenario.engine.mean)
    offset = out.offset(x_st, scenario.engine.mean)
    oms, ys = [], []
    for h in harmonics(scenario):
        Om, _, Y = harmonic_response(system, omega, h, out)
        oms.append(Om)
        ys.append(Y)
    return offset, oms, ys


def _expsum(offset: np.ndarray, oms: list[np.ndarray], ys: list[np.ndarray]) -> ExpSum:
    B, S, K = ys[0].shape
    z = np.stack([y / 2 for y in ys] + [np.conj(y) / 2 for y in ys], -1)
    mu = np.stack([1j * om for om in oms] + [-1j * om for om in oms], -1)  # (1 or B, S, 2H)
    mu = np.broadcast_to(mu, (B, S, mu.shape[-1]))
    return ExpSum(np.repeat(offset, S, axis=0), z.reshape(B * S, K, -1),
                  mu.reshape(B * S, 1, -1))


def statistics(system: LinearSystem, omega: np.ndarray, scenario: Scenario, rows: list[int],
               extrema: bool) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Steady-state mean, std and (if ``extrema``) max, min of signals ``rows``; (B, S, K).

    ``omega`` (1, S) or (B, S) [rad/s] (see :func:`~tvaopt.solvers._forcing.harmonic_response`).
    """
    B, S = system.batch, omega.shape[-1]
    offset, oms, ys = _amplitudes(system, omega, scenario, Outputs.signals(system, rows))
    mean = np.broadcast_to(offset[:, None, :], ys[0].shape)
    out = {"mean": mean.copy(),
           "std": np.sqrt(sum(np.abs(y) ** 2 for y in ys) / 2)}
    if extrema:
        if len(ys) == 1:
            amp = np.abs(ys[0])
            out["max"], out["min"] = mean + amp, mean - amp
        else:
            es = _expsum(offset, oms, ys)
            g = common_period_ratio([h.ratio for h in harmonics(scenario)])
            # Each speed has its own period; a window of one period of the slowest speed
            # contains a whole number of periods... only for equal speeds, so per speed.
            vmax = np.empty((B, S, len(rows)))
            vmin = np.empty_like(vmax)
            R = es.z.reshape(B, S, *es.z.shape[1:])
            Mu = es.mu.reshape(B, S, *es.mu.shape[1:])
            Off = es.offset.reshape(B, S, -1)
            for s in range(S):  # one common period per speed (per row if rows differ)
                for b, wb in _row_groups(omega[:, s], B):
                    period = 2 * np.pi / (g * wb)
                    sub = ExpSum(Off[b, s], R[b, s], Mu[b, s])
                    vmax[b, s], vmin[b, s] = sub.extrema(0.0, period, scenario.sample_rate,
                                                         max_dt=period / 64)
            out["max"], out["min"] = vmax, vmin
    ok = np.all(np.isfinite(out["std"]) & np.isfinite(out["mean"]), axis=(1, 2))
    return out, ok


def _row_groups(omega: np.ndarray, B: int) -> list[tuple[np.ndarray | slice, float]]:
    """Rows sharing one speed: all rows for a common speed, else one group per row."""
    if omega.size == 1:
        return [(slice(None), float(omega[0]))]
    return [(np.array([b]), float(omega[b])) for b in range(B)]


def period_samples(system: LinearSystem, omega: np.ndarray, scenario: Scenario,
                   rows: list[int], g: float, n: int) -> np.ndarray:
    """The steady state at ``n + 1`` equally spaced times over one period
    :math:`2\\pi/(g\\omega)` (its first point again at the end), at every speed at once.

    With :math:`t_j = 2\\pi j/(g\\omega n)` each harmonic's phase :math:`\\Omega_h t_j =
    2\\pi (r_h/g) j/n` does not depend on the speed, so one set of phase factors serves
    all speeds:

    .. math:: s_j = s_{st} + \\sum_h \\mathrm{Re}\\big(S_h\\, e^{2\\pi i (r_h/g) j/n}\\big).

    Parameters
    ----------
    omega : ndarray (1, S) or (B, S)
        Engine speeds [rad/s] (see :func:`~tvaopt.solvers._forcing.harmonic_response`).
    rows : list of int
        Signal rows of ``system``.
    g : float
        The period's base ratio: every forcing ratio :math:`r_h` is a multiple of it for
        the samples to close the period (:func:`~tvaopt.solvers._forcing.common_period_ratio`).
    n : int
        Samples per period.

    Returns
    -------
    ndarray (B, S, K, n + 1)
    """
    offset, _, ys = _amplitudes(system, omega, scenario, Outputs.signals(system, rows))
    phase = 2.0 * np.pi * np.arange(n + 1) / n
    shape = (offset.shape[0], omega.shape[-1], offset.shape[1], n + 1)
    y = np.broadcast_to(offset[:, None, :, None], shape).copy()  # no harmonics: the static state
    for h, Y in zip(harmonics(scenario), ys, strict=True):
        y += np.real(Y[..., None] * np.exp(1j * (h.ratio / g) * phase))
    return y


def time_series(system: LinearSystem, omega: float, scenario: Scenario, t: np.ndarray,
                rows: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Steady-state states (2n, N) relative to the steady rotation, and signals ``rows``
    (K, N) (design 0, one speed)."""
    w = np.full((1, 1), float(omega))
    t = np.asarray(t, dtype=float)
    states = _expsum(*_amplitudes(system, w, scenario, Outputs.states(system))).on_grid(t)[0]
    if not rows:  # the states only
        return states, np.empty((0, t.size))
    sig = _expsum(*_amplitudes(system, w, scenario, Outputs.signals(system, rows))).on_grid(t)
    return states, sig[0]
