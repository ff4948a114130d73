"""The ``compare`` study kind: reruns are identical, the scoring space is recorded and can be
reused, bad configs name their key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tvaopt.compare import build_space, hypervolume, igd_plus
from tvaopt.errors import InputError
from tvaopt.io import read_json, read_pareto, read_table_csv
from tvaopt.studies import run
from tvaopt.studies.runner import load_config, load_configs

ROOT = Path(__file__).parents[2]

TINY = """\
version = 1
kind = "compare"
name = "tiny"
problems = [{{problem = "dmf", speed = 800}}]
algorithms = ["paper_ga", {{name = "random", batch_size = 50}}]
seeds = {seeds}
n_evals = 300
record_every = 50
{extra}
"""


def _config(folder: Path, seeds: str = "[0, 1, 2]", extra: str = "",
            name: str = "tiny.toml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(TINY.format(seeds=seeds, extra=extra))
    return path


@pytest.fixture(scope="module")
def tiny_runs(tmp_path_factory):
    """The tiny study run twice from one config into two folders."""
    root = tmp_path_factory.mktemp("compare")
    cfg = _config(root / "cfg")
    outs = [root / "a", root / "b"]
    for out in outs:
        run([cfg], out, workers=1, quiet=True)
    return root, [out / "tiny" for out in outs]


def test_rerun_gives_identical_csvs(tiny_runs):
    _, (a, b) = tiny_runs
    csvs = sorted(p.relative_to(a) for p in a.rglob("*.csv"))
    # 6 fronts, 1 reference front, and the study's tables
    assert len([p for p in csvs if p.parts[0] == "fronts"]) == 6
    for name in ("summary.csv", "tests.csv", "best.csv", "best_tests.csv", "spaces.csv",
                 "runs.csv", "traces.csv", "reference/dmf_800rpm.csv"):
        assert Path(name) in csvs
    assert csvs == sorted(p.relative_to(b) for p in b.rglob("*.csv"))
    for rel in csvs:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel


def test_tables_figures_and_report(tiny_runs):
    root, (a, _) = tiny_runs
    s = read_table_csv(a / "summary.csv")
    assert list(s["algorithm"]) == ["paper_ga", "random"]
    assert np.all(s["n_runs"] == 3)
    assert np.all(s["hv_q1"] <= s["hv_median"]) and np.all(s["hv_median"] <= s["hv_q3"])
    t = read_table_csv(a / "tests.csv")
    assert sorted(t["indicator"]) == ["hv", "igd_plus"]
    assert set(t["algorithm"]) == {"random"} and set(t["baseline"]) == {"paper_ga"}
    assert np.all(t["p_holm"] >= t["p_value"])
    traces = read_table_csv(a / "traces.csv")
    assert sorted(set(traces["n_eval"])) == [50, 100, 150, 200, 250, 300]
    for f in ("convergence", "igd_plus", "attainment", "eafdiff"):
        assert (a / f"{f}_dmf_800rpm.png").stat().st_size > 1000
    report = (root / "a" / "report.md").read_text()
    best = read_table_csv(a / "best.csv")
    assert f"**dmf_800rpm**: {best['statement'][0]}" in report
    assert "p_Holm" in report and "HV reference point" in report
    # 3 seeds: no difference can survive (smallest p = 0.1); the report says so
    assert "no difference can be significant" in report


def test_reference_point_and_front_are_recorded(tiny_runs):
    _, (a, _) = tiny_runs
    runs = read_table_csv(a / "runs.csv")
    fronts = [read_pareto(a / f).F for f in runs["front"]]
    R = read_table_csv(a / "reference" / "dmf_800rpm.csv")
    R = np.column_stack([R["std_Tg"], R["std_Tf"]])
    # the reference front is the non-dominated union of all final fronts
    union = build_space(fronts).reference_front
    assert sorted(map(tuple, R)) == sorted(map(tuple, union))
    sp = read_table_csv(a / "spaces.csv")
    assert list(sp["objective"]) == ["std_Tg", "std_Tf"]
    np.testing.assert_array_equal(sp["ideal"], R.min(axis=0))
    np.testing.assert_array_equal(sp["nadir"], R.max(axis=0))
    np.testing.assert_allclose(sp["ref_point"], R.max(axis=0) + 0.1 * np.ptp(R, axis=0))
    rec = read_json(a / "scoring_spaces.json")["dmf_800rpm"]
    np.testing.assert_allclose(rec["ref_point"], sp["ref_point"])
    # and they reproduce the recorded indicators, by hand
    lo, span = sp["ideal"], sp["nadir"] - sp["ideal"]
    for F, hv, igd in zip(fronts, runs["hv"], runs["igd_plus"], strict=True):
        assert hypervolume((F - lo) / span, (sp["ref_point"] - lo) / span) == \
            pytest.approx(hv, rel=1e-12)
        assert igd_plus((F - lo) / span, (R - lo) / span) == pytest.approx(igd, rel=1e-12)


def test_later_run_scored_in_the_recorded_space(tiny_runs):
    """Seeds 1, 2 again with only paper_ga and nsga2, in the space of the first run: the common
    runs score exactly as before (in their own space they would not)."""
    root, (a, _) = tiny_runs
    sp = read_table_csv(a / "spaces.csv")
    entry = ('{problem = "dmf", speed = 800, reference_front = '
             '"../a/tiny/reference/dmf_800rpm.csv", reference_point = '
             f"[{float(sp['ref_point'][0])!r}, {float(sp['ref_point'][1])!r}]}}")
    text = TINY.format(seeds="[1, 2]", extra="").replace(
        '[{problem = "dmf", speed = 800}]', f"[{entry}]").replace(
        '{name = "random", batch_size = 50}', '{name = "nsga2", pop_size = 20}')
    cfg = root / "later" / "later.toml"
    cfg.parent.mkdir()
    cfg.write_text(text.replace('name = "tiny"', 'name = "later"'))
    run([cfg], root / "later_out", workers=1, quiet=True)
    later = read_table_csv(root / "later_out" / "later" / "runs.csv")
    first = read_table_csv(a / "runs.csv")
    old = {(al, s): (h, g) for al, s, h, g in zip(first["algorithm"], first["seed"],
                                                    first["hv"], first["igd_plus"],
                                                    strict=True)}
    common = [(al, s, h, g) for al, s, h, g in zip(later["algorithm"], later["seed"],
                                                    later["hv"], later["igd_plus"], strict=True)
              if al == "paper_ga"]
    assert len(common) == 2
    for al, s, h, g in common:
        assert h == pytest.approx(old[al, s][0], rel=1e-12)
        assert g == pytest.approx(old[al, s][1], rel=1e-12)
    # control: the later runs alone would define another reference front
    own = build_space([read_pareto(root / "later_out" / "later" / f).F
                       for f in later["front"]]).reference_front
    R = read_table_csv(a / "reference" / "dmf_800rpm.csv")
    assert sorted(map(tuple, own)) != sorted(zip(R["std_Tg"], R["std_Tf"], strict=True))
    sp2 = read_table_csv(root / "later_out" / "later" / "spaces.csv")
    assert list(sp2["policy"]) == ["user", "user"]
    np.testing.assert_allclose(sp2["ref_point"], sp["ref_point"])


def test_shipped_compare_config_validates():
    [cfg] = load_configs([ROOT / "configs" / "compare"])
    d = cfg.data
    assert [p["label"] for p in d["problems"]] == ["dmf_800rpm", "dmf_1400rpm", "dmf_range"]
    names = {a["name"] for a in d["algorithms"]}
    assert {"paper_ga", "nsga3", "smsemoa", "agemoea2", "moead", "random"} <= names
    assert len(d["seeds"]) >= 10 and d["baseline"] == "paper_ga"


BAD = {
    "unknown algorithm": ('algorithms = ["paper_ga", "nsga9"]', "algorithms[1]", "nsga2"),
    "unknown parameter": ('algorithms = ["paper_ga", {name = "nsga3", pop_sise = 50}]',
                          "algorithms[1].pop_sise", "pop_size"),
    "operator object": ('algorithms = ["paper_ga", {name = "nsga2", crossover = "sbx"}]',
                        "algorithms[1].crossover", "settable from a config"),
    "bad parameter value": ('algorithms = ["paper_ga", {name = "moead", pop_size = 10, '
                            'n_neighbors = 20}]', "algorithms[1].n_neighbors", "pop_size"),
    "duplicate labels": ('algorithms = ["paper_ga", {name = "nsga2", label = "paper_ga"}]',
                         "algorithms", "distinct labels"),
    "one algorithm": ('algorithms = ["paper_ga"]', "algorithms", "at least 2"),
    "baseline not run": ('baseline = "nsga2"', "baseline", "paper_ga, random"),
    "one seed": ("seeds = [3]", "seeds", "at least 2"),
    "count 1": ("seeds = {start = 0, count = 1}", "seeds.count", ">= 2"),
    "duplicate seeds": ("seeds = [1, 1]", "seeds", "distinct"),
    "negative seed": ("seeds = [-1, 2]", "seeds", "0 is a seed"),
    "no budget": (None, "n_evals", "required"),
    "speed missing": ('problems = [{problem = "dmf"}]', "problems[0].speed", "required"),
    "speed on range": ('problems = [{problem = "dmf_range", speed = 800}]',
                       "problems[0].speed", "range problem"),
    "unknown problem": ('problems = [{problem = "dmff", speed = 800}]', "problems[0].problem",
                        "dmf_range"),
    "unknown problem key": ('problems = [{problem = "dmf", speed = 800, sped = 1}]',
                            "problems[0].key", "speed"),
    "reference point length": ('problems = [{problem = "dmf", speed = 800, '
                               'reference_point = [1.0]}]', "problems[0].reference_point",
                               "2 finite numbers"),
    "missing reference front": ('problems = [{problem = "dmf", speed = 800, '
                                'reference_front = "nope.csv"}]',
                                "problems[0].reference_front", "readable CSV"),
    "duplicate problems": ('problems = [{problem = "dmf", speed = 800}, '
                           '{problem = "dmf", speed = 800}]', "problems", "distinct labels"),
    "unknown key": ("n_eval = 100", "key", "n_evals"),
    "eaf pair": ('eaf_pair = ["paper_ga", "moead"]', "eaf_pair", "paper_ga, random"),
    "alpha": ("alpha = 1.5", "alpha", "(0, 1)"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_config_names_the_key(case, tmp_path):
    line, key, allowed = BAD[case]
    text = TINY.format(seeds="[0, 1, 2]", extra="")
    if line is None:
        text = text.replace("n_evals = 300\n", "")
    else:
        top = line.split(" = ")[0]
        lines = [t for t in text.splitlines() if not t.startswith(f"{top} = ")]
        text = "\n".join([*lines, line]) + "\n"
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_config(path)
    msg = str(err.value)
    assert str(path) in msg and f"{key} = " in msg and allowed in msg, msg
