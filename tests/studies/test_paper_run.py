"""The whole paper from one command (slow: about 1 minute; run with ``pytest -m slow``)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tvaopt.cli import main
from tvaopt.io import read_table_csv

ROOT = Path(__file__).parents[2]


@pytest.mark.slow
def test_paper_reproduction_report(tmp_path):
    out = tmp_path / "paper"
    assert main(["run", str(ROOT / "configs" / "paper"), "--out", str(out), "--quiet"]) == 0
    report = (out / "report.md").read_text()
    # Table 2 re-scored within 20% in every entry
    m = re.search(r"std\(Tg\) within ([0-9.]+)% in every entry", report)
    assert m and float(m.group(1)) < 20.0
    # the speed-range optimum lowers F1 by at least 40% (Section 7)
    m = re.search(r"lowers F1 by \*\*([0-9.]+)%\*\*", report)
    assert m and float(m.group(1)) >= 40.0
    assert "the TMD improves the optimised DMF" in report
    for fig in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report):
        assert (out / fig).read_bytes()[:4] == b"\x89PNG", fig
    best = read_table_csv(out / "pareto_dmf" / "best.csv")
    assert set(best["speed_rpm"]) == {800.0, 1000.0, 1200.0, 1400.0, 1600.0, 1800.0, 2000.0}


@pytest.mark.slow
def test_optimiser_comparison_run(tmp_path):
    out = tmp_path / "compare"
    assert main(["run", str(ROOT / "configs" / "compare"), "--out", str(out), "--quiet"]) == 0
    report = (out / "report.md").read_text()
    assert report.count("best median hv") == 3  # a best algorithm named for each problem
    assert (out / "compare_optimisers" / "tests.csv").is_file()
