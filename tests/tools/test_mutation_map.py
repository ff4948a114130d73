"""The mutation script's test map is complete: every test file is either run against mutants of
the files it tests (``TEST_MAP``) or listed, with a reason, as not concerned (``NOT_CONCERNED``).

A test written in a file that the map does not send mutants to counts for nothing in a mutation
run (issue 14 found one: a speed-limit test in ``tests/hardening``, which problem-spec mutants
did not reach, let its mutant survive).
"""

import importlib.util
import json
import sys
from pathlib import Path

import pytest

TOOLS = Path(__file__).resolve().parents[2] / "tools"


@pytest.fixture(scope="module")
def mutation():
    sys.path.insert(0, str(TOOLS))
    try:
        spec = importlib.util.spec_from_file_location("tvaopt_mutation", TOOLS / "mutation.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # its dataclasses look their module up
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop("tvaopt_mutation", None)
        sys.path.remove(str(TOOLS))


def test_every_test_file_is_mapped_or_listed_as_not_concerned(mutation):
    unmapped, stale = mutation.unmapped_tests()
    assert unmapped == [], "add these to TEST_MAP (or NOT_CONCERNED, with the reason)"
    assert stale == []
    assert mutation.main(["--check-map"]) == 0


def test_a_new_unmapped_file_and_a_stale_entry_are_reported(mutation, tmp_path, monkeypatch):
    for name in ("tests/test_model.py", "tests/problems/test_a.py", "tests/test_new.py",
                 "tests/cli/test_cli_explains.py"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("")
    monkeypatch.setattr(mutation, "ROOT", tmp_path)
    monkeypatch.setattr(mutation, "TEST_MAP", [
        ("src/tvaopt/model/*", ["tests/test_model.py", "tests/problems"]),
        ("*", ["tests"])])
    monkeypatch.setattr(mutation, "NOT_CONCERNED", {
        "tests/cli/*": "the command line", "tests/gone/*": "no such folder",
        "tests/problems/*": "mapped through its folder, so listing it is stale"})
    unmapped, stale = mutation.unmapped_tests()
    assert unmapped == ["tests/test_new.py"]
    assert stale == ["tests/gone/*", "tests/problems/*"]
    assert mutation.main(["--check-map"]) == 1


def test_every_equivalent_entry_names_its_mutant_today(mutation):
    equivalent, stale = mutation.load_equivalent()
    assert stale == {}, "re-key these entries to their mutant's current id, or remove them"
    assert len(equivalent) >= 40


def test_an_entry_renumbered_by_an_edit_is_stale_and_its_mutant_runs(mutation, tmp_path,
                                                                     monkeypatch):
    path = "src/tvaopt/measures.py"
    source = (mutation.ROOT / path).read_bytes()
    mutants = list(mutation.generate(path, source))
    first = mutants[0]
    lines = mutation.mutant_lines(first, source)
    other = next(m for m in mutants if mutation.mutant_lines(m, source) != lines)
    gone = path + "::nothing::x#0"

    def entry(key, original, mutated):
        return (f"[[equivalent]]\nid = {json.dumps(key)}\noriginal = {json.dumps(original)}\n"
                f"mutated = {json.dumps(mutated)}\nreason = \"r\"\n")

    listed = tmp_path / "equivalent.toml"
    listed.write_text("\n".join(entry(k, *lines) for k in (first.key, other.key, gone)))
    monkeypatch.setattr(mutation, "EQUIVALENT", listed)
    equivalent, stale = mutation.load_equivalent()
    assert equivalent == {first.key: "r"}
    old, new = mutation.mutant_lines(other, source)
    assert stale == {other.key: f"its mutant now changes {old!r} to {new!r}",
                     gone: "no such mutant"}
    assert mutation.main(["--check-map"]) == 1


def test_ids_without_the_parse_are_the_ids_with_it(mutation):
    path = "src/tvaopt/solvers/_extrema.py"
    source = (mutation.ROOT / path).read_bytes()
    fast = {m.key: m for m in mutation.generate(path, source, parse=False)}
    for m in mutation.generate(path, source):
        assert (fast[m.key].start, fast[m.key].end, fast[m.key].new) == (m.start, m.end, m.new)


def test_a_stub_is_honoured_once_its_reason_is_written(mutation, tmp_path, monkeypatch,
                                                        capsys):
    path = "src/tvaopt/measures.py"
    source = (mutation.ROOT / path).read_bytes()
    m = list(mutation.generate(path, source))[3]
    assert mutation.main(["--stub", m.key]) == 0
    text = capsys.readouterr().out
    original, mutated = mutation.mutant_lines(m, source)
    assert f"original = {json.dumps(original)}" in text
    assert f"mutated = {json.dumps(mutated)}" in text
    listed = tmp_path / "equivalent.toml"
    listed.write_text(text)
    monkeypatch.setattr(mutation, "EQUIVALENT", listed)
    assert mutation.load_equivalent() == ({}, {m.key: "no reason given"})
    listed.write_text(text.replace('reason = ""', 'reason = "cannot change a result"'))
    assert mutation.load_equivalent() == ({m.key: "cannot change a result"}, {})
    with pytest.raises(SystemExit, match="names no operator mutant"):
        mutation.main(["--stub", path + "::nothing::x#0"])
