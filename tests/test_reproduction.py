"""Paper Table 2 reproduced with the default transient scenario (std(Tg) within 20%)."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import NOMINAL, TABLE2
from tvaopt.model import dmf
from tvaopt.solvers import evaluate


@pytest.mark.parametrize("row", TABLE2, ids=[str(r[0]) for r in TABLE2])
def test_table2_row_within_20_percent(row):
    speed, k1, c1, Jp, Js, paper_opt, paper_nom = row
    opt, _ = evaluate(dmf(), {"k1": k1, "c1": c1, "Jp": Jp, "Js": Js}, speed, ["std_Tg"])
    nom, _ = evaluate(dmf(), NOMINAL, speed, ["std_Tg"])
    assert opt["std_Tg"][0, 0] == pytest.approx(paper_opt, rel=0.20)
    assert nom["std_Tg"][0, 0] == pytest.approx(paper_nom, rel=0.20)


def test_reproduction_script_table_matches_solver():
    from tvaopt.paper import table2_reproduction
    rows = table2_reproduction()
    assert [r["speed_rpm"] for r in rows] == [r[0] for r in TABLE2]
    for r, paper in zip(rows, TABLE2, strict=True):
        assert r["paper_min_std_Tg"] == paper[5]
        assert abs(r["min_std_Tg"] / paper[5] - 1) < 0.2
        assert np.isclose(r["rel_diff_nominal"], r["nom_std_Tg"] / paper[6] - 1)
