"""The exact solver's results do not depend on how it splits a batch to bound its memory."""

from __future__ import annotations

import numpy as np

import tvaopt
import tvaopt.solvers._expsum as expsum
from helpers import TABLE1_BOUNDS, random_designs

MEASURES = ["std_Tg", "ptp_Tg", "ptp_Tf", "ptp_twist"]


def test_results_independent_of_chunk_size(monkeypatch):
    designs = random_designs(TABLE1_BOUNDS, 6, seed=21)
    speeds = [700.0, 1300.0, 1900.0]
    whole, _ = tvaopt.evaluate(tvaopt.dmf(), designs, speeds, MEASURES)
    # private knob (the size of the largest temporary array): one row per chunk, or less
    monkeypatch.setattr(expsum, "_CHUNK_ELEMENTS", 1)
    split, _ = tvaopt.evaluate(tvaopt.dmf(), designs, speeds, MEASURES)
    for m in MEASURES:
        np.testing.assert_allclose(split[m], whole[m], rtol=1e-13, err_msg=m)


def test_time_series_of_a_batch_independent_of_chunk_size(monkeypatch):
    """``ExpSum.on_grid`` (the exact time series of many designs) in chunks of 1 and 2 rows
    equals one chunk, and each design equals its own single-design series."""
    from tvaopt.solvers import exact
    designs = random_designs(TABLE1_BOUNDS, 5, seed=4)
    model = tvaopt.dmf()
    system = model.assemble(model.resolve(designs))
    rows = system.signal_rows(["Tg", "twist"])
    sc = tvaopt.Scenario()
    t = np.linspace(0.0, 0.3, 601)
    w = 2 * np.pi * 1100 / 60
    whole, ok = exact.signal_series(system, w, sc, t, rows)
    assert ok.all() and whole.shape == (5, 2, 601)
    for b in range(5):
        one = model.assemble(model.resolve({k: v[b:b + 1] for k, v in designs.items()}))
        alone, _ = exact.signal_series(one, w, sc, t, rows)
        np.testing.assert_allclose(alone[0], whole[b], rtol=1e-13, atol=1e-9)
    for elements in (1, 2 * 8 * 601):  # one row per chunk; two rows (P <= 8 exponents)
        monkeypatch.setattr(expsum, "_CHUNK_ELEMENTS", elements)
        split, _ = exact.signal_series(system, w, sc, t, rows)
        np.testing.assert_array_equal(split, whole)
