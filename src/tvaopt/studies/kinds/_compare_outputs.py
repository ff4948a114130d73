"""Files and figures of the ``compare`` study: the scoring spaces, the runs and their traces,
the statistics tables and the per-problem figures (written by
:func:`tvaopt.studies.kinds.compare.write`; the file list is in that module's docstring)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from tvaopt.compare.indicators import ObjectiveSpace
from tvaopt.compare.plots import plot_attainment, plot_convergence, plot_eaf_difference
from tvaopt.compare.scores import ScoreTable
from tvaopt.compare.statistics import (
    BestAlgorithm,
    best_algorithms,
    compare_to_baseline,
    summarise,
)
from tvaopt.io import write_json, write_pareto, write_table_csv
from tvaopt.plotting import save_figure
from tvaopt.studies.config import StudyConfig

#: ``{problem label: (config entry, built problem)}``
Problems = dict[str, tuple[dict[str, Any], Any]]


def _space_rows(entry: dict[str, Any], prob: Any, space: ObjectiveSpace, front_file: str
                ) -> list[dict[str, Any]]:
    rec = space.to_dict()
    return [{"problem": entry["label"], "objective": obj, "unit": unit,
             "ideal": float(space.ideal[j]), "nadir": float(space.nadir[j]),
             "ref_point": float(rec["ref_point"][j]),
             "ref_point_normalised": float(space.ref_point[j]), "policy": space.policy,
             "reference_front_size": len(space.reference_front),
             "reference_front": front_file}
            for j, (obj, unit) in enumerate(zip(prob.objective_names, prob.objective_units,
                                                strict=True))]


def write_spaces(folder: Path, problems: Problems, spaces: dict[str, ObjectiveSpace],
                 meta: dict[str, Any]) -> None:
    """``reference/<problem>.csv``, ``spaces.csv`` and ``scoring_spaces.json``: the space each
    problem is scored in, recorded so a later run can be scored in the same one."""
    space_rows, space_json = [], {}
    for label, (entry, prob) in problems.items():
        space = spaces[label]
        R = space.reference_front[np.lexsort(space.reference_front.T[::-1])]
        write_table_csv(folder / "reference" / f"{label}.csv",
                        {n: R[:, j] for j, n in enumerate(prob.objective_names)},
                        units=dict(zip(prob.objective_names, prob.objective_units, strict=True)),
                        metadata={**meta, "problem": prob.metadata(), "space": space.to_dict(),
                                  "given_reference_front": entry["reference_front_file"]})
        space_rows += _space_rows(entry, prob, space, f"reference/{label}.csv")
        space_json[label] = {**space.to_dict(), "objectives": list(prob.objective_names),
                             "units": list(prob.objective_units),
                             "reference_front": f"reference/{label}.csv",
                             "given_reference_front": entry["reference_front_file"]}
    write_table_csv(folder / "spaces.csv", space_rows, metadata=meta)
    write_json(folder / "scoring_spaces.json", space_json)  # spaces.json is the CSV sidecar


def write_runs(folder: Path, results: list[dict[str, Any]], table: ScoreTable,
               problems: Problems, algorithms: list[dict[str, Any]], meta: dict[str, Any]
               ) -> None:
    """``fronts/<problem>/<algorithm>_seed<k>.csv``, ``runs.csv``, ``traces.csv`` and
    ``timings.json`` (wall times kept out of the CSVs, so reruns give identical CSVs)."""
    run_rows, trace_rows, timings = [], [], []
    for res, score in zip(results, table.scores, strict=True):
        r = res["record"]
        prob = problems[r.problem][1]
        name = f"fronts/{r.problem}/{r.algorithm}_seed{r.seed}.csv"
        alg = next(a for a in algorithms if a["label"] == r.algorithm)
        write_pareto(SimpleNamespace(X=r.X, F=r.F, exec_time=r.wall_time), folder / name,
                     problem=prob, seed=r.seed, extra_metadata={
                         **meta, "problem_label": r.problem, "algorithm": alg["name"],
                         "algorithm_label": r.algorithm, "algorithm_params": alg["params"],
                         "n_evals_used": r.n_evals_used, "failed_simulations": res["n_failed"]})
        run_rows.append({"problem": r.problem, "algorithm": r.algorithm, "seed": r.seed,
                         "hv": score.hv, "igd_plus": score.igd_plus,
                         "evals_to_target": score.evals_to_target, "n_points": len(r.F),
                         "n_evals": r.n_evals, "n_evals_used": r.n_evals_used,
                         "failed_simulations": res["n_failed"], "front": name})
        trace_rows += [{"problem": r.problem, "algorithm": r.algorithm, "seed": r.seed,
                        "n_eval": int(n), "hv": float(h), "igd_plus": float(g)}
                       for n, h, g in zip(score.n_eval, score.hv_trace, score.igd_plus_trace,
                                          strict=True)]
        timings.append({"problem": r.problem, "algorithm": r.algorithm, "seed": r.seed,
                        "wall_time_s": r.wall_time})
    write_table_csv(folder / "runs.csv", run_rows, units={"evals_to_target": "evaluations"},
                    metadata=meta)
    write_table_csv(folder / "traces.csv", trace_rows, units={"n_eval": "evaluations"},
                    metadata=meta)
    write_json(folder / "timings.json", {"runs": timings,
                                         "total_s": float(sum(t["wall_time_s"]
                                                              for t in timings))})


def write_statistics(folder: Path, table: ScoreTable, baseline: str, alpha: float,
                     meta: dict[str, Any]) -> list[BestAlgorithm]:
    """``summary.csv``, ``tests.csv`` (against the baseline), ``best.csv`` and
    ``best_tests.csv`` (the best algorithm per problem against each other one); the best."""
    write_table_csv(folder / "summary.csv", [
        {"problem": s.problem, "algorithm": s.algorithm, "n_runs": s.n_runs,
         "hv_median": s.hv_median, "hv_q1": s.hv_q1, "hv_q3": s.hv_q3, "hv_iqr": s.hv_iqr,
         "igd_plus_median": s.igd_plus_median, "igd_plus_q1": s.igd_plus_q1,
         "igd_plus_q3": s.igd_plus_q3, "igd_plus_iqr": s.igd_plus_iqr,
         "hv_target": table.targets[s.problem],
         "evals_to_target_median": s.evals_to_target_median, "n_reached_target": s.n_reached}
        for s in summarise(table)], units={"evals_to_target_median": "evaluations"},
        metadata=meta)
    tests = [c for ind in ("hv", "igd_plus")
             for c in compare_to_baseline(table, baseline, indicator=ind, alpha=alpha)]
    write_table_csv(folder / "tests.csv", [
        {"problem": c.problem, "indicator": c.indicator, "algorithm": c.algorithm,
         "baseline": c.baseline, "n": c.n, "n_baseline": c.n_baseline, "median": c.median,
         "median_baseline": c.median_baseline, "U": c.statistic, "p_value": c.p_value,
         "p_holm": c.p_holm, "a12": c.a12, "magnitude": c.magnitude,
         "significant": c.significant, "verdict": c.verdict} for c in tests],
        metadata={**meta, "test": "two-sided Wilcoxon rank-sum, Holm per problem and "
                  "indicator; a12 > 0.5: the algorithm is better than the baseline"})
    best = best_algorithms(table, indicator="hv", alpha=alpha)
    flip = {"worse": "better", "better": "worse"}
    write_table_csv(folder / "best.csv", [
        {"problem": b.problem, "algorithm": b.algorithm, "indicator": b.indicator,
         "median": b.median, "better_than": ";".join(b.better_than),
         "not_different_from": ";".join(b.not_different_from),
         "worse_than": ";".join(b.worse_than), "statement": b.statement} for b in best],
        metadata=meta)
    write_table_csv(folder / "best_tests.csv", [
        {"problem": c.problem, "best": c.baseline, "other": c.algorithm,
         "indicator": c.indicator, "median_best": c.median_baseline, "median_other": c.median,
         "p_value": c.p_value, "p_holm": c.p_holm, "a12_best": 1.0 - c.a12,
         "magnitude": c.magnitude, "verdict_best": flip.get(c.verdict, c.verdict)}
        for b in best for c in b.comparisons],
        metadata={**meta, "test": "the best algorithm (median HV) against each other one, "
                  "one Holm family per problem; a12_best > 0.5: the best is better"})
    return best


def _eaf_pair(cfg: StudyConfig, table: ScoreTable, best: str, problem: str) -> tuple[str, str]:
    d = cfg.data
    if d["eaf_pair"] is not None:
        return d["eaf_pair"][0], d["eaf_pair"][1]
    if best != d["baseline"]:
        return best, d["baseline"]
    medians = {r.algorithm: r.hv_median for r in summarise(table) if r.problem == problem}
    runner_up = max((a for a in medians if a != best), key=lambda a: (medians[a], a))
    return runner_up, best


def write_figures(cfg: StudyConfig, table: ScoreTable, records: list[Any], label: str,
                  prob: Any, best: str, folder: Path) -> list[str]:
    """One problem's figures: convergence of HV and IGD+; for two objectives, the median
    attainment surfaces and the EAF difference of the ``eaf_pair``. Their file names."""
    out = []
    for indicator, stem, ylabel in (("hv", "convergence", "hypervolume (normalised)"),
                                    ("igd_plus", "igd_plus", "IGD+ (normalised)")):
        fig = plot_convergence(table.traces(label, indicator), ylabel=ylabel,
                               title=f"{label}: {ylabel}, median and IQR over seeds")
        save_figure(fig, folder / f"{stem}_{label}.png")
        out.append(f"{stem}_{label}.png")
    if prob.n_obj != 2:
        return out
    fronts: dict[str, list[np.ndarray]] = {}
    for r in records:
        if r.problem == label:
            fronts.setdefault(r.algorithm, []).append(r.F)
    fronts = {a: f for a, f in fronts.items() if all(len(F) for F in f)}  # EAF needs points
    axes = tuple(f"{n} [{u}]" for n, u in zip(prob.objective_names, prob.objective_units,
                                              strict=True))
    if fronts:
        space = table.spaces[label]
        fig = plot_attainment(fronts, reference=space.reference_front, labels=axes,
                              title=f"{label}: median attainment surfaces (HV box)")
        # the box that counts for the hypervolume: a far-off surface (random search) would
        # otherwise squash the others onto the reference front
        lo = space.ideal - 0.05 * space.span
        hi = space.ideal + space.ref_point * space.span
        fig.axes[0].set_xlim(lo[0], hi[0])
        fig.axes[0].set_ylim(lo[1], hi[1])
        save_figure(fig, folder / f"attainment_{label}.png")
        out.append(f"attainment_{label}.png")
    a, b = _eaf_pair(cfg, table, best, label)
    if a in fronts and b in fronts:
        fig = plot_eaf_difference(fronts[a], fronts[b], names=(a, b), labels=axes)
        fig.suptitle(f"{label}: EAF difference, {a} vs {b}")
        save_figure(fig, folder / f"eafdiff_{label}.png")
        out.append(f"eafdiff_{label}.png")
    return out
