import csv
import io
import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from uvms_mission.errors import InputError
from uvms_mission.runs.folders import LATEST, NewRunFolder
from uvms_mission.runs.results import EXPECTED_RUN, RESULTS_FILE, results_csv_text, run_folder_of, write_run
from uvms_mission.simulation.run_result import RunResult

from .conftest import run_mission
from .trajectories import shipped_missions

ASSETS = Path(__file__).parent / "assets"


def csv_module_text(result: RunResult) -> str:
    """results.csv as the csv module writes the cells: what the file has always held."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(result.columns)
    phase = result.columns.index("phase")
    for row in result.data:
        cells = ["" if math.isnan(value) else f"{value:.10g}" for value in row]
        cells[phase] = result.phase_names[int(row[phase])]
        writer.writerow(cells)
    return buffer.getvalue()


def test_results_csv_is_the_csv_modules_text_byte_for_byte():
    result = run_mission(ASSETS / "small.yaml")
    assert results_csv_text(result) == csv_module_text(result)
    odd = RunResult(
        ["t", "phase", "x"],
        np.array([[0.0, 0.0, math.nan], [0.1, 1.0, math.inf], [1e-12, 1.0, -123456.789012345]]),
        ['go, then "stop"', "stop"],
        {},
    )
    assert results_csv_text(odd) == csv_module_text(odd)
    assert results_csv_text(odd).splitlines()[1] == '0,"go, then ""stop""",'


def fake_run(mission: str = "fake") -> RunResult:
    data = np.column_stack([np.arange(4) * 0.1, np.zeros(4), np.arange(4.0)])
    return RunResult(["t", "phase", "x"], data, ["go"], {"mission": mission})


def one_problem(path) -> str:
    with pytest.raises(InputError) as caught:
        run_folder_of(path)
    (problem,) = caught.value.problems
    assert "\n" not in str(problem) and str(problem).startswith(f"{path}: ")
    return str(problem)


def test_a_missions_folder_of_runs_gives_its_latest_run(tmp_path):
    base = tmp_path / "runs" / "fake"
    first = write_run(NewRunFolder(base), fake_run())
    second = write_run(NewRunFolder(base), fake_run())  # the same second: named with -2
    assert os.readlink(base / LATEST) == second.name
    assert run_folder_of(base) == second  # the link's target: messages and pages name the run
    assert run_folder_of(first) == first and run_folder_of(base / LATEST) == base / LATEST  # a run is itself
    (base / LATEST).unlink()  # where links cannot be made: the newest by start time, then suffix
    assert run_folder_of(base) == second
    for name in ("20261214-203015", "20261214-203015-2", "20261214-203015-10", "20991231-235959"):
        shutil.copytree(first, base / name)
    (base / "20991231-235959" / RESULTS_FILE).unlink()  # not a run: passed over
    (base / "zz-not-a-time").mkdir()
    assert run_folder_of(base) == second  # today's runs are newer than 2026-12-14's
    for path in (first, second, base / "20261214-203015-2"):
        shutil.rmtree(path)
    assert run_folder_of(base) == base / "20261214-203015-10"  # suffixes compare as numbers


def test_a_missions_folder_whose_latest_is_gone_says_so(tmp_path):
    base = tmp_path / "fake"
    run = write_run(NewRunFolder(base), fake_run())
    shutil.rmtree(run)
    message = one_problem(base)
    assert f"its latest ({run.name}) is not a run folder" in message and EXPECTED_RUN in message


@pytest.mark.parametrize(
    ("make", "said"),
    [
        (lambda path: None, "no such run directory"),
        (lambda path: path.write_text("x"), "a file, not a folder"),
        (lambda path: path.mkdir(), "an empty folder"),
        (lambda path: (path.mkdir(), (path / "notes.txt").write_text("x")), "it holds notes.txt"),
        (lambda path: (path.mkdir(), (path / ".uvms-sweep").write_text('{"kind": "sweep"}')), "a sweep or study"),
    ],
    ids=["missing", "file", "empty", "other files", "sweep"],
)
def test_a_folder_that_is_neither_is_named_for_what_it_is(tmp_path, make, said):
    path = tmp_path / "given"
    make(path)
    message = one_problem(path)
    assert said in message and message.endswith(EXPECTED_RUN)


def test_a_folder_of_runs_not_named_by_time_asks_for_one_of_them(tmp_path):
    for name in ("0000", "0001", "0002", "0003"):
        write_run(tmp_path / "runs" / name, fake_run())
    message = one_problem(tmp_path / "runs")
    assert "a folder of 4 run folders (0000, 0001, 0002 and 1 more), none named by a start time" in message


@pytest.mark.parametrize("name", sorted(shipped_missions()))
def test_the_effective_mission_is_pyyamls_own_text(name):
    # libyaml's emitter writes the text; it must be the pure-Python emitter's, byte for byte.
    import yaml

    from uvms_mission import api
    from uvms_mission.runs.results import effective_mission_text, record_of

    mission = api.load(shipped_missions()[name], ["simulation.duration=1"])
    text = effective_mission_text(mission)
    document = record_of(mission).document
    assert text.split("\n", 1)[1] == yaml.dump(document, Dumper=yaml.SafeDumper, sort_keys=False)
    assert yaml.safe_load(text) == document


DAMAGES = {  # file -> (its damaged text, the line named, what the message says)
    "empty table": ("results.csv", "", 1, "is empty"),
    "no phase column": ("results.csv", "t,x\n0,1\n", 1, "no 'phase' column"),
    "header only": ("results.csv", "t,phase\n", 2, "holds no rows"),
    "short row": ("results.csv", "t,phase,x\n0,a,1\n0.1,a\n", 3, "the row has 2 cells, the header 3"),
    "not a number": ("results.csv", "t,phase,x\n0,a,1\n0.1,a,abc\n", 3, "x: 'abc' is not a number"),
    "summary cut short": ("summary.json", '{"mission": "fake",\n "completed"', 2, "not valid JSON"),
    "summary a list": ("summary.json", "[1, 2]", 1, "holds a JSON list, not an object"),
    "scene cut short": ("scene.json", "{", 1, "not valid JSON"),
}


@pytest.mark.parametrize("damage", sorted(DAMAGES))
def test_a_damaged_run_file_is_one_located_problem(tmp_path, damage):
    from uvms_mission.viz import read_run_data

    run_dir = write_run(NewRunFolder(tmp_path / "runs" / "fake"), fake_run())
    name, text, line, said = DAMAGES[damage]
    (run_dir / name).write_text(text)
    with pytest.raises(InputError) as caught:
        read_run_data(run_dir)
    (problem,) = caught.value.problems
    assert (problem.file, problem.line) == (str(run_dir / name), line)
    assert said in str(problem) and "\n" not in str(problem)


def test_the_commands_that_read_a_run_refuse_a_damaged_one_in_one_line(tmp_path):
    from typer.testing import CliRunner

    from uvms_mission.cli import app

    run_dir = write_run(NewRunFolder(tmp_path / "runs" / "fake"), fake_run())
    (run_dir / "summary.json").write_text("{")
    for command in (["report", str(run_dir)], ["plot", str(run_dir)], ["export", str(run_dir)]):
        done = CliRunner().invoke(app, command)
        assert done.exit_code == 2, (command, done.output)
        assert "Traceback" not in done.output and f"{run_dir / 'summary.json'}:1:2: not valid JSON" in done.output
