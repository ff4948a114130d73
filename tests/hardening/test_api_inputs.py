"""The public Python API and problem files: numpy scalars count as numbers, booleans never do,
every bad value is one InputError line naming the field, the value and what is allowed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import tvaopt
from helpers import NOMINAL, one_line
from tvaopt.errors import InputError
from tvaopt.problems import list_problems, load_problem
from tvaopt.studies.loading import load_configs
from tvaopt.studies.runner import run


@pytest.mark.parametrize("speed", [np.int64(800), np.int32(800), np.float32(800.0),
                                   np.float64(800.0), 800])
def test_numpy_scalars_are_numbers(speed):
    p = load_problem("dmf", speed=speed, bounds={"k1": (np.float32(10312), np.int64(26242))},
                     parameters={"kv": np.float64(6e4)})
    ref = load_problem("dmf", speed=800, bounds={"k1": (10312, 26242)}, parameters={"kv": 6e4})
    x = ref.design_vector("nominal")[None]
    assert p.spec.speed == 800.0 and list(p.xl) == list(ref.xl)
    np.testing.assert_array_equal(p.measure(x, ["std_Tg"]), ref.measure(x, ["std_Tg"]))
    vals, _ = tvaopt.evaluate(tvaopt.dmf(), {k: np.float32(v) for k, v in NOMINAL.items()},
                              np.int64(800), ["std_Tg"])
    assert np.isfinite(vals["std_Tg"]).all()


@pytest.mark.parametrize(("kwargs", "parts"), [
    ({"speed": True}, ["speed = True", "an engine speed"]),
    ({"speed": np.bool_(True)}, ["speed = ", "an engine speed"]),
    ({"speed": 800, "bounds": {"c1": (False, True)}}, ["bounds.c1 = (False, True)",
                                                      "two finite numbers"]),
    ({"speed": 800, "bounds": {"k1": ("a", 1)}}, ["bounds.k1 = ('a', 1)", "two finite"]),
    ({"speed": 800, "bounds": {"k1": "ab"}}, ["bounds.k1 = 'ab'", "(lower, upper)"]),
    ({"speed": 800, "parameters": {"kv": True}}, ["parameters.kv = True", "a finite real"]),
    ({"speed": 800, "parameters": {"kv": "1e5"}}, ["parameters.kv = '1e5'", "a finite real"]),
    ({"speed": 800, "t_end": True}, ["t_end = True", "a finite real"]),
    ({"speed": 800, "solver": "ivp", "solver_options": {"rtol": True}},
     ["solver_options.rtol = True", "a number"]),
    ({"speed": 800, "solver": "ivp", "solver_options": {"rtol": -1}},
     ["solver_options.rtol = -1", "a number > 0"]),
    ({"speed": 800, "solver": "ivp", "solver_options": {"errors": "nan"}},
     ["solver_options.errors = 'nan'", "an option of solver 'ivp'"]),
    ({"speed": 800, "solver_options": {"rtol": 1e-6}},
     ["only solvers 'ivp' and 'compiled' take options"]),
    ({"speed": 800, "solver": "ivp", "response": "steady"},
     ["response = 'steady'", "'transient' for solver 'ivp'"]),
    ({"speed": 800, "objectives": ["std_Tg", "std_Tg"]}, ["distinct objectives"]),
    ({"speed": 800, "objectives": "std_Tg"}, ["objectives = 'std_Tg'", "a list"]),
    ({"speed": 1e-300}, ["speed = 1e-300", "[1, 100,000] rpm"]),
    ({"speed": 1e9}, ["speed = 1000000000.0", "[1, 100,000] rpm"]),
    ({"speed": 800, "t_end": 1e7}, ["t_end = 10000000.0", "149 GiB per signal"]),
    ({"speed": 800, "scenario": {"sample_rate": 1e12}}, ["at most 1,000,000 samples"]),
])
def test_bad_overrides_are_one_line(kwargs, parts):
    with pytest.raises(InputError) as exc:
        load_problem("dmf", **kwargs)
    one_line(exc, *parts)


@pytest.mark.parametrize(("speeds", "parts"), [
    ({"start": 600, "stop": 2000, "step": 1e-9}, ["at most 10,000 speeds (this one: 1.4e+12)"]),
    (list(range(1, 20002)), ["20001 speeds", "at most 10,000"]),
    ([1e-300, 800], ["an engine speed in [1, 100,000] rpm"]),
    ([800, True], ["speeds = True", "a number"]),
])
def test_speed_grids_are_checked_before_allocating(speeds, parts):
    with pytest.raises(InputError) as exc:
        load_problem("dmf_range", speeds=speeds)
    one_line(exc, *parts)


def test_public_calls_with_a_wrong_shape_or_type():
    with pytest.raises(InputError) as exc:
        load_problem(5)  # type: ignore[arg-type]
    one_line(exc, "problem = 5", "a problem name")
    empty = {k: np.array([]) for k in NOMINAL}
    with pytest.raises(InputError) as exc:
        tvaopt.evaluate(tvaopt.dmf(), empty, 800, ["std_Tg"])
    one_line(exc, "an empty batch", "at least one design")
    with pytest.raises(InputError) as exc:
        load_problem("dmf", speed=800).measure(np.empty((0, 4)), ["std_Tg"])
    one_line(exc, "at least one design")
    with pytest.raises(InputError) as exc:
        tvaopt.simulate(tvaopt.dmf(), NOMINAL, [800, 900])
    one_line(exc, "speed_rpm = [800, 900]", "one engine speed")
    with pytest.raises(InputError) as exc:
        tvaopt.modal_analysis(tvaopt.dmf(), {**NOMINAL, "Jp": True})
    one_line(exc, "Jp = True")


def _problem_file(tmp_path, old: str, new: str, name: str = "p.toml") -> str:
    text = list_problems()["dmf"].read_text()
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return str(path)


@pytest.mark.parametrize(("old", "new", "parts"), [
    ("version = 1", "version = true", ["version = True", "allowed: 1"]),
    ("version = 1", 'version = "1"', ["version = '1'"]),
    ('objectives = ["std_Tg", "std_Tf"]', 'objectives = ["std_Tg", "std_Tg"]',
     ["distinct objectives"]),
    ('[scenario]\n', '[scenario]\nsample_rate = 1e12\n', ["at most 1,000,000 samples"]),
    ('[scenario]\n', '[scenario]\nengine = { mean = true }\n', ["mean = True"]),
    ('solver = "exact"', 'solver = "euler"', ["solver = 'euler'", "exact, ivp, steady"]),
    ('response = "transient"', 'response = "steady"', []),  # fine with the exact solver

])
def test_bad_problem_files(tmp_path, old, new, parts):
    path = _problem_file(tmp_path, old, new)
    if not parts:
        load_problem(path, speed=800)
        return
    with pytest.raises(InputError) as exc:
        load_problem(path, speed=800)
    one_line(exc, path, *parts)


def test_an_ivp_problem_file_cannot_ask_for_the_steady_state(tmp_path):
    text = list_problems()["dmf"].read_text().replace('solver = "exact"', 'solver = "ivp"')
    path = tmp_path / "ivp_steady.toml"
    path.write_text(text.replace('response = "transient"', 'response = "steady"'))
    with pytest.raises(InputError) as exc:
        load_problem(path, speed=800)
    one_line(exc, str(path), "response = 'steady'", "'transient' for solver 'ivp'")


def test_named_designs_of_problem_files_are_physical(tmp_path):
    text = list_problems()["dmf"].read_text()
    for bad, parts in (("k1 = -1.0", ["designs.bad.k1 = -1.0", "a value >= 0"]),
                       ("Jp = 0.0", ["designs.bad.Jp = 0.0", "a value > 0"]),
                       ("c1 = nan", ["designs.bad.c1 = nan", "a finite number"]),
                       ("Js = true", ["designs.bad.Js = True", "a number"])):
        values = {"k1": "12732.0", "c1": "30.0", "Jp": "1.8", "Js": "0.9"}
        key, value = bad.split(" = ")
        values[key] = value
        path = tmp_path / "named.toml"
        path.write_text(text + "\n[designs.bad]\n" + "\n".join(f"{k} = {v}" for k, v in
                                                            values.items()) + "\n")
        with pytest.raises(InputError) as exc:
            load_problem(path, speed=800)
        one_line(exc, *parts)


def test_problem_files_are_read_as_utf8(tmp_path):
    text = list_problems()["dmf"].read_text()
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert load_problem(bom, speed=800).n_var == 4  # a byte-order mark is fine
    latin = tmp_path / "latin.toml"
    latin.write_bytes(text.replace("# ", "# caf\xe9 ", 1).encode("latin-1"))
    with pytest.raises(InputError) as exc:
        load_problem(latin, speed=800)
    one_line(exc, str(latin), "a UTF-8 text file (byte")
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    with pytest.raises(InputError) as exc:
        load_problem(folder, speed=800)
    one_line(exc, str(folder))


def test_configs_are_read_as_utf8(tmp_path, capsys):
    from tvaopt.cli import main
    good = ('version = 1\nkind = "modal"\nproblem = "dmf"\ndesigns = ["nominal"]\n'
            'description = "caf\u00e9"\n')
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + good.encode())
    assert main(["validate", str(bom)]) == 0
    latin = tmp_path / "latin.toml"
    latin.write_bytes(good.encode("latin-1"))
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    capsys.readouterr()
    for path, part in ((latin, "a UTF-8 text file (byte"), (folder, "a folder with *.toml")):
        assert main(["validate", str(path)]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and part in err and str(path) in err, err



def test_study_paths_take_one_path_or_a_list_and_refuse_anything_else(tmp_path):
    folder = Path(__file__).resolve().parents[2] / "configs" / "paper"
    names = [c.name for c in load_configs([folder])]
    assert len(names) == 13
    assert [c.name for c in load_configs(str(folder))] == names  # one path, not its letters
    assert [c.name for c in load_configs(folder)] == names
    one = str(folder / "gsa_dmf.toml")
    assert [c.name for c in load_configs(one)] == [c.name for c in load_configs([one])]
    for bad, shown in ((3, "paths = 3"), ([str(folder), 3], "paths = ['"),
                       (b"x", "paths = b'x'")):
        with pytest.raises(InputError) as exc:
            run(bad, tmp_path / "out")
        one_line(exc, shown, "a config file or folder (str or Path), or a list of them")
    assert not (tmp_path / "out").exists()  # refused before anything is written
