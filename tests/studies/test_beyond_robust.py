"""The robust-design studies of configs/beyond/robust and the README's claims about them."""

from __future__ import annotations

from pathlib import Path

import pytest

from tvaopt.io import read_json
from tvaopt.studies import run

BEYOND = Path(__file__).parents[2] / "configs" / "beyond"


@pytest.mark.slow
def test_robust_fronts_gain_under_scatter(tmp_path):
    run([BEYOND / "pareto_dmf_range.toml", BEYOND / "robust"], tmp_path, workers=2, quiet=True)
    tmd = read_json(tmp_path / "robust_tmd_montecarlo" / "manifest.json")["summary"]
    c = tmd["comparison"]
    # README: q95 -6.4% (median; to -23.7%), nominal +5.1% (median; to +22.6%)
    assert c["q95"]["median_change"] == pytest.approx(-0.064, abs=0.005)
    assert c["q95"]["min_change"] == pytest.approx(-0.237, abs=0.01)
    assert c["nominal"]["median_change"] == pytest.approx(0.051, abs=0.005)
    assert c["q95"]["median_change"] < 0 < c["nominal"]["median_change"]
    rng = read_json(tmp_path / "robust_range_montecarlo" / "manifest.json")["summary"]
    for key in ("q95", "nominal"):  # README: the range fronts agree within 0.2%
        v = rng["comparison"][key]
        assert abs(v["min_change"]) <= 2e-3 and abs(v["max_change"]) <= 2e-3
