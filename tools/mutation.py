"""Mutation testing of tvaopt: does the test suite catch plausible one-line bugs?

Two kinds of mutants:

- hand-written ones (``tools/mutants_hand.toml``: file, exact original snippet, replacement,
  description), e.g. the bugs issue 14 found alive; a snippet that no longer occurs exactly
  once in its file is reported ``stale``, never silently skipped;
- operator mutants generated from the AST (``tools/mutation_ops.py``) over ``solvers/``,
  ``measures.py``, ``model/``, ``problems/`` and ``sensitivity/mdr.py``; ``--sample N`` takes
  N of them at random with a fixed ``--seed``.

Each mutant is applied to a temporary copy of the repository (the work tree is never
touched) and the tests mapped to the mutated file (``TEST_MAP``) run with ``pytest -x -q``
against that copy. Killed = a test failed (or the run timed out); survived = all passed.
Mutants listed in ``tools/mutants_equivalent.toml`` (with the lines they change and the reason)
are not run; an entry whose lines are no longer those of its id's mutant is stale: reported,
not honoured.

Usage::

    python tools/mutation.py                 # hand mutants + 40 sampled operator mutants
    python tools/mutation.py --sample 200 --seed 3 --jobs 2 --out mutation.json
    python tools/mutation.py --hand-only     # just the hand-written list
    python tools/mutation.py --list          # every mutant id, and the equivalent ones
    python tools/mutation.py --check-map     # test files all mapped, equivalent list current
    python tools/mutation.py --stub ID       # an entry for the equivalent list, but its reason
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mutation_ops import Mutant, generate, parses

ROOT = Path(__file__).resolve().parents[1]
HAND = ROOT / "tools" / "mutants_hand.toml"
EQUIVALENT = ROOT / "tools" / "mutants_equivalent.toml"
AUTO_TARGETS = ("src/tvaopt/solvers/*.py", "src/tvaopt/measures.py", "src/tvaopt/model/*.py",
                "src/tvaopt/problems/*.py", "src/tvaopt/sensitivity/mdr.py")
COPY = ("src", "problems", "configs", "tests", "pyproject.toml", "README.md")

PHYSICS = ["tests/test_value_types.py", "tests/test_modal_oracle.py",
           "tests/test_oracles_time_domain.py",
           "tests/test_oracles_two_stage.py",
           "tests/test_cross_validation.py", "tests/test_model.py", "tests/test_measures.py",
           "tests/test_energy.py", "tests/test_modal.py", "tests/test_reproduction.py",
           "tests/test_input_errors.py", "tests/problems/test_range_quadrature.py",
           "tests/test_exact_chunking.py", "tests/test_simulate_inputs.py",
           # on main since this list was written (files that do not exist are left out)
           "tests/test_networks.py", "tests/test_cpva.py", "tests/test_plugins.py",
           "tests/test_readme_network.py", "tests/test_kernels.py", "tests/test_qep.py",
           "tests/test_extrema.py", "tests/outputs/test_orders.py", "tests/test_kernel_bounds.py",
           "tests/test_friction.py", "tests/test_compiled.py",
           "tests/test_compiled_agreement.py", "tests/hardening/test_extreme_designs.py",
           "tests/hardening/test_range_ends.py"]  # input checks at their ranges' ends
PROBLEMS = ["tests/test_paper_data.py", "tests/problems", "tests/test_input_errors.py",
            "tests/hardening/test_range_ends.py",
            "tests/hardening/test_api_inputs.py",  # load_problem's and the API's bad inputs
            "tests/sensitivity/test_gsa_problems.py", "tests/studies/test_configs.py",
            "tests/hardening/test_validate_equals_run.py"]  # every bad config, one line each
TEST_MAP: list[tuple[str, list[str]]] = [
    # (glob of the mutated file, tests to run: the fastest and most targeted first)
    ("problems/*.toml", PROBLEMS),
    ("src/tvaopt/problems/*", [*PROBLEMS, "tests/test_oracles_two_stage.py",
                               "tests/test_value_types.py"]),
    ("src/tvaopt/measures.py", ["tests/problems/test_range_quadrature.py", *PHYSICS,
                                "tests/problems"]),
    ("src/tvaopt/solvers/*", [*PHYSICS, "tests/problems"]),
    ("src/tvaopt/model/*", [*PHYSICS, "tests/test_paper_data.py", "tests/problems"]),
    ("src/tvaopt/scenario.py", [*PHYSICS, "tests/problems"]),
    ("src/tvaopt/sensitivity/*", ["tests/sensitivity", "tests/hardening/test_range_ends.py"]),
    ("src/tvaopt/compare/*", ["tests/compare"]),
    ("*", ["tests"]),
]

# Test files that TEST_MAP sends no mutant of the targets to, each with why: every test file
# is either mapped above or listed here (``--check-map``, and tests/tools/test_mutation_map.py),
# so a new test cannot sit where no mutant ever meets it without someone deciding so.
NOT_CONCERNED: dict[str, str] = {
    "tests/cli/*": "the command line's arguments, help and messages; no physics or problem data",
    "tests/explorer/*": "the explorer page and its browser checks read written fronts",
    "tests/hardening/test_cli_inputs.py": "bad command-line arguments",
    "tests/hardening/test_empty_fronts.py": "result files of a front with no feasible design",
    "tests/hardening/test_faults.py": "killed runs, Ctrl-C, stale folders",
    "tests/hardening/test_io_checks.py": "damaged result files",
    "tests/outputs/test_empty_front.py": "figures and tables of an empty front",
    "tests/outputs/test_figures.py": "figure files",
    "tests/studies/test_beyond_*.py": "slow (outside the fast suite the script runs); the "
                                      "physics they rest on is mapped (test_networks, "
                                      "test_cpva, test_friction, tests/problems/test_robust)",
    "tests/studies/test_paper_run.py": "slow; the numbers of its tables are pinned by "
                                       "tests/test_reproduction.py, which is mapped",
    "tests/studies/test_compare_study.py": "the comparison study's runner and outputs",
    "tests/studies/test_runs.py": "study runs: resume, reproducibility, Dask, CLI",
    "tests/studies/test_executors.py": "the local worker processes (studies/executors.py)",
    "tests/test_io.py": "Pareto CSVs and their metadata",
    "tests/test_plotting.py": "figures",
    "tests/tools/*": "this script itself",
}


def unmapped_tests() -> tuple[list[str], list[str]]:
    """Test files neither mapped by TEST_MAP nor listed in NOT_CONCERNED, and stale entries.

    Returns
    -------
    unmapped : list of str
        ``tests/**/test_*.py`` files (relative to the repository) that no TEST_MAP entry but
        the final ``"*"`` names (directly or through a folder) and NOT_CONCERNED does not list.
    stale : list of str
        NOT_CONCERNED keys that match no test file, or match a mapped one.
    """
    files = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "tests").rglob("test_*.py"))
    mapped = set()
    for pattern, tests in TEST_MAP:
        if pattern == "*":
            continue
        for t in tests:
            mapped |= {f for f in files if f == t or f.startswith(t.rstrip("/") + "/")}
    listed = {key: [f for f in files if fnmatch.fnmatch(f, key)] for key in NOT_CONCERNED}
    unmapped = [f for f in files if f not in mapped
                and not any(f in hits for hits in listed.values())]
    stale = [key for key, hits in listed.items() if not hits or any(f in mapped for f in hits)]
    return unmapped, stale


@dataclass
class Case:
    """A mutant to run: where, what, and how it went."""

    id: str
    path: str
    description: str
    old: str = ""
    new: str = ""
    auto: Mutant | None = None
    status: str = "pending"
    detail: str = ""
    seconds: float = 0.0
    tests: list[str] = field(default_factory=list)

    def mutated(self, source: bytes) -> bytes | None:
        """The mutated file, or None if a hand snippet does not occur exactly once."""
        if self.auto is not None:
            return self.auto.apply(source)
        n = source.count(self.old.encode())
        if n != 1:
            self.status, self.detail = "stale", f"snippet found {n} times"
            return None
        return source.replace(self.old.encode(), self.new.encode())


def tests_for(path: str) -> list[str]:
    """The test selection of a mutated file (first matching glob of TEST_MAP)."""
    for pattern, tests in TEST_MAP:
        if fnmatch.fnmatch(path, pattern):
            return [t for t in dict.fromkeys(tests) if (ROOT / t).exists()]
    raise AssertionError("TEST_MAP ends with '*'")


def load_hand() -> list[Case]:
    data = tomllib.loads(HAND.read_text())
    return [Case(m["id"], m["file"], m["description"], m["original"], m["replacement"])
            for m in data["mutant"]]


def mutant_lines(mutant: Mutant, source: bytes) -> tuple[str, str]:
    """The source line an operator mutant changes and the line it writes, both stripped."""
    i = mutant.line - 1
    return (source.decode().splitlines()[i].strip(),
            mutant.apply(source).decode().splitlines()[i].strip())


def load_equivalent() -> tuple[dict[str, str], dict[str, str]]:
    """The equivalent mutants that still name their mutant, and the stale entries.

    Returns
    -------
    equivalent : dict
        id -> reason, for entries whose ``original`` and ``mutated`` lines are those of the
        operator mutant their id names today.
    stale : dict
        id -> what is wrong, for the others (the id names no mutant, or another line: an
        edit above a listed mutant renumbers its ``#n``; or the reason is empty, as
        ``--stub`` leaves it); they are not honoured.
    """
    if not EQUIVALENT.is_file():
        return {}, {}
    equivalent, stale = {}, {}
    mutants: dict[str, tuple[bytes, dict[str, Mutant]]] = {}
    for e in tomllib.loads(EQUIVALENT.read_text()).get("equivalent", []):
        key, path = e["id"], e["id"].split("::")[0]
        if path not in mutants:
            source = (ROOT / path).read_bytes() if (ROOT / path).is_file() else b""
            mutants[path] = (source, {m.key: m for m in generate(path, source, parse=False)}
                             if source else {})
        source, by_key = mutants[path]
        if key not in by_key or not parses(by_key[key].apply(source)):
            stale[key] = "no such mutant"
            continue
        lines = mutant_lines(by_key[key], source)
        if lines != (e.get("original"), e.get("mutated")):
            stale[key] = f"its mutant now changes {lines[0]!r} to {lines[1]!r}"
            continue
        if not str(e.get("reason", "")).strip():
            stale[key] = "no reason given"
            continue
        equivalent[key] = e["reason"]
    return equivalent, stale


def stub(keys: list[str]) -> str:
    """Entries for :data:`EQUIVALENT`, ready but for their reason, of the operator mutants
    ``keys`` (ids as ``--list`` prints them): the id and the two lines its mutant changes
    today, which :func:`load_equivalent` checks.

    Raises
    ------
    SystemExit
        When an id names no operator mutant (the message names it).
    """
    out = []
    for key in keys:
        path = key.split("::")[0]
        source = (ROOT / path).read_bytes() if (ROOT / path).is_file() else b""
        found = [m for m in generate(path, source, parse=False) if m.key == key]
        if not found:
            raise SystemExit(f"--stub: {key!r} names no operator mutant (ids as --list "
                             "prints them)")
        original, mutated = mutant_lines(found[0], source)
        out.append(f"[[equivalent]]\nid = {json.dumps(key)}\noriginal = {json.dumps(original)}"
                   f"\nmutated = {json.dumps(mutated)}\nreason = \"\"  # why no result can "
                   "change\n")
    return "\n".join(out)


def auto_cases(patterns: list[str]) -> list[Case]:
    cases = []
    for pattern in patterns:
        for f in sorted(ROOT.glob(pattern)):
            rel = f.relative_to(ROOT).as_posix()
            cases += [Case(m.key, rel, m.description, auto=m)
                      for m in generate(rel, f.read_bytes())]
    return cases


class Sandbox:
    """A private copy of the repository; a mutant is written in, tested, and undone."""

    def __init__(self, base: Path):
        self.root = base / "repo"
        for name in COPY:
            src = ROOT / name
            if src.is_dir():
                # symlinks kept: src/tvaopt/problem_files links to problems/, so a mutated
                # problem file is the one the package reads
                shutil.copytree(src, self.root / name, symlinks=True,
                                ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
            elif src.exists():
                shutil.copy2(src, self.root / name)
        shared = ROOT.parent / "shared"
        if shared.is_dir():  # tests read the paper's text beside the repository
            (base / "shared").symlink_to(shared)
        self.env = {**os.environ, "PYTHONPATH": str(self.root / "src"),
                    "PYTHONDONTWRITEBYTECODE": "1", "MPLBACKEND": "Agg"}
        self.env.pop("TVAOPT_PROBLEMS", None)
        where = subprocess.run([sys.executable, "-c", "import tvaopt; print(tvaopt.__file__)"],
                               env=self.env, cwd=self.root, capture_output=True, text=True)
        if not where.stdout.strip().startswith(str(self.root)):
            raise SystemExit(f"the sandbox does not import its own tvaopt: {where.stdout}"
                             f"{where.stderr}")

    def pytest(self, tests: list[str], timeout: float) -> tuple[str, str, float]:
        """Run tests: ('passed' | 'failed' | 'timeout', first failing test, seconds)."""
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
               "--no-header", "-o", "console_output_style=classic", *tests]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=self.root, env=self.env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            out, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            return "timeout", "", time.perf_counter() - t0
        dt = time.perf_counter() - t0
        if proc.returncode == 0:
            return "passed", "", dt
        m = re.search(r"^(FAILED|ERROR) (\S+)", out, re.M)
        return "failed", m.group(2) if m else out.strip().splitlines()[-1][:120], dt

    def run(self, case: Case, timeout: float) -> None:
        target = self.root / case.path
        original = target.read_bytes()
        mutated = case.mutated(original)
        if mutated is None:
            return
        try:
            target.write_bytes(mutated)
            status, detail, case.seconds = self.pytest(case.tests, timeout)
        finally:
            target.write_bytes(original)
        case.status = {"passed": "survived", "failed": "killed", "timeout": "killed"}[status]
        case.detail = detail if status != "timeout" else f"timeout after {timeout:.0f} s"


def baseline(sandboxes: list[Sandbox], cases: list[Case]) -> dict[tuple[str, ...], float]:
    """Every distinct test selection must pass unmutated; returns its run time [s]."""
    times = {}
    for sel in dict.fromkeys(tuple(c.tests) for c in cases):
        status, detail, dt = sandboxes[0].pytest(list(sel), timeout=1800)
        if status != "passed":
            raise SystemExit(f"baseline fails ({detail}) for: {' '.join(sel)}")
        times[sel] = dt
        print(f"baseline {dt:6.1f} s  {' '.join(sel)}", flush=True)
    return times


def report(cases: list[Case]) -> str:
    lines = ["| status | mutant | file | what | seconds | killed by |", "|---|---|---|---|---|---|"]
    for c in cases:
        cells = [c.status, c.id if c.auto is None else c.id.split("::", 1)[1], c.path,
                 c.description, f"{c.seconds:.1f}", c.detail]
        lines.append("| " + " | ".join(x.replace("|", "\\|") for x in cells) + " |")
    counts = {s: sum(c.status == s for c in cases)
              for s in ("killed", "survived", "stale", "equivalent")}
    live = counts["killed"] + counts["survived"]
    score = 100.0 * counts["killed"] / live if live else float("nan")
    lines += ["", "  ".join(f"{k}: {v}" for k, v in counts.items())
              + f"  score: {score:.1f}% of {live} non-equivalent mutants"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sample", type=int, default=40, help="operator mutants to sample "
                    "(0: none; -1: all)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the sample (default 0)")
    ap.add_argument("--hand-only", action="store_true", help="only the hand-written mutants")
    ap.add_argument("--auto-only", action="store_true", help="only operator mutants")
    ap.add_argument("--paths", nargs="*", default=list(AUTO_TARGETS),
                    help="globs of the files for operator mutants")
    ap.add_argument("--filter", nargs="*", default=[],
                    help="only mutants whose id contains one of these strings")
    ap.add_argument("--jobs", type=int, default=1, help="mutants run at once (default 1)")
    ap.add_argument("--timeout", type=float, default=0.0,
                    help="seconds per mutant (default: 5 x the baseline + 60)")
    ap.add_argument("--list", action="store_true", help="list the mutants and equivalents")
    ap.add_argument("--check-map", action="store_true",
                    help="check that every test file is mapped or listed as not concerned, "
                    "and that every equivalent entry names its mutant")
    ap.add_argument("--out", type=Path, help="write the results as JSON here")
    ap.add_argument("--stub", nargs="+", metavar="ID",
                    help="print entries for the equivalent list of these mutants, with "
                    "their lines (the reason left to write), and stop")
    args = ap.parse_args(argv)
    if args.stub:
        print(stub(args.stub))
        return 0
    if args.check_map:
        unmapped, stale = unmapped_tests()
        for f in unmapped:
            print(f"not in TEST_MAP nor NOT_CONCERNED: {f}")
        for key in stale:
            print(f"NOT_CONCERNED entry matches no test file or a mapped one: {key}")
        stale_equivalent = load_equivalent()[1]
        for key, problem in stale_equivalent.items():
            print(f"stale equivalent entry: {key}: {problem}")
        bad = unmapped or stale or stale_equivalent
        print("test map and equivalent list: " + ("incomplete" if bad else "ok"))
        return 1 if bad else 0

    equivalent, stale = load_equivalent()
    for key, problem in stale.items():
        print(f"stale equivalent entry (not honoured, the mutant runs): {key}: {problem}")
    hand = [] if args.auto_only else load_hand()
    auto = [] if args.hand_only else auto_cases(args.paths)
    if args.sample >= 0 and not args.list:
        auto = sorted(random.Random(args.seed).sample(auto, min(args.sample, len(auto))),
                      key=lambda c: c.id)
    cases = [c for c in hand + auto if not args.filter or any(f in c.id for f in args.filter)]
    if args.list:
        for c in cases:
            note = ""
            if c.auto is None and c.mutated((ROOT / c.path).read_bytes()) is None:
                note = f"  [stale: {c.detail}]"
            print(f"{'hand' if c.auto is None else 'auto'}  {c.id}  {c.description}{note}")
        print(f"\n{len(equivalent)} equivalent mutants ({EQUIVALENT.relative_to(ROOT)}):")
        for key, reason in equivalent.items():
            print(f"  {key}\n      {reason}")
        return 0
    for c in cases:
        c.tests = tests_for(c.path)
        if c.id in equivalent:
            c.status, c.detail = "equivalent", equivalent[c.id]
    todo = [c for c in cases if c.status == "pending"]
    with tempfile.TemporaryDirectory(prefix="tvaopt-mutation-") as tmp:
        boxes = [Sandbox(Path(tmp) / f"w{i}") for i in range(max(1, args.jobs))]
        times = baseline(boxes, todo)
        free = list(boxes)

        def one(case: Case) -> None:
            box = free.pop()
            try:
                box.run(case, args.timeout or 5 * times[tuple(case.tests)] + 60)
            finally:
                free.append(box)
            print(f"{case.status:9s} {case.seconds:6.1f} s  {case.id}  {case.detail}",
                  flush=True)

        with ThreadPoolExecutor(max_workers=len(boxes)) as pool:
            list(pool.map(one, todo))
    text = report(cases)
    print("\n" + text)
    if args.out:
        args.out.write_text(json.dumps([{k: getattr(c, k) for k in (
            "id", "path", "description", "status", "detail", "seconds")} for c in cases],
            indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
