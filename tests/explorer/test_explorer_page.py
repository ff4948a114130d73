"""The explorer page without a browser: one self-contained file, its data matching the fronts'
CSVs and the solvers' own results."""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np
import pytest
from explorer_checks import assert_self_contained, page_data

import tvaopt
from tvaopt.explorer import EXPLORER_FILE, write_run_explorer
from tvaopt.explorer.curves import SWEEP_SPEEDS, envelope, quantise
from tvaopt.explorer.selection import knee_index, spread_indices
from tvaopt.io import read_pareto


def test_study_and_run_explorers_are_self_contained(tiny_run: Path) -> None:
    study_page = tiny_run / "tiny_front" / EXPLORER_FILE
    assert study_page.is_file()
    assert_self_contained(study_page)
    run_page = write_run_explorer(tiny_run, tiny_run / "all.html")
    assert_self_contained(run_page)
    assert "tiny_front/explorer.html" in (tiny_run / "report.md").read_text()


def test_page_values_are_the_csv_values_and_curves_the_solvers(tiny_run: Path) -> None:
    data = page_data(tiny_run / "tiny_front" / EXPLORER_FILE)
    panel = data["panels"][0]
    assert [f["label"] for f in panel["fronts"]] == ["800 rpm", "1400 rpm"]
    front = panel["fronts"][0]
    csv = read_pareto(tiny_run / front["file"])
    assert front["n_total"] == len(csv)
    designs = [data["designs"][i] for i in front["designs"]]
    named = {d["name"] for d in designs if d["name"]}
    assert {"nominal", "table2_800rpm", "eq41_800rpm"} <= named
    assert "table2_1400rpm" not in named
    p = tvaopt.load_problem("dmf", speed=800)
    for d in designs:
        if d["row"] is None:
            x = p.design_vector(d["name"])
            np.testing.assert_allclose(d["F"], p.measure(x[None], p.objective_names)[0],
                                       rtol=1e-12)
        else:
            x = csv.X[d["row"]]
            assert d["X"] == csv.X[d["row"]].tolist()
            assert d["F"] == csv.F[d["row"]].tolist()
        sweep = np.frombuffer(base64.b64decode(d["sweep"]), dtype="<f4")
        want, _ = tvaopt.evaluate(p.model, p.decode(x[None]), SWEEP_SPEEDS, ["std_Tg"],
                                  scenario=p.spec.scenario)
        np.testing.assert_allclose(sweep, want["std_Tg"][0], rtol=1e-6)
    nominal = next(d for d in designs if d["name"] == "nominal")
    r = tvaopt.simulate(p.model, {k: v[0] for k, v in p.decode(
        p.design_vector("nominal")[None]).items()}, 800, scenario=p.spec.scenario)
    h = nominal["hist"][0]
    q = np.frombuffer(base64.b64decode(h["q"]), dtype="<i2").astype(float)
    tg = h["lo"] + (q + 32767) / 65534 * (h["hi"] - h["lo"])
    assert h["lo"] == pytest.approx(r["Tg"].min()) and h["hi"] == pytest.approx(r["Tg"].max())
    np.testing.assert_allclose(tg, envelope(r["Tg"], 300), atol=(h["hi"] - h["lo"]) / 6e4)


def test_envelope_and_quantisation() -> None:
    y = np.sin(np.linspace(0, 40, 1201))
    e = envelope(y, 300)
    assert e.size == 2 * 241  # 5 samples a column
    cols = np.pad(y, (0, 4), mode="edge").reshape(241, 5)
    np.testing.assert_array_equal(np.sort(e.reshape(-1, 2), axis=1),
                                  np.column_stack([cols.min(1), cols.max(1)]))
    np.testing.assert_array_equal(envelope(y[:100], 300), y[:100])
    h = quantise(y)
    q = np.frombuffer(base64.b64decode(h["q"]), dtype="<i2")
    assert q.min() == -32767 and q.max() == 32767


def test_spread_and_knee() -> None:
    x = np.linspace(0.0, 1.0, 101)
    F = np.column_stack([x, (1 - np.sqrt(x))])  # convex front, knee away from the ends
    idx = spread_indices(F, 11)
    assert idx[0] == 0 and idx[-1] == 100 and len(idx) == 11
    assert np.all(np.diff(idx) > 0)
    # farthest from the chord y = 1 - x: maximise sqrt(x) - x -> x = 1/4
    assert knee_index(F) == 25
    assert list(spread_indices(F[:5], 11)) == [0, 1, 2, 3, 4]


def test_batched_histories_are_the_design_by_design_ones(monkeypatch) -> None:
    """The exact solver's histories come in one batch; the same as simulate() design by
    design (the path of the other solvers), for random designs of both absorbers."""
    from tvaopt.explorer import curves
    for name in ("dmf", "dmf_tmd"):
        p = tvaopt.load_problem(name, speed=1100)
        X = p.xl + np.random.default_rng(3).random((6, p.n_var)) * (p.xu - p.xl)
        sig = curves.history_signals(p)
        batched = curves.time_histories(p, X, 1100.0, sig, 300)
        with monkeypatch.context() as m:
            m.setattr(curves, "_exact_series", lambda *a: None)
            one_by_one = curves.time_histories(p, X, 1100.0, sig, 300)
        assert all(h is not None for h in batched)
        for a, b in zip(batched, one_by_one, strict=True):
            for ha, hb in zip(a, b, strict=True):
                assert ha["lo"] == pytest.approx(hb["lo"], rel=1e-12, abs=1e-9)
                assert ha["hi"] == pytest.approx(hb["hi"], rel=1e-12, abs=1e-9)
                qa = np.frombuffer(base64.b64decode(ha["q"]), dtype="<i2").astype(int)
                qb = np.frombuffer(base64.b64decode(hb["q"]), dtype="<i2").astype(int)
                assert np.max(np.abs(qa - qb)) <= 1  # 16-bit rounding at most
