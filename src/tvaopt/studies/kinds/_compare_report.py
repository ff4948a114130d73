"""The report section of the ``compare`` study, read back from its tables: the summary, the
best algorithm per problem with its tests, the scoring space (Markdown lines for
:func:`tvaopt.studies.kinds.compare.report_lines`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tvaopt.compare.statistics import smallest_p_value
from tvaopt.io import read_table_csv


def _num(v: float, fmt: str = ".4g") -> str:
    return "-" if not np.isfinite(v) else format(v, fmt)


def _evals(v: float, budget: int) -> str:
    """Median evaluations to the target; not reached by the median run: beyond the budget."""
    return f"> {budget}" if v == np.inf else _num(v, ".0f")


def summary_lines(folder: Path, cfg: dict[str, Any]) -> list[str]:
    """The study in one sentence and ``summary.csv`` as a table, with the HV tests against the
    baseline from ``tests.csv``."""
    s = read_table_csv(folder / "summary.csv")
    tests = read_table_csv(folder / "tests.csv")
    vs = {(tests["problem"][i], tests["algorithm"][i]): (tests["p_holm"][i], tests["a12"][i])
          for i in range(len(tests["problem"])) if tests["indicator"][i] == "hv"}
    n_seeds, n_alg = len(cfg["seeds"]), len(cfg["algorithms"])
    pct = f"{100 * cfg['target_fraction']:g}%"
    lines = [f"{n_alg} algorithms x {len(cfg['problems'])} problem(s) x {n_seeds} seeds, "
             f"{cfg['n_evals']} evaluations per run; indicators in a normalised space per "
             "problem (below). Medians [IQR] over seeds; baseline "
             f"**{cfg['baseline']}** (two-sided Wilcoxon rank-sum, Holm per problem, "
             f"alpha = {cfg['alpha']:g}; A12 > 0.5: better than the baseline).", "",
             f"| problem | algorithm | HV | IGD+ | evals to {pct} of best HV (runs reached) | "
             "vs baseline: p_Holm (A12) |", "|---|---|---|---|---|---|"]
    for i in range(len(s["problem"])):
        key = (s["problem"][i], s["algorithm"][i])
        test = vs.get(key)
        lines.append(
            f"| {key[0]} | {key[1]} | {s['hv_median'][i]:.4f} [{s['hv_iqr'][i]:.4f}] | "
            f"{_num(s['igd_plus_median'][i], '.4f')} [{_num(s['igd_plus_iqr'][i], '.4f')}] | "
            f"{_evals(s['evals_to_target_median'][i], cfg['n_evals'])} "
            f"({s['n_reached_target'][i]}/"
            f"{s['n_runs'][i]}) | "
            + ("baseline" if test is None else f"{test[0]:.3g} ({test[1]:.2f})") + " |")
    return lines


def best_lines(folder: Path, cfg: dict[str, Any]) -> list[str]:
    """The best algorithm per problem with its tests (``best.csv``, ``best_tests.csv``), and a
    note when too few seeds leave no difference able to be significant."""
    best = read_table_csv(folder / "best.csv")
    bt = read_table_csv(folder / "best_tests.csv")
    lines = ["", "Best algorithm per problem (median final hypervolume; tested against every "
             "other algorithm, one Holm family per problem):", ""]
    for i, prob in enumerate(best["problem"]):
        rows = [j for j in range(len(bt["problem"])) if bt["problem"][j] == prob]
        support = ", ".join(f"{bt['other'][j]} p_Holm = {bt['p_holm'][j]:.2g} "
                            f"(A12 = {bt['a12_best'][j]:.2f})" for j in rows)
        lines.append(f"- **{prob}**: {best['statement'][i]}. Tests: {support}.")
    n_seeds, k = len(cfg["seeds"]), len(cfg["algorithms"]) - 1
    if k * smallest_p_value(n_seeds, n_seeds) > cfg["alpha"]:
        lines += ["", f"Note: with {n_seeds} seeds per algorithm the smallest rank-sum p is "
                  f"{smallest_p_value(n_seeds, n_seeds):.2g}, so after Holm over {k} "
                  "comparison(s) no difference can be significant: add seeds."]
    return lines


def space_lines(folder: Path) -> list[str]:
    """``spaces.csv`` as a table, linking each problem's recorded reference front."""
    sp = read_table_csv(folder / "spaces.csv")
    lines = ["", "Scoring space (record of this run: give `reference_front` and "
             "`reference_point` to score a later run in the same space):", "",
             "| problem | objective | ideal | nadir | HV reference point | policy | "
             "reference front |", "|---|---|---|---|---|---|---|"]
    for i in range(len(sp["problem"])):
        lines.append(f"| {sp['problem'][i]} | {sp['objective'][i]} [{sp['unit'][i]}] | "
                     f"{sp['ideal'][i]:.6g} | {sp['nadir'][i]:.6g} | {sp['ref_point'][i]:.6g} | "
                     f"{sp['policy'][i]} | [`{sp['reference_front'][i]}`]"
                     f"({folder.name}/{sp['reference_front'][i]}) "
                     f"({sp['reference_front_size'][i]} points) |")
    return lines
