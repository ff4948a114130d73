"""Study runs: outputs, resume after interruption, reproducibility, Dask equals serial, CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tvaopt.cli import main
from tvaopt.io import read_pareto, read_table_csv
from tvaopt.studies import run

CONFIGS = {
    "a_pareto.toml": """
version = 1
kind = "pareto"
name = "tiny_pareto"
problem = "dmf"
speeds = [800, 1400]
algorithm = { name = "nsga2", pop_size = 12 }
n_gen = 5
seeds = [0, 3]
[report]
paper = "table2"
""",
    "b_sweep.toml": """
version = 1
kind = "sweep"
name = "tiny_sweep"
problem = "dmf"
speeds = { start = 700, stop = 1500, step = 100 }
measures = ["std_Tg", "ptp_twist"]
designs = ["nominal", { from = "tiny_pareto", best = "std_Tg", speed = 800, label = "opt800" }]
""",
    "c_gsa.toml": """
version = 1
kind = "gsa"
name = "tiny_gsa"
problem = "dmf"
speeds = [1200]
design = "nominal"
measures = ["std_Tg", "std_Tf"]
N = 4
""",
    "d_modal.toml": """
version = 1
kind = "modal"
name = "tiny_modal"
problem = "dmf"
designs = ["nominal"]
""",
    "e_timeseries.toml": """
version = 1
kind = "timeseries"
name = "tiny_ts"
problem = "dmf"
speeds = [800]
signals = ["Tg", "twist"]
t_end = 0.1
designs = ["nominal", { from = "tiny_pareto", best = "std_Tg", label = "opt" }]
engine_torque = true
""",
}


@pytest.fixture
def configs(tmp_path: Path) -> Path:
    folder = tmp_path / "configs"
    folder.mkdir()
    for name, text in CONFIGS.items():
        (folder / name).write_text(text)
    return folder


def csv_files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*.csv"))}


def test_run_writes_every_study(configs, tmp_path):
    out = tmp_path / "out"
    outcomes = run([configs], out, workers=1, quiet=True)
    assert [o.status for o in outcomes] == ["done"] * 5
    assert next(o.name for o in outcomes) == "tiny_pareto"  # dependencies first
    front = read_pareto(out / "tiny_pareto" / "fronts" / "front_800rpm_seed0.csv")
    assert front.metadata["extra"]["algorithm"] == "nsga2"
    assert front.metadata["problem"]["speed"] == 800.0
    sweep = read_table_csv(out / "tiny_sweep" / "sweep.csv")
    opt = sweep["std_Tg"][sweep["design"] == "opt800"]
    nom = sweep["std_Tg"][sweep["design"] == "nominal"]
    assert opt[sweep["speed_rpm"][sweep["design"] == "opt800"] == 800][0] < nom[0]
    gsa = read_table_csv(out / "tiny_gsa" / "indices.csv")
    assert set(gsa["input"]) == {"k1", "c1", "Jp", "Js"} and np.all(gsa["mdr_evaluations"] == 17)
    assert (out / "tiny_modal" / "campbell_nominal.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "tiny_ts" / "engine_torque.png").is_file()
    report = (out / "report.md").read_text()
    assert "## Table 2" in report and "tiny_pareto/fronts.png" in report
    manifest = json.loads((out / "tiny_pareto" / "manifest.json").read_text())
    assert manifest["summary"]["n_runs"] == 4
    assert (out / "tiny_pareto" / "config.toml").read_text() == CONFIGS["a_pareto.toml"]


def test_rerun_skips_finished_and_is_identical(configs, tmp_path):
    out1, out2 = tmp_path / "o1", tmp_path / "o2"
    run([configs], out1, workers=1, quiet=True)
    run([configs], out2, workers=1, quiet=True)
    assert csv_files(out1) == csv_files(out2)
    again = run([configs], out1, workers=1, quiet=True)
    assert {o.status for o in again} == {"skipped"}
    forced = run([configs / "c_gsa.toml"], out1, workers=1, quiet=True, force=True)
    assert forced[0].status == "done"


def test_interrupted_run_resumes_to_identical_results(configs, tmp_path, monkeypatch):
    reference = tmp_path / "ref"
    run([configs], reference, workers=1, quiet=True)

    import tvaopt.studies.kinds.gsa as gsa_kind
    real_write = gsa_kind.write

    def interrupted(cfg, results, out_root, folder):
        real_write(cfg, results, out_root, folder)  # half the study's files are written...
        raise KeyboardInterrupt  # ...then Ctrl-C

    out = tmp_path / "out"
    monkeypatch.setattr(gsa_kind, "write", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run([configs], out, workers=1, quiet=True)
    assert not (out / "tiny_gsa").exists()
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no partial folder
    finished_before = {p.name for p in out.iterdir() if (p / "manifest.json").is_file()}
    assert "tiny_pareto" in finished_before
    monkeypatch.setattr(gsa_kind, "write", real_write)
    outcomes = run([configs], out, workers=1, quiet=True)
    status = {o.name: o.status for o in outcomes}
    assert status["tiny_gsa"] == "done"
    assert all(status[n] == "skipped" for n in finished_before)
    assert csv_files(out) == csv_files(reference)


def test_local_processes_and_dask_equal_serial(configs, tmp_path):
    distributed = pytest.importorskip("distributed")
    serial = tmp_path / "serial"
    run([configs / "a_pareto.toml"], serial, workers=1, quiet=True)
    procs = tmp_path / "procs"
    run([configs / "a_pareto.toml"], procs, workers=2, quiet=True)
    assert csv_files(serial) == csv_files(procs)
    # dashboard_address=None still binds the HTTP server to 8787 (a warning when that port is
    # taken, e.g. by a second test run): port 0 lets the OS pick a free one; dashboard off
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=":0",
                                  scheduler_kwargs={"dashboard": False}) as cluster, \
            distributed.Client(cluster) as client:
        viadask = tmp_path / "dask"
        run([configs / "a_pareto.toml"], viadask, dask=client, quiet=True)
    assert csv_files(serial) == csv_files(viadask)


def test_concurrent_run_writes_on_the_workers_and_equals_serial(configs, tmp_path,
                                                                monkeypatch):
    import os

    import tvaopt.studies.runner as runner
    serial = tmp_path / "serial"
    run([configs], serial, workers=1, quiet=True)
    log = tmp_path / "writes.log"
    real = runner.write_json

    def logged(path, data):  # the workers are forked after this patch: they run it too
        if Path(path).name == "manifest.json":  # a study's last file
            with log.open("a") as f:
                f.write(f"{data['study']} {os.getpid()}\n")
        return real(path, data)

    monkeypatch.setattr(runner, "write_json", logged)
    procs = tmp_path / "procs"
    outcomes = run([configs], procs, workers=2, quiet=True)
    assert [o.status for o in outcomes] == ["done"] * 5
    assert csv_files(serial) == csv_files(procs)
    assert sorted(p.relative_to(serial).as_posix() for p in serial.rglob("*.png")) == \
        sorted(p.relative_to(procs).as_posix() for p in procs.rglob("*.png"))
    writers = dict(line.split() for line in log.read_text().splitlines())
    assert sorted(writers) == sorted(o.name for o in outcomes)
    assert str(os.getpid()) not in writers.values()  # every study written by a worker
    order = [line.split()[0] for line in log.read_text().splitlines()]
    for reader in ("tiny_sweep", "tiny_ts"):  # they read tiny_pareto's front
        assert order.index("tiny_pareto") < order.index(reader)
    manifest = json.loads((procs / "tiny_gsa" / "manifest.json").read_text())
    assert manifest["executor"] == "processes (2)"
    assert not [p for p in procs.iterdir() if p.name.startswith(".")]


def test_an_input_error_in_a_workers_write_reaches_the_caller(configs, tmp_path,
                                                             monkeypatch):
    import tvaopt.studies.kinds.gsa as gsa_kind
    from tvaopt.errors import InputError

    def failing(cfg, results, out_root, folder):
        (folder / "half.csv").write_text("x\n")
        raise InputError("design", "nominal", "a design that simulates")

    monkeypatch.setattr(gsa_kind, "write", failing)
    out = tmp_path / "out"
    with pytest.raises(InputError) as info:
        run([configs], out, workers=2, quiet=True)
    err = info.value  # pickled in the worker, rebuilt here with its fields
    assert (err.field, err.value, err.allowed) == ("design", "nominal", "a design that simulates")
    assert err.where is not None and err.where.endswith("c_gsa.toml")
    assert not (out / "tiny_gsa").exists()
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no partial folder


def test_cli_evaluate_list_report(tmp_path, capsys):
    assert main(["evaluate", "dmf", "--design", "k1=12732,c1=30,Jp=1.8,Js=0.9",
                 "--speed", "800", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["measures"]["std_Tg"]["value"] == pytest.approx(101.5147, rel=1e-5)
    assert main(["evaluate", "dmf_range", "--design", "eq47_min_F1",
                 "--measures", "std_Tg"]) == 0
    assert "N m rpm" in capsys.readouterr().out
    assert main(["evaluate", "dmf", "--design", "k1=12732", "--speed", "800"]) == 2
    assert "missing: c1, Jp, Js" in capsys.readouterr().err  # every missing variable
    assert main(["evaluate", "dmf", "--design", "nominal"]) == 2
    assert "speed" in capsys.readouterr().err
    assert main(["list"]) == 0
    listing = capsys.readouterr().out
    assert "dmf_tmd_range" in listing and "agemoea2" in listing and "timeseries" in listing
    assert main(["report", str(tmp_path / "nothing")]) == 2


def test_changed_problem_file_or_upstream_study_invalidates_finished_studies(
        configs, tmp_path, monkeypatch):
    import shutil

    from tvaopt.problems import list_problems
    probs = tmp_path / "problems"
    probs.mkdir()
    shutil.copy(list_problems()["dmf"], probs / "dmf.toml")
    monkeypatch.setenv("TVAOPT_PROBLEMS", str(probs))
    out = tmp_path / "out"
    files = [configs / "a_pareto.toml", configs / "b_sweep.toml"]
    run(files, out, workers=1, quiet=True, report=False)
    assert {o.status for o in run(files, out, workers=1, quiet=True, report=False)} == {
        "skipped"}
    text = (probs / "dmf.toml").read_text().replace("upper = 26242.0", "upper = 20000.0")
    (probs / "dmf.toml").write_text(text)
    again = run(files, out, workers=1, quiet=True, report=False)
    assert [o.status for o in again] == ["done", "done"]
    # changing and re-running only the upstream study invalidates the downstream one
    files[0].write_text(CONFIGS["a_pareto.toml"].replace("n_gen = 5", "n_gen = 6"))
    run([files[0]], out, workers=1, quiet=True, report=False)
    assert run([files[1]], out, workers=1, quiet=True, report=False)[0].status == "done"


def test_reuse_is_keyed_on_the_problem_files_a_study_reads(tmp_path):
    """A problem given by path: editing it reruns the study; editing an unrelated problem
    file (in the same folder) does not; the network file it reads counts too."""
    from tvaopt.problems import list_problems
    probs = tmp_path / "probs"
    probs.mkdir()
    truck = list_problems()["truck_driveline"].read_text()
    (probs / "truck_driveline.toml").write_text(truck)
    rng = list_problems()["truck_driveline_range"].read_text()
    (probs / "mine.toml").write_text(rng.replace('name = "truck_driveline_range"',
                                                 'name = "mine"'))
    (probs / "other.toml").write_text(list_problems()["dmf"].read_text())
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(f'version = 1\nkind = "sweep"\nname = "s"\nproblem = "{probs / "mine.toml"}"'
                   '\nspeeds = [800, 1200]\ndesigns = ["nominal"]\n')
    out = tmp_path / "out"

    def status() -> str:
        return run([cfg], out, workers=1, quiet=True, report=False)[0].status

    assert status() == "done" and status() == "skipped"
    (probs / "other.toml").write_text(list_problems()["dmf"].read_text() + "\n# edited\n")
    assert status() == "skipped"  # an unrelated problem file
    (probs / "mine.toml").write_text((probs / "mine.toml").read_text() + "\n# edited\n")
    assert status() == "done"  # the problem file itself
    (probs / "truck_driveline.toml").write_text(truck.replace("J = 90.0", "J = 95.0"))
    assert status() == "done"  # the network file it reads
    assert status() == "skipped"


def test_n_gen_counts_the_algorithms_real_population(tmp_path):
    from tvaopt.studies import load_config
    f = tmp_path / "moead.toml"
    f.write_text('version = 1\nkind = "pareto"\nproblem = "dmf"\nspeeds = [800]\n'
                 'algorithm = { name = "moead", pop_size = 20, n_neighbors = 5 }\nn_gen = 7\n')
    assert load_config(f).data["n_evals"] == 140
