"""Bad configs: one clear line naming file, key, value and what is allowed; exit code 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import COMPILED_KERNELS
from tvaopt.cli import main

BAD = Path(__file__).parent / "bad_configs"

# file -> (key or value the message must name, what it must say is allowed)
CASES = {
    "empty_file.toml": ("config file", "non-empty TOML"),
    "not_toml.toml": ("TOML", "valid TOML"),
    "unknown_kind.toml": ("kind = 'optimise'", "compare, gsa, modal, montecarlo, pareto, sweep"),
    "unknown_key.toml": ("key = 'seedz'", "seeds"),
    "wrong_type.toml": ("n_gen = 'ten'", "an integer"),
    "lower_gt_upper.toml": ("problem_options.bounds of Jp = [3.0, 1.0]", "lower < upper"),
    "unknown_algorithm.toml": ("algorithm = 'nsga9'", "nsga2"),
    "unknown_problem.toml": ("problem = 'dmff'", "dmf_range"),
    "missing_field.toml": ("problem = None", "required"),
    "missing_version.toml": ("version = None", "version = 1"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_config_one_line_exit_2(name, capsys, tmp_path):
    path = BAD / name
    for argv in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "o")]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1, err
        assert "Traceback" not in err
        assert str(path) in err
        key, allowed = CASES[name]
        assert key in err and allowed in err, err
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


@COMPILED_KERNELS
def test_shipped_configs_validate(capsys):
    root = Path(__file__).parents[2] / "configs"
    folders = [root / "paper", root / "beyond", root / "compare"]
    assert main(["validate", *map(str, folders)]) == 0
    out = capsys.readouterr().out
    assert out.count("ok:") == sum(len(list(f.rglob("*.toml"))) for f in folders)


def test_a_bad_file_stops_a_folder_before_any_computation(tmp_path, capsys):
    good = Path(__file__).parents[2] / "configs" / "paper" / "sweep_dmf.toml"
    folder = tmp_path / "cfg"
    folder.mkdir()
    (folder / "a.toml").write_text(good.read_text())
    (folder / "b.toml").write_text((BAD / "unknown_key.toml").read_text())
    assert main(["run", str(folder), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert not (tmp_path / "out").exists()
