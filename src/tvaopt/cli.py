"""The ``tvaopt`` command line: a thin layer over :mod:`tvaopt.studies` and the problems.

Exit codes: 0 success; 1 a numerical failure; 2 bad input (one line: file, key, value and
what is allowed; no traceback); 130 interrupted (finished studies are kept, the running one
leaves no files); 141 (128 + SIGPIPE, as for other tools) when the reader of the output
closed the pipe, without a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Sequence
from typing import Any

from tvaopt._collector import skip_exit_collections
from tvaopt.errors import InputError, SimulationError

EXIT_OK, EXIT_FAILURE, EXIT_INPUT, EXIT_INTERRUPTED, EXIT_PIPE = 0, 1, 2, 130, 141


EXAMPLES = """examples:
  tvaopt list                                   problems, algorithms, measures, study kinds
  tvaopt evaluate dmf --speed 800               the nominal design's objectives at 800 rpm
  tvaopt evaluate dmf --speed 800 --design k1=12732,c1=30,Jp=1.8,Js=0.9 --set kv=6e4
  tvaopt evaluate dmf_range --measures std_Tg,ptp_twist --json
  tvaopt schema pareto                          every key of a pareto config
  tvaopt validate configs/paper                 check configs, run nothing
  tvaopt run configs/paper --out runs/paper     the paper's 13 studies (about 1 min)
  tvaopt explore runs/paper                     runs/paper/explorer.html, open in a browser
  tvaopt report runs/paper                      rewrite runs/paper/report.md

exit codes: 0 done, 1 numerical failure, 2 bad input, 130 interrupted,
141 output pipe closed (e.g. tvaopt list | head)
"""


def _parser() -> argparse.ArgumentParser:
    from tvaopt import __version__
    ap = argparse.ArgumentParser(prog="tvaopt", description="Design optimisation of torsional "
                                 "vibration absorbers (Berbyuk 2019).", epilog=EXAMPLES,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=f"tvaopt {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    r = sub.add_parser("run", help="run study configs (files or folders)")
    r.add_argument("configs", nargs="+")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--workers", type=int, default=None,
                   help="local processes (default: CPU count; 1 = in this process)")
    r.add_argument("--dask", default=None, metavar="ADDRESS",
                   help="run tasks on an existing Dask scheduler")
    r.add_argument("--force", action="store_true", help="recompute finished studies")
    r.add_argument("--quiet", "-q", action="store_true",
                   help="no progress bars (results and the report path are still printed; "
                        "there are no bars either when stderr is not a terminal)")
    e = sub.add_parser("evaluate", help="measures of one design")
    e.add_argument("problem")
    e.add_argument("--design", default="nominal",
                   help="a named design, or name=value pairs: k1=12732,c1=30,Jp=1.8,Js=0.9")
    e.add_argument("--speed", type=float, default=None,
                   help="engine speed [rpm] (required by prescribed-speed problems whose file "
                        "gives none)")
    e.add_argument("--set", default=None, metavar="NAME=VALUE,...",
                   help="fixed model parameters, e.g. kv=6e4,cv=0.2 [their SI units]")
    e.add_argument("--measures", default=None,
                   help="comma-separated measure names (default: the problem's objectives)")
    e.add_argument("--solver", default=None, choices=("exact", "compiled", "ivp", "steady"))
    e.add_argument("--json", action="store_true", help="print JSON")
    sub.add_parser("list", help="problems (and where each comes from), models, algorithms, "
                   "measures and study kinds")
    sh = sub.add_parser("show", help="print the network of a model or a problem: inertias, "
                        "couplings, signals, parameters")
    sh.add_argument("name", metavar="MODEL_OR_PROBLEM", help="a model name, a problem name or "
                    "a problem file")
    sc = sub.add_parser("schema", help="every config key: type, default and meaning")
    sc.add_argument("kind", nargs="?", default=None, help="a study kind (default: all)")
    v = sub.add_parser("validate", help="check configs without running them (the checks of "
                       "run: nothing that run would reject passes)")
    v.add_argument("configs", nargs="+")
    v.add_argument("--out", default=None, help="the run folder: studies finished there may be "
                   "read by the configs (as run --out would allow)")
    ex = sub.add_parser("explore", help="write the interactive front explorer of a run")
    ex.add_argument("run_dir", metavar="RUN_DIR")
    ex.add_argument("--out", default=None, help="HTML file (default: RUN_DIR/explorer.html)")
    ex.add_argument("--max-designs", type=int, default=40,
                    help="designs with curves per front, evenly spread along it (default 40)")
    rp = sub.add_parser("report", help="(re)write report.md of an output folder")
    rp.add_argument("out")
    return ap


def _pairs(text: str, option: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for part in text.split(","):
        key, sep, val = part.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(option, part, "name=value pairs separated by commas")
        if key in out:
            raise InputError(option, text, f"each name once ({key} is given twice)")
        try:
            out[key] = float(val)
        except ValueError:
            raise InputError(f"{option} {key}", val, "a number") from None
    return out


def _parse_design(text: str) -> str | dict[str, float]:
    return text if "=" not in text else _pairs(text, "--design")


def _evaluate(args: argparse.Namespace) -> int:
    from tvaopt.problems import load_problem, resolve_problem_path
    from tvaopt.problems.spec import load_spec
    from tvaopt.studies.designs import check_design_values
    kw: dict[str, Any] = {}
    spec = load_spec(resolve_problem_path(args.problem))
    if args.speed is not None:
        kw["speed"] = args.speed
    elif spec.kind == "prescribed" and spec.speed is None:
        raise InputError("--speed", None, "an engine speed [rpm] for the prescribed-speed "
                         f"problem {spec.name!r}, e.g. tvaopt evaluate {args.problem} "
                         "--speed 800")
    if args.solver:
        kw["solver"] = args.solver
    if args.measures:
        kw["objectives"] = [m.strip() for m in args.measures.split(",") if m.strip()]
    if args.set:
        kw["parameters"] = _pairs(args.set, "--set")
    try:
        p = load_problem(spec, **kw)
    except InputError as exc:
        if exc.field.startswith("parameters"):
            raise InputError("--set", exc.value, exc.allowed) from None
        raise
    design = _parse_design(args.design)
    if not isinstance(design, str):
        check_design_values(design, p.var_names, "--design")
    x = p.design_vector(design)
    values = p.measure(x[None], p.objective_names)[0]
    result = {"problem": p.name, "speed_rpm": p.spec.speed,
              "design": dict(zip(p.var_names, x.tolist(), strict=True)),
              "parameters": dict(p.spec.parameters),
              "measures": {m: {"value": float(v), "unit": u} for m, v, u in
                           zip(p.objective_names, values, p.objective_units, strict=True)}}
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        where = (f"at {p.spec.speed:g} rpm" if p.spec.kind == "prescribed" else
                 f"integrated over {p.speeds[0]:g}-{p.speeds[-1]:g} rpm")
        print(f"{p.name} {where}: " + ", ".join(f"{k}={v:g}" for k, v in result["design"].items())
              + "; fixed " + ", ".join(f"{k}={v:g}" for k, v in result["parameters"].items()))
        width = max(len(m) for m in p.objective_names)
        for m, d in result["measures"].items():
            print(f"  {m:<{width}}  {d['value']:.6g} {d['unit']}")
    return EXIT_OK


def _schema(kind: str | None) -> int:
    from tvaopt.errors import unknown_name
    from tvaopt.studies import KINDS
    from tvaopt.studies.kinds import kind_module
    from tvaopt.studies.schema import COMMON, describe
    if kind is not None and kind not in KINDS:
        raise unknown_name("KIND", kind, KINDS)
    print("keys of every study config:")
    print("\n".join(describe(COMMON)))
    for k in [kind] if kind else list(KINDS):
        mod = kind_module(k)
        print(f"\nkind = \"{k}\": {(mod.__doc__ or '').strip().splitlines()[0]}")
        print("\n".join(describe(mod.SCHEMA)))
    return EXIT_OK


def _list() -> int:
    from tvaopt.compare.algorithms import ALGORITHMS
    from tvaopt.measures import STATS
    from tvaopt.model import MODELS, get_model, model_names
    from tvaopt.problems import list_problems, problem_source
    from tvaopt.studies import KINDS
    print("problems (name, where it comes from, file):")
    for name, path in list_problems().items():
        print(f"  {name:<22} {problem_source(path):<15} {path}")
    print("models (built-in, or plugin through the tvaopt.models entry point):")
    for m in model_names():
        origin = "built-in" if m in MODELS else "plugin"
        print(f"  {m:<22} {origin:<15} signals: " + ", ".join(get_model(m).signal_names))
    print("algorithms: " + ", ".join(ALGORITHMS))
    print("measures: <stat>_<signal>, stat one of " + ", ".join(STATS))
    print("study kinds: " + ", ".join(KINDS))
    return EXIT_OK


def _show(name: str) -> int:
    from tvaopt.model import get_model, model_names
    from tvaopt.model.schema import describe
    if name in model_names():
        print("\n".join(describe(get_model(name))))
        return EXIT_OK
    from tvaopt.problems import resolve_problem_path
    from tvaopt.problems.spec import load_spec
    try:
        spec = load_spec(resolve_problem_path(name))
    except InputError as exc:
        raise InputError("MODEL_OR_PROBLEM", name, "a model (" + ", ".join(model_names())
                         + ") or " + exc.allowed) from None
    print(f"problem {spec.name} ({spec.kind}, {spec.source})")
    print("\n".join(describe(spec.model, spec.parameters,
                             {v.name: (v.lower, v.upper) for v in spec.variables})))
    return EXIT_OK


def _dispatch(args: argparse.Namespace) -> int:
    if args.command == "run":
        from tvaopt._collector import collector_paused
        with collector_paused():  # the modules' objects live for the whole run
            from tvaopt.studies import run
        outcomes = run(args.configs, args.out, workers=args.workers, dask=args.dask,
                       force=args.force, quiet=args.quiet)
        for o in outcomes:
            print(f"{o.name}: {o.status}" + (f" ({o.seconds:.1f} s)" if o.seconds else ""))
        print(f"report: {args.out}/report.md")
        return EXIT_OK
    if args.command == "schema":
        return _schema(args.kind)
    if args.command == "show":
        return _show(args.name)
    if args.command == "explore":
        from tvaopt.explorer import write_run_explorer
        if args.max_designs < 1:
            raise InputError("--max-designs", args.max_designs, "an integer >= 1")
        print(write_run_explorer(args.run_dir, args.out, max_designs=args.max_designs))
        return EXIT_OK
    if args.command == "evaluate":
        return _evaluate(args)
    if args.command == "list":
        return _list()
    if args.command == "validate":
        from tvaopt.studies import load_configs
        configs = load_configs(args.configs, out=args.out)
        for c in configs:
            print(f"ok: {c.path} ({c.kind} study {c.name!r})")
        return EXIT_OK
    if args.command == "report":
        from pathlib import Path

        from tvaopt.studies import write_report
        print(write_report(Path(args.out)))
        return EXIT_OK
    raise AssertionError(args.command)  # argparse allows only the commands above


def _closed_pipe() -> int:
    """The reader of our output went away (``tvaopt list | head``): stop quietly, and keep
    Python from failing again when it flushes stdout at exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    with contextlib.suppress(OSError, ValueError):
        os.dup2(devnull, sys.stdout.fileno())
    return EXIT_PIPE


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tvaopt`` console script."""
    args = _parser().parse_args(argv)
    try:
        code = _dispatch(args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        return _closed_pipe()
    except InputError as exc:
        print(f"tvaopt: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except SimulationError as exc:
        print(f"tvaopt: numerical failure: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print("tvaopt: interrupted; finished studies are kept, re-run to complete",
              file=sys.stderr)
        return EXIT_INTERRUPTED


def console() -> None:
    """The ``tvaopt`` command: :func:`main`, then exit with its code.

    After a Ctrl-C the process ends at once (``os._exit``, streams flushed): the workers are
    already terminated and the partial folders removed, and the interpreter's own exit could
    wait on the process pool's manager thread for a worker that no longer answers. Otherwise
    the exit skips the collector's walks over what is still alive
    (:func:`tvaopt._collector.skip_exit_collections`: 0.5 s after a paper run).
    """
    code = main()
    if code == EXIT_INTERRUPTED:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    skip_exit_collections()
    sys.exit(code)


if __name__ == "__main__":
    console()
