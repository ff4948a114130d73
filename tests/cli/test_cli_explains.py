"""The command line explains itself: version, examples, the config schema (one source with
the validator), quiet and non-terminal output, closed pipes, fixed parameters, and errors that
name what is wrong."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import tvaopt
from tvaopt.cli import main
from tvaopt.errors import InputError
from tvaopt.studies import KINDS, load_config
from tvaopt.studies.config import Checker
from tvaopt.studies.schema import COMMON, Key

TVAOPT = [sys.executable, "-m", "tvaopt.cli"]

TINY = """
version = 1
kind = "sweep"
name = "tiny"
problem = "dmf"
speeds = [800, 1000]
designs = ["nominal"]
"""

MINIMAL = {  # a valid config of each kind, to which one unknown key is added
    "pareto": 'problem = "dmf"\nspeeds = [800]\nalgorithm = "nsga2"\nn_gen = 1',
    "sweep": 'problem = "dmf"\nspeeds = [800, 900]\ndesigns = ["nominal"]',
    "gsa": 'problem = "dmf"\nspeeds = [800]',
    "timeseries": 'problem = "dmf"\nspeeds = [800]\ndesigns = ["nominal"]',
    "modal": 'problem = "dmf"\ndesigns = ["nominal"]',
    "compare": 'problems = [{problem = "dmf", speed = 800}]\nalgorithms = ["nsga2", "random"]'
               '\nn_evals = 100',
    "montecarlo": 'problem = "dmf"\nspeed = 800\nfronts = [{from = "p"}]\nscatter = {k1 = "5%"}',
}


def _write(tmp_path: Path, text: str, name: str = "c.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_version_and_examples(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"tvaopt {tvaopt.__version__}"
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    assert "examples:" in text
    for cmd in ("tvaopt evaluate dmf --speed 800", "tvaopt run configs/paper --out runs/paper",
                "tvaopt schema pareto", "tvaopt explore runs/paper", "--set kv=6e4"):
        assert cmd in text


def _schema_keys(text: str) -> set[str]:
    """Top-level key names printed by ``tvaopt schema KIND`` (two-space indent)."""
    return {m.group(1) for m in re.finditer(r"^  (\w+) +\S.*; default: ", text, re.M)}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_schema_and_validator_accept_the_same_keys(kind: str, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", kind]) == 0
    printed = _schema_keys(capsys.readouterr().out)
    body = f'version = 1\nkind = "{kind}"\n{MINIMAL[kind]}\n'
    load_config(_write(tmp_path, body))  # the minimal config is valid
    with pytest.raises(InputError) as exc:
        load_config(_write(tmp_path, body + "zz_not_a_key = 1\n"))
    assert exc.value.value == "zz_not_a_key"
    accepted = set(re.findall(r"\w+", exc.value.allowed.split("(did you mean")[0])) - {"one",
                                                                                         "of"}
    assert accepted == printed
    assert {k.name for k in COMMON} < printed


def test_validator_cannot_read_an_undeclared_key() -> None:
    ck = Checker({"a": 1}, "test.toml", schema=(Key("a", "integer", 0, "a key"),))
    assert ck.num("a") == 1
    with pytest.raises(AssertionError):
        ck.raw("b")
    assert Checker({}, "test.toml", schema=(Key("a", "integer", 7, "a key"),)).num("a") == 7


def test_schema_of_an_unknown_kind(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "optimise"]) == 2
    assert "KIND = 'optimise'" in capsys.readouterr().err


def test_typo_reports_the_unknown_key_before_the_missing_one(tmp_path: Path) -> None:
    text = 'version = 1\nkind = "pareto"\nproblem = "dmf"\nspedes = [800]\nalgorithm = "nsga2"\n'
    with pytest.raises(InputError) as exc:
        load_config(_write(tmp_path, text))
    assert exc.value.value == "spedes"
    assert "did you mean 'speeds'?" in str(exc.value)


def test_every_missing_design_variable_named_at_once(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    assert main(["evaluate", "dmf", "--speed", "800", "--design", "k1=1e4,c1=30"]) == 2
    err = capsys.readouterr().err
    assert "missing: Jp, Js" in err
    text = TINY.replace('["nominal"]', '[{values = {k1 = 1e4, Js = 0.9}}]')
    with pytest.raises(InputError) as exc:
        load_config(_write(tmp_path, text))
    assert "missing: c1, Jp" in str(exc.value)


def test_evaluate_with_fixed_parameters(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evaluate", "dmf", "--speed", "800", "--set", "kv=6e4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["parameters"]["kv"] == 6e4
    p = tvaopt.load_problem("dmf", speed=800, parameters={"kv": 6e4})
    want = p.measure(p.design_vector("nominal")[None], ["std_Tg"])[0, 0]
    assert out["measures"]["std_Tg"]["value"] == pytest.approx(want, rel=1e-12)
    default = tvaopt.load_problem("dmf", speed=800)
    assert abs(want / default.measure(default.design_vector("nominal")[None],
                                      ["std_Tg"])[0, 0] - 1) > 0.05  # kv matters
    assert main(["evaluate", "dmf", "--speed", "800", "--set", "kq=5"]) == 2
    assert "--set = 'kq'" in capsys.readouterr().err


def test_evaluate_without_speed_says_to_pass_it(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evaluate", "dmf"]) == 2
    err = capsys.readouterr().err
    assert "--speed" in err and "tvaopt evaluate dmf --speed 800" in err
    assert "load_problem(" not in err


def test_quiet_hides_progress_only(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = _write(tmp_path, TINY)
    assert main(["run", str(cfg), "--out", str(tmp_path / "out"), "--quiet",
                 "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "tiny: done" in out and f"report: {tmp_path / 'out'}/report.md" in out


def test_no_progress_bars_when_not_a_terminal(tmp_path: Path) -> None:
    cfg = _write(tmp_path, TINY)
    r = subprocess.run([*TVAOPT, "run", str(cfg), "--out", str(tmp_path / "out"),
                        "--workers", "1"], capture_output=True, text=True, timeout=120,
                       check=False)
    assert r.returncode == 0, r.stderr
    assert "tiny: done" in r.stdout
    assert "\r" not in r.stderr and "\x1b[" not in r.stderr and "task/s" not in r.stderr


def test_closed_pipe_exits_cleanly() -> None:
    proc = subprocess.Popen([*TVAOPT, "list"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the first line is written
    err = proc.stderr.read().decode()
    proc.stderr.close()
    assert proc.wait(timeout=60) == 141
    assert "Traceback" not in err and err == ""


def test_the_command_exits_without_walking_what_is_alive() -> None:
    """After its work the command freezes what is alive (the interpreter's exit collections
    would walk all of it: 0.5 s after a paper run), and its output is all there."""
    code = ("import atexit, gc, sys\n"
            "atexit.register(lambda: print('frozen', gc.get_freeze_count()))\n"
            "sys.argv = ['tvaopt', 'list']\n"
            "from tvaopt.cli import console\n"
            "console()\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[-1].startswith("frozen ") and int(lines[-1].split()[1]) > 10_000
    unfrozen = subprocess.run([sys.executable, "-m", "tvaopt.cli", "list"],
                              capture_output=True, text=True, timeout=120)
    assert lines[:-1] == unfrozen.stdout.splitlines() and len(lines) > 5
