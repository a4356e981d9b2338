"""uvms tune: Optuna studies stored in SQLite, resumable, reproducible, never crowning a failed trial."""

import json
import os
import shlex
import shutil
import signal
import sqlite3
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms_mission.cli import app
from uvms_mission.errors import InputError
from uvms_mission.formats.mission.compile import compile_mission
from uvms_mission.formats.mission.loader import load_mission
from uvms_mission.study import is_study_file, load_study, run_study, study_from_options
from uvms_mission.study.runner import TRIALS_FILE
from uvms_mission.sweep import InProcessExecutor, LocalPoolExecutor, multirun, run_sweep
from uvms_mission.sweep.point_run import point_metrics
from uvms_mission.sweep.table import read_table_rows

from .processes import uvms, wait_until

pytest.importorskip("optuna")

ASSETS = Path(__file__).parent / "assets"
SHORT = ["simulation.duration=8"]
GAIN = "tasks.position.gain"


def _study(tmp_path: Path, search: str = "0.2:2", **fields):
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    fields = {"minimize": "entered.stop", "trials": 8, "batch": 4, **fields}
    return study_from_options(tmp_path / "small.yaml", [f"{GAIN}={search}"], fields, SHORT)


def _states(database: Path) -> dict[str, int]:
    with sqlite3.connect(database) as connection:
        return dict(connection.execute("SELECT state, COUNT(*) FROM trials GROUP BY state").fetchall())


def _values(database: Path) -> dict[int, float]:
    query = "SELECT t.number, v.value FROM trials t JOIN trial_values v ON v.trial_id = t.trial_id"
    with sqlite3.connect(database) as connection:
        return dict(connection.execute(query).fetchall())


def test_the_study_is_in_sqlite_and_resume_adds_to_the_same_study(tmp_path):
    study = _study(tmp_path, constraint="completed")
    with InProcessExecutor() as executor:
        report = run_study(study, tmp_path / "out", executor)
    database = tmp_path / "out" / "study.db"
    states = _states(database)
    assert sum(states.values()) == 8 and set(states) <= {"COMPLETE", "FAIL"}
    assert states.get("COMPLETE", 0) == report.count("ok") + report.count("infeasible")
    with sqlite3.connect(database) as connection:
        assert connection.execute("SELECT study_name FROM studies").fetchall() == [("small_tune",)]
    first = _values(database)
    more = _study(tmp_path, constraint="completed", trials=12)
    with LocalPoolExecutor(2) as executor:
        resumed = run_study(more, tmp_path / "out", executor, resume=True)
    assert sum(_states(database).values()) == 12 and len(resumed.trials) == 12
    assert {number: value for number, value in _values(database).items() if number < 8} == first
    _, rows = read_table_rows(tmp_path / "out" / TRIALS_FILE)
    assert [row["trial"] for row in rows] == [str(n) for n in range(12)]
    assert all((tmp_path / "out" / row["run_dir"] / "point.json").is_file() for row in rows if row["run_dir"])


def test_the_same_seed_gives_the_same_trials_on_every_executor(tmp_path):
    with InProcessExecutor() as executor:
        serial = run_study(_study(tmp_path, trials=6), tmp_path / "serial", executor)
    with LocalPoolExecutor(2) as executor:
        pooled = run_study(_study(tmp_path, trials=6), tmp_path / "pool", executor)
    assert [(t.parameters, t.value) for t in serial.trials] == [(t.parameters, t.value) for t in pooled.trials]
    with InProcessExecutor() as executor:
        other = run_study(_study(tmp_path, trials=6, seed=9), tmp_path / "other", executor)
    assert [t.parameters for t in other.trials] != [t.parameters for t in serial.trials]


def test_the_best_trials_command_reproduces_its_metric_exactly(tmp_path):
    with InProcessExecutor() as executor:
        report = run_study(_study(tmp_path, sampler="random"), tmp_path / "out", executor)
    assert report.best is not None and report.command is not None
    words = shlex.split(report.command)
    assert words[:2] == ["uvms", "run"]
    result = CliRunner().invoke(app, [*words[1:], "-o", str(tmp_path / "again"), "-q"])
    assert result.exit_code == 0, result.output
    sets = [words[i + 1] for i, word in enumerate(words) if word == "--set"]
    plan = compile_mission(load_mission(words[2], sets))
    [value] = point_metrics(["entered.stop"], plan, tmp_path / "again").values()
    assert value == report.best.value
    summary = json.loads((tmp_path / "out" / "study.json").read_text())
    assert summary["best"]["command"] == report.command and summary["best"]["trial"] == report.best.number
    pytest.importorskip("pandas")
    import uvms_mission

    frame = uvms_mission.read_study(tmp_path / "out")
    assert list(frame.index) == list(range(8)) and frame.attrs["study"]["best"]["trial"] == report.best.number
    assert frame.loc[report.best.number, "value"] == report.best.value
    assert set(frame["status"]) <= {"ok", "failed"} and frame["error"].map(type).eq(str).all()


def test_a_one_parameter_study_is_at_least_as_good_as_a_five_point_grid(tmp_path):
    with LocalPoolExecutor(2) as executor:
        report = run_study(_study(tmp_path, trials=12), tmp_path / "tpe", executor)
        grid = multirun(tmp_path / "small.yaml", [f"{GAIN}={{linspace: [0.2, 2, 5]}}"], overrides=SHORT)
        swept = run_sweep(grid, tmp_path / "grid", executor)
    grid_values = [row.metrics["entered.stop"] for row in swept.rows if row.metrics.get("entered.stop") is not None]
    assert report.best is not None and grid_values
    assert report.best.value <= min(grid_values)


def test_failed_and_infeasible_trials_are_recorded_and_never_the_best(tmp_path):
    # Gains below ~0.35 do not reach the waypoint in 8 s: no entered.stop, a failed trial.
    # The constraint refuses the fastest runs, so the best is a slower, feasible one.
    study = _study(tmp_path, "0.05:2:log", trials=10, batch=5, sampler="random", constraint="entered.stop > 4")
    with InProcessExecutor() as executor:
        report = run_study(study, tmp_path / "out", executor)
    statuses = {row.status for row in report.trials}
    assert {"failed", "infeasible", "ok"} <= statuses, statuses
    failed = [row for row in report.trials if row.status == "failed"]
    assert all(row.value is None and "entered.stop has no value" in row.error for row in failed)
    assert report.best is not None and report.best.status == "ok" and report.best.value > 4
    infeasible = [row.value for row in report.trials if row.status == "infeasible"]
    assert min(infeasible) < report.best.value  # better, but violating the constraint
    assert _states(tmp_path / "out" / "study.db")["FAIL"] == len(failed)


def test_a_killed_tune_resumes_without_losing_a_finished_trial(tmp_path):
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    output = tmp_path / "out"
    arguments = [
        "tune",
        str(tmp_path / "small.yaml"),
        "--param",
        f"{GAIN}=0.2:2",
        "--minimize",
        "end_time",
        "--trials",
        "16",
        "--batch",
        "2",
        "--set",
        "simulation.duration=8",
        "-o",
        str(output),
        "-w",
        "2",
        "-q",
    ]
    command = subprocess.Popen(uvms(*arguments), start_new_session=True)
    database = output / "study.db"

    def told() -> int:
        try:
            return _states(database).get("COMPLETE", 0)
        except sqlite3.Error:
            return 0

    try:
        assert wait_until(lambda: told() >= 4, timeout=240), "the study did not get going"
        os.kill(command.pid, signal.SIGKILL)
        command.wait(timeout=30)
    finally:
        if command.poll() is None:
            os.killpg(command.pid, signal.SIGKILL)
    before = _values(database)
    assert 4 <= len(before) < 16
    resumed = subprocess.run(uvms(*arguments, "--resume"), capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    after = _values(database)
    assert {number: after[number] for number in before} == before
    states = _states(database)
    assert states.get("RUNNING", 0) == 0 and states["COMPLETE"] == 16


def test_study_files_are_validated_and_located(tmp_path):
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    path = tmp_path / "study.yaml"
    path.write_text(
        "name: s\nmission: small.yaml\nparameters:\n"
        "  tasks.orientation.gain: {low: -1, high: 2}\n"
        "  tasks.position.nowhere: {choice: [1, 2]}\n"
        "  tasks.position.gain: {low: 0, high: 1.0, log: true}\n"
        "minimize: final.nothing\nconstraint: completed and\n"
    )
    assert is_study_file(path)
    with pytest.raises(InputError) as caught:
        load_study(path)
    problems = [str(problem) for problem in caught.value.problems]
    assert problems == [f"{path}:6:25: parameters.tasks.position.gain.low: a log scale needs a positive low"]
    path.write_text(path.read_text().replace("log: true", "log: false"))
    with pytest.raises(InputError) as caught:
        load_study(path)
    problems = [str(problem) for problem in caught.value.problems]
    assert any(p.startswith(f"{path}:7:1: minimize: unknown task 'nothing'") for p in problems), problems
    assert any(p.startswith(f"{path}:8:1: constraint: ") and "ends where a value" in p for p in problems), problems
    expected = f"{path}:4:3: parameters.tasks.orientation.gain: tasks.orientation.gain = -1.0: Input should be greater"
    assert any(p.startswith(expected) for p in problems), problems
    assert any("parameters.tasks.position.nowhere" in p for p in problems), problems
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 2 and result.output.count(str(path)) == len(problems)


def test_the_command_line_says_what_is_wrong(tmp_path):
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    mission = str(tmp_path / "small.yaml")
    both = CliRunner().invoke(app, ["tune", mission, "--param", f"{GAIN}=0.2:2", "--minimize", "a", "--maximize", "b"])
    assert both.exit_code == 2 and "exactly one of minimize and maximize" in both.output
    bad = CliRunner().invoke(app, ["tune", mission, "--param", GAIN, "--minimize", "end_time"])
    assert bad.exit_code == 2 and "--param: " in bad.output and "dotted.path=LOW:HIGH" in bad.output
    searched = ["--param", f"{GAIN}=0.2:2", "--param", "coordination=single,parallel", "--log"]
    options = ["--maximize", "min_altitude", "--trials", "4", "--set", "simulation.duration=3", "-w", "1"]
    result = CliRunner().invoke(app, ["tune", mission, *searched, *options, "-o", str(tmp_path / "out"), "--json"])
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    assert document["direction"] == "maximize" and len(document["trials"]) == 4
    assert {t["parameters"]["coordination"] for t in document["trials"]} <= {"single", "parallel"}
    assert document["command"].startswith("uvms run ") and (tmp_path / "out" / "figures" / "history.png").is_file()


def test_resume_on_workers_without_the_run_folders_reuses_a_trial_a_kill_left_written(tmp_path):
    import optuna

    from tests.test_sweep import NotSharingExecutor
    from uvms_mission.study.runner import distributions
    from uvms_mission.study.space import point_of
    from uvms_mission.sweep.point_run import PointJob, run_point

    study = _study(tmp_path, trials=4)
    with InProcessExecutor() as executor:
        run_study(study, tmp_path / "out", executor)
    # As a killed tune leaves it: a trial asked (RUNNING in the database) whose run folder was written.
    storage = f"sqlite:///{(tmp_path / 'out' / 'study.db').resolve()}"
    stored = optuna.load_study(study_name=study.spec.name, storage=storage)
    stored.enqueue_trial({GAIN: 1.5})  # a gain that stops within the 8 s
    asked = stored.ask(distributions(study.spec.parameters))
    point = point_of(study.spec.parameters, asked.params)
    run_dir = tmp_path / "out" / "runs" / f"{asked.number:04d}"
    written = run_point(PointJob(study.recipe(None), asked.number, point, run_dir, False))
    assert written.status == "ok"
    stamp = (run_dir / "results.csv").stat().st_mtime_ns
    resumed = _study(tmp_path, trials=5)
    with NotSharingExecutor() as executor:
        run_study(resumed, tmp_path / "out", executor, resume=True)
    assert asked.number not in executor.sent and (run_dir / "results.csv").stat().st_mtime_ns == stamp
    told = optuna.load_study(study_name=study.spec.name, storage=storage).trials[asked.number]
    assert told.state.name == "COMPLETE" and told.value == written.metrics["entered.stop"]
