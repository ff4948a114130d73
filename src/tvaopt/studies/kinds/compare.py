"""Study kind ``compare``: problems x optimisers x seeds at one evaluation budget (issue 6).

Config keys::

    kind = "compare"
    problems = [{problem = "dmf", speed = 800}, {problem = "dmf_range"}]
    algorithms = ["paper_ga", {name = "nsga3", pop_size = 100}, "random"]
    seeds = {start = 1, count = 10}    # or a list; at least 2 distinct integers >= 0
    n_evals = 3000                     # budget of every run [evaluations]
    record_every = 100                 # indicator checkpoints [evaluations] (n_evals / 50)
    baseline = "paper_ga"              # an algorithm label (default: the first)
    alpha = 0.05                       # family-wise level: Holm per problem and indicator
    margin = 0.1                       # default reference point: nadir + margin * range
    target_fraction = 0.99             # evaluations to reach 99 % of the best final HV
    eaf_pair = ["nsga3", "paper_ga"]   # EAF difference figure (default: best vs baseline)

A problem entry: ``problem``, ``speed`` [rpm] (prescribed-speed problems only), ``label``
(default ``dmf_800rpm`` / ``dmf_range``), ``problem_options`` (load_problem overrides),
``reference_point`` [objective units] and ``reference_front`` (a table CSV with the objectives
as columns, or a :func:`tvaopt.io.write_pareto` front; relative to the config's folder).
Without them the scoring space of a problem is fixed once from the final fronts of all its runs
(:func:`tvaopt.compare.indicators.build_space`); giving an earlier run's
``reference/<label>.csv`` and reference point scores this run in that run's space. An
algorithm entry: a registered name or ``{name, label, <parameters>}`` (labels unique; operator
objects such as ``crossover`` cannot come from a config).

Outputs: ``fronts/<problem>/<algorithm>_seed<k>.csv`` (+ JSON, :func:`tvaopt.io.write_pareto`);
``reference/<problem>.csv`` (reference front), ``spaces.csv`` and ``scoring_spaces.json``
(ideal, nadir, reference point); ``runs.csv`` (final indicators per run); ``traces.csv`` (HV
and IGD+ at every checkpoint); ``summary.csv`` (median and IQR per problem and algorithm,
evaluations to the target); ``tests.csv`` (rank-sum tests against the baseline, Holm, A12);
``best.csv`` and ``best_tests.csv`` (best algorithm per problem, its tests against each other
one); ``timings.json`` (wall times: not in a CSV, so reruns give identical CSVs); figures
``convergence_<problem>.png``, ``igd_plus_<problem>.png``, ``attainment_<problem>.png`` and
``eafdiff_<problem>.png`` (the last two for two-objective problems).
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from tvaopt.compare.algorithms import ALGORITHMS, algorithm_parameters, make_algorithm
from tvaopt.compare.indicators import build_space
from tvaopt.compare.plots import plot_attainment, plot_convergence, plot_eaf_difference
from tvaopt.compare.runner import run_one
from tvaopt.compare.scores import ScoreTable, score_runs
from tvaopt.compare.statistics import (
    best_algorithms,
    compare_to_baseline,
    smallest_p_value,
    summarise,
)
from tvaopt.errors import InputError, unknown_name
from tvaopt.io import (
    PARETO_FORMAT,
    read_json,
    read_metadata,
    read_pareto,
    read_table_csv,
    write_json,
    write_pareto,
    write_table_csv,
)
from tvaopt.plotting import save_figure
from tvaopt.problems import resolve_problem_path
from tvaopt.studies.config import Checker, StudyConfig
from tvaopt.studies.kinds._common import (
    PROBLEM_OPTION_KEYS,
    Task,
    build_problem,
    check_problem,
    problem_kind,
    speed_tag,
)

KEYS = ("problems", "algorithms", "seeds", "n_evals", "record_every", "baseline", "alpha",
        "margin", "target_fraction", "eaf_pair")
PROBLEM_KEYS = ("problem", "speed", "label", "problem_options", "reference_point",
                "reference_front")
#: Parameters that take pymoo operator objects: a config cannot give them.
OPERATOR_PARAMS = frozenset({"crossover", "mutation", "sampling", "selection", "survival",
                             "repair"})
DEFAULT_SEEDS = {"start": 1, "count": 10}
_LABEL = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


# --------------------------------------------------------------------------- validate


def _label(value: Any, key: str, where: str) -> str:
    if not isinstance(value, str) or not _LABEL.match(value):
        raise InputError(key, value, "a label of letters, digits, '_', '.', '-' (a file name)",
                         where=where)
    return value


def _reference_front(path_text: Any, key: str, names: list[str], where: str
                     ) -> tuple[str, list[list[float]]]:
    if not isinstance(path_text, str) or not path_text:
        raise InputError(key, path_text, "a CSV file name", where=where)
    path = Path(path_text)
    if not path.is_absolute():
        path = Path(where).parent / path
    try:
        meta = read_metadata(path) if path.is_file() else None
        if meta is not None and meta.get("format") == PARETO_FORMAT:
            front = read_pareto(path)
            table = {n: front.column(n) for n in front.objective_names}
        else:
            table = read_table_csv(path)
    except (InputError, OSError) as exc:
        raise InputError(key, path_text, f"a readable CSV table ({exc})", where=where) from None
    missing = [n for n in names if n not in table]
    if missing or len(table[names[0]]) == 0:
        raise InputError(key, path_text, "a non-empty CSV with the columns " + ", ".join(names),
                         where=where)
    F = np.column_stack([np.asarray(table[n], dtype=float) for n in names])
    if not np.all(np.isfinite(F)):
        raise InputError(key, path_text, "finite objective values", where=where)
    return path_text, F.tolist()  # as given: the digest covers the values, not where


def _problem_entry(raw: Any, i: int, where: str) -> dict[str, Any]:
    key = f"problems[{i}]"
    sub = Checker(raw, where, prefix=f"{key}.")
    name = sub.str("problem")
    try:
        resolve_problem_path(name)
    except InputError as exc:
        raise InputError(f"{key}.problem", name, exc.allowed, where=where) from None
    opts = sub.table("problem_options", {})
    for k in opts:
        if k not in PROBLEM_OPTION_KEYS:
            raise unknown_name(f"{key}.problem_options", k, PROBLEM_OPTION_KEYS, where=where)
    if problem_kind(name) == "prescribed":
        speed = float(sub.num("speed", positive=True))
    elif sub.has("speed"):
        raise InputError(f"{key}.speed", sub.raw("speed"), f"no speed for the range problem "
                         f"{name!r} (use problem_options.speeds)", where=where)
    else:
        speed = None
    p = check_problem(name, opts, speed, where)
    default_label = name if speed is None else f"{name}_{speed_tag(speed)}"
    label = _label(sub.raw("label", default_label), f"{key}.label", where)
    ref_point = sub.raw("reference_point", None)
    if ref_point is not None:
        if not isinstance(ref_point, list) or len(ref_point) != p.n_obj or not all(
                isinstance(v, int | float) and not isinstance(v, bool) and np.isfinite(v)
                for v in ref_point):
            raise InputError(f"{key}.reference_point", ref_point, f"{p.n_obj} finite numbers "
                             "[objective units: " + ", ".join(p.objective_units) + "]",
                             where=where)
        ref_point = [float(v) for v in ref_point]
    front_file, front = None, None
    if sub.has("reference_front"):
        front_file, front = _reference_front(sub.raw("reference_front"),
                                             f"{key}.reference_front",
                                             list(p.objective_names), where)
    sub.finish(PROBLEM_KEYS)
    return {"problem": name, "speed": speed, "label": label, "problem_options": opts,
            "reference_point": ref_point, "reference_front_file": front_file,
            "reference_front": front, "n_obj": p.n_obj, "constrained": p.n_ieq_constr > 0}


def _algorithm_entry(raw: Any, i: int, where: str, n_objs: set[int]) -> dict[str, Any]:
    key = f"algorithms[{i}]"
    if isinstance(raw, str):
        name, params = raw, {}
        label = raw
    elif isinstance(raw, dict):
        params = dict(raw)
        name = params.pop("name", None)
        if not isinstance(name, str):
            raise InputError(f"{key}.name", name, "an algorithm name", where=where)
        label = params.pop("label", name)
    else:
        raise InputError(key, raw, "an algorithm name or a table {name = ..., ...}",
                         where=where)
    if name not in ALGORITHMS:
        raise unknown_name(key if isinstance(raw, str) else f"{key}.name", name, ALGORITHMS,
                           where=where)
    allowed = [a for a in algorithm_parameters(name) if a not in OPERATOR_PARAMS]
    for p in params:
        if p not in allowed:
            raise InputError(f"{key}.{p}", params[p], f"a parameter of {name} settable from a "
                             "config: " + ", ".join(["label", *allowed]), where=where)
    for n_obj in sorted(n_objs):  # bad values fail now, not after hours of other runs
        try:
            make_algorithm(name, n_obj, **params)
        except InputError as exc:
            raise InputError(f"{key}.{exc.field}", exc.value, exc.allowed, where=where) from None
    return {"name": name, "label": _label(label, f"{key}.label", where), "params": params}


def _seeds(ck: Checker) -> list[int]:
    raw = ck.raw("seeds", DEFAULT_SEEDS)
    if isinstance(raw, dict):
        sub = Checker(raw, ck.where, prefix="seeds.")
        start = sub.num("start", 1, integer=True, minimum=0)
        count = sub.num("count", integer=True, minimum=2)
        sub.finish(("start", "count"))
        return list(range(start, start + count))
    if not isinstance(raw, list) or len(raw) < 2 or any(
            isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in raw):
        raise InputError("seeds", raw, "{start, count} or a list of at least 2 integers >= 0 "
                         "(0 is a seed)", where=ck.where)
    if len(set(raw)) != len(raw):
        raise InputError("seeds", raw, "distinct seeds", where=ck.where)
    return list(raw)


def validate(ck: Checker) -> tuple[dict[str, Any], tuple[str, ...]]:
    where = ck.where
    problems = [_problem_entry(p, i, where) for i, p in enumerate(ck.list("problems",
                                                                            item="table"))]
    labels = [p["label"] for p in problems]
    if len(set(labels)) != len(labels):
        raise InputError("problems", labels, "problems with distinct labels (set label)",
                         where=where)
    n_objs = {p["n_obj"] for p in problems}
    algorithms = [_algorithm_entry(a, i, where, n_objs)
                  for i, a in enumerate(ck.list("algorithms", item="algorithm"))]
    alabels = [a["label"] for a in algorithms]
    if len(set(alabels)) != len(alabels):
        raise InputError("algorithms", alabels, "algorithms with distinct labels (set label)",
                         where=where)
    for i, a in enumerate(algorithms):
        bad = [p["label"] for p in problems if p["constrained"]]
        if a["name"] == "moead" and bad:
            raise InputError(f"algorithms[{i}]", "moead", "an algorithm that handles "
                             f"constraints (MOEA/D does not; constrained: {', '.join(bad)})",
                             where=where)
    if len(algorithms) < 2:
        raise InputError("algorithms", alabels, "at least 2 algorithms to compare", where=where)
    seeds = _seeds(ck)
    n_evals = int(ck.num("n_evals", positive=True, integer=True))
    record_every = int(ck.num("record_every", max(1, n_evals // 50), positive=True,
                              integer=True))
    baseline = ck.str("baseline", alabels[0])
    if baseline not in alabels:
        raise unknown_name("baseline", baseline, alabels, where=where)
    alpha = float(ck.num("alpha", 0.05, positive=True))
    if not alpha < 1:
        raise InputError("alpha", alpha, "a number in (0, 1)", where=where)
    margin = float(ck.num("margin", 0.1, minimum=0))
    target = float(ck.num("target_fraction", 0.99, positive=True))
    if target > 1:
        raise InputError("target_fraction", target, "a number in (0, 1]", where=where)
    pair = ck.raw("eaf_pair", None)
    if pair is not None and (not isinstance(pair, list) or len(pair) != 2
                             or len(set(pair)) != 2 or not set(pair) <= set(alabels)):
        raise InputError("eaf_pair", pair, "two different algorithm labels of: "
                         + ", ".join(alabels), where=where)
    ck.finish(KEYS)
    for p in problems:
        del p["n_obj"], p["constrained"]
    return {"problems": problems, "algorithms": algorithms, "seeds": seeds,
            "n_evals": n_evals, "record_every": record_every, "baseline": baseline,
            "alpha": alpha, "margin": margin, "target_fraction": target,
            "eaf_pair": pair}, ()


# --------------------------------------------------------------------------- tasks


def run_compare(problem: str, opts: dict[str, Any], speed: float | None, problem_label: str,
                algorithm: str, params: dict[str, Any], algorithm_label: str, seed: int,
                n_evals: int, record_every: int, progress: Any = None) -> dict[str, Any]:
    """One seeded run at the study's budget (a task): the record, labelled for the study."""
    p = build_problem(problem, opts, speed)
    rec = run_one(p, algorithm, params, seed, n_evals, record_every=record_every,
                  problem_name=problem_label, on_generation=progress)
    return {"record": replace(rec, algorithm=algorithm_label), "n_failed": p.n_failed}


def tasks(cfg: StudyConfig, out_root: Path) -> list[Task]:
    d = cfg.data
    return [Task(run_compare, (p["problem"], p["problem_options"], p["speed"], p["label"],
                               a["name"], a["params"], a["label"], seed, d["n_evals"],
                               d["record_every"]),
                 f"{p['label']} {a['label']} seed {seed}", total=d["n_evals"])
            for p in d["problems"] for a in d["algorithms"] for seed in d["seeds"]]


# --------------------------------------------------------------------------- write


def _space_rows(entry: dict[str, Any], prob: Any, space: Any, front_file: str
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


def _eaf_pair(cfg: StudyConfig, table: ScoreTable, best: str, problem: str) -> tuple[str, str]:
    d = cfg.data
    if d["eaf_pair"] is not None:
        return d["eaf_pair"][0], d["eaf_pair"][1]
    if best != d["baseline"]:
        return best, d["baseline"]
    medians = {r.algorithm: r.hv_median for r in summarise(table) if r.problem == problem}
    runner_up = max((a for a in medians if a != best), key=lambda a: (medians[a], a))
    return runner_up, best


def _figures(cfg: StudyConfig, table: ScoreTable, records: list[Any], label: str, prob: Any,
             best: str, folder: Path) -> list[str]:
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


def write(cfg: StudyConfig, results: list[dict[str, Any]], out_root: Path, folder: Path
          ) -> dict[str, Any]:
    d = cfg.data
    records = [r["record"] for r in results]
    problems = {p["label"]: (p, build_problem(p["problem"], p["problem_options"], p["speed"]))
                for p in d["problems"]}
    spaces = {label: build_space([r.F for r in records if r.problem == label],
                                 margin=d["margin"], ref_point=entry["reference_point"],
                                 reference=entry["reference_front"])
              for label, (entry, _) in problems.items()}
    table = score_runs(records, spaces=spaces, target_fraction=d["target_fraction"])
    meta = {"study": cfg.name, "n_evals": d["n_evals"], "record_every": d["record_every"],
            "seeds": d["seeds"], "baseline": d["baseline"], "alpha": d["alpha"],
            "target_fraction": d["target_fraction"]}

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

    run_rows, trace_rows, timings = [], [], []
    for res, score in zip(results, table.scores, strict=True):
        r = res["record"]
        entry, prob = problems[r.problem]
        name = f"fronts/{r.problem}/{r.algorithm}_seed{r.seed}.csv"
        alg = next(a for a in d["algorithms"] if a["label"] == r.algorithm)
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
             for c in compare_to_baseline(table, d["baseline"], indicator=ind, alpha=d["alpha"])]
    write_table_csv(folder / "tests.csv", [
        {"problem": c.problem, "indicator": c.indicator, "algorithm": c.algorithm,
         "baseline": c.baseline, "n": c.n, "n_baseline": c.n_baseline, "median": c.median,
         "median_baseline": c.median_baseline, "U": c.statistic, "p_value": c.p_value,
         "p_holm": c.p_holm, "a12": c.a12, "magnitude": c.magnitude,
         "significant": c.significant, "verdict": c.verdict} for c in tests],
        metadata={**meta, "test": "two-sided Wilcoxon rank-sum, Holm per problem and "
                  "indicator; a12 > 0.5: the algorithm is better than the baseline"})
    best = best_algorithms(table, indicator="hv", alpha=d["alpha"])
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

    figures = []
    for b in best:
        figures += _figures(cfg, table, records, b.problem, problems[b.problem][1],
                            b.algorithm, folder)
    return {"figures": figures,
            "tables": ["summary.csv", "tests.csv", "best.csv", "best_tests.csv",
                       "spaces.csv", "runs.csv", "traces.csv"],
            "n_runs": len(records), "best": {b.problem: b.statement for b in best}}


# --------------------------------------------------------------------------- report


def _num(v: float, fmt: str = ".4g") -> str:
    return "-" if not np.isfinite(v) else format(v, fmt)


def _evals(v: float, budget: int) -> str:
    """Median evaluations to the target; not reached by the median run: beyond the budget."""
    return f"> {budget}" if v == np.inf else _num(v, ".0f")


def report_lines(folder: Path, manifest: dict[str, Any]) -> list[str]:
    """The summary table, the best algorithm per problem with its tests, the scoring space."""
    cfg = read_json(folder / "config.json")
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
    best = read_table_csv(folder / "best.csv")
    bt = read_table_csv(folder / "best_tests.csv")
    lines += ["", "Best algorithm per problem (median final hypervolume; tested against every "
              "other algorithm, one Holm family per problem):", ""]
    for i, prob in enumerate(best["problem"]):
        rows = [j for j in range(len(bt["problem"])) if bt["problem"][j] == prob]
        support = ", ".join(f"{bt['other'][j]} p_Holm = {bt['p_holm'][j]:.2g} "
                            f"(A12 = {bt['a12_best'][j]:.2f})" for j in rows)
        lines.append(f"- **{prob}**: {best['statement'][i]}. Tests: {support}.")
    k = n_alg - 1
    if k * smallest_p_value(n_seeds, n_seeds) > cfg["alpha"]:
        lines += ["", f"Note: with {n_seeds} seeds per algorithm the smallest rank-sum p is "
                  f"{smallest_p_value(n_seeds, n_seeds):.2g}, so after Holm over {k} "
                  "comparison(s) no difference can be significant: add seeds."]
    sp = read_table_csv(folder / "spaces.csv")
    lines += ["", "Scoring space (record of this run: give `reference_front` and "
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
