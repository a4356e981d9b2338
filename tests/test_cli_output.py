import csv
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from rich.table import Table
from typer.testing import CliRunner

from uvms_mission.cli import app
from uvms_mission.cli.consoles import PipeConsole
from uvms_mission.cli.output import Reporter, error_document, finite
from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.formats.examples import examples

ASSETS = Path(__file__).parent / "assets"
UVMS = shutil.which("uvms", path=str(Path(sys.executable).parent)) or "uvms"
runner = CliRunner()


def wide_table() -> Table:
    table = Table()
    for index in range(12):
        table.add_column(f"final.task_number_{index}")
    table.add_row(*(f"0.{index}123456789" for index in range(12)))
    return table


def test_pipe_console_keeps_every_cell_whole_off_a_terminal():
    stream = io.StringIO()
    PipeConsole(file=stream).print(wide_table())
    lines = stream.getvalue().splitlines()
    assert len(lines) == 5  # top rule, header, rule, the row, bottom rule: nothing wrapped
    for index in range(12):
        assert f"final.task_number_{index}" in lines[1] and f"0.{index}123456789" in lines[3]


def test_pipe_console_still_wraps_on_a_terminal():
    stream = io.StringIO()
    PipeConsole(file=stream, force_terminal=True, color_system=None, width=60).print(wide_table())
    assert all(len(line) <= 60 for line in stream.getvalue().splitlines())


def test_finite_replaces_nan_for_json():
    assert finite({"a": [1.0, float("nan")], "b": float("inf"), "c": "x"}) == {"a": [1.0, None], "b": None, "c": "x"}


def test_piped_examples_listing_is_never_cut_mid_word():
    env = {**os.environ, "COLUMNS": "60"}
    done = subprocess.run(f"'{UVMS}' examples | cat", shell=True, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    for example in examples():
        assert any(example.name in line and example.description in line for line in lines), example.name


def invoke_json(args: list[str]) -> tuple[int, dict]:
    result = runner.invoke(app, [*args, "--json"])
    return result.exit_code, json.loads(result.stdout)  # stdout holds one JSON document and nothing else


def test_validate_json_lists_each_file_with_its_problems():
    broken = ASSETS / "broken" / "unknown_id.yaml"
    code, document = invoke_json(["validate", str(ASSETS / "small.yaml"), str(broken)])
    assert code == 2
    assert document["ok"] is False
    good, bad = document["files"]
    assert good == {"file": str(ASSETS / "small.yaml"), "ok": True, "problems": []}
    assert bad["file"] == str(broken) and bad["ok"] is False
    assert bad["problems"][0] == {
        "file": str(broken),
        "line": 11,
        "column": 5,
        "field": "hierarchy[1]",
        "message": "unknown task 'orientation'; valid choices: position",
    }
    code, document = invoke_json(["validate", str(ASSETS / "small.yaml")])
    assert code == 0 and document["ok"] is True


def test_run_json_prints_the_summary_and_the_run_directory(tmp_path):
    out = tmp_path / "run"
    code, document = invoke_json(["run", str(ASSETS / "small.yaml"), "-o", str(out), "--set", "simulation.duration=2"])
    assert code == 0
    assert document["ok"] is True and document["run_dir"] == str(out)
    assert document["summary"] == json.loads((out / "summary.json").read_text())
    code, again = invoke_json(["run", str(ASSETS / "small.yaml"), "-o", str(out)])
    assert code == 1 and again == {"ok": False, "error": again["error"]} and "--force" in again["error"]
    code, bad = invoke_json(["run", str(ASSETS / "small.yaml"), "-o", str(tmp_path / "x"), "--set", "simulation.dt=-1"])
    assert code == 2 and bad["ok"] is False and bad["problems"][0]["field"] == "simulation.dt"


@pytest.fixture(scope="module")
def sweep_with_a_failure(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    shutil.copy(ASSETS / "small.yaml", folder / "small.yaml")
    sweep_file = folder / "gains.yaml"
    sweep_file.write_text(
        "name: gains\nmission: small.yaml\nparameters:\n  tasks.position.gain: [0.8, -1]\n"
        "overrides: {simulation.duration: 4}\n"
        "metrics: [completed, end_time, entered.stop, final.position, final.orientation, min.z, wall_time]\n"
    )
    return sweep_file


def test_sweep_json_prints_the_rows_as_the_table_has_them(sweep_with_a_failure, tmp_path):
    out = tmp_path / "out"
    code, document = invoke_json(["sweep", str(sweep_with_a_failure), "-o", str(out), "-w", "1"])
    assert code == 1  # the exit code still counts the failed runs
    assert document["ok"] is False and document["failed"] == 1
    assert document["table"] == str(out / "sweep.csv") and document["directory"] == str(out)
    with (out / "sweep.csv").open() as handle:
        table = list(csv.DictReader(handle))
    assert document["columns"] == list(table[0])
    assert [list(row) for row in document["rows"]] == [document["columns"]] * 2
    ok, failed = document["rows"]
    assert ok["status"] == "ok" and ok["tasks.position.gain"] == 0.8 and isinstance(ok["completed"], bool)
    assert float(table[0]["final.position"]) == pytest.approx(ok["final.position"], rel=1e-9)
    assert failed["status"] == "failed" and failed["error"] and failed["final.position"] is None
    # --dry-run validates every point's mission: the gain of -1 is reported where the file gives it.
    code, checked = invoke_json(["sweep", str(sweep_with_a_failure), "--dry-run"])
    assert code == 2 and checked["ok"] is False
    assert [p["field"] for p in checked["problems"]] == ["parameters.tasks.position.gain[1]"]
    fixed = ["--param", "tasks.position.gain=0.8,0.4"]
    code, points = invoke_json(["sweep", str(sweep_with_a_failure), "--dry-run", *fixed])
    assert code == 0 and [p["tasks.position.gain"] for p in points["points"]] == [0.8, 0.4]


def test_piped_sweep_table_keeps_every_cell_whole(sweep_with_a_failure, tmp_path):
    result = runner.invoke(app, ["sweep", str(sweep_with_a_failure), "-o", str(tmp_path / "out"), "-w", "1"])
    assert result.exit_code == 1
    header = next(line for line in result.stdout.splitlines() if "status" in line)
    for column in ("#", "status", "tasks.position.gain", "completed", "end_time", "final.position", "wall_time"):
        assert f" {column} " in header
    row = next(line for line in result.stdout.splitlines() if "│ 0 " in line)
    with (tmp_path / "out" / "sweep.csv").open() as handle:
        final_position = float(next(csv.DictReader(handle))["final.position"])
    assert f"{final_position:.4g}" in row


def _report_everything(out: Reporter) -> None:
    """One message of every kind, as a command would send them."""
    out.note("compiling")
    out.ok("m.yaml", ": 3 runs")
    out.show(Table("column"), "a line [red]not markup[/red]")
    with out.progress("runs", "{task.completed}/{task.total}", 2) as bar:
        bar.update(advance=1)
    out.document({"ok": True, "value": float("nan")})
    out.error("a failure\nover two lines")


@pytest.mark.parametrize(
    ("quiet", "json_", "stdout"),
    [
        (False, False, ["ok m.yaml: 3 runs", "column", "a line [red]not markup[/red]"]),
        (True, False, ["ok m.yaml: 3 runs"]),
        (False, True, ['"ok": true', '"value": null']),
        (True, True, ['"ok": true', '"value": null']),
    ],
)
def test_reporter_modes_share_stderr_and_differ_on_stdout(capsys, monkeypatch, quiet, json_, stdout):
    monkeypatch.setenv("NO_COLOR", "1")
    _report_everything(Reporter(quiet, json_))
    captured = capsys.readouterr()
    assert captured.err.splitlines() == ["note: compiling", "a failure\\nover two lines"]  # one line each, every mode
    for text in stdout:
        assert text in captured.out
    if json_:
        assert json.loads(captured.out) == {"ok": True, "value": None}  # the document and nothing else
    else:
        assert "column" in captured.out or quiet
        assert '"ok"' not in captured.out and ("column" not in captured.out) == quiet


@pytest.mark.parametrize("json_", [False, True])
def test_reporter_fail_gives_exit_two_for_input_and_one_for_anything_else(capsys, json_):
    out = Reporter(json_=json_)
    problems = InputError([Problem("m.yaml", 3, 5, "tasks.tool.gain", "must be > 0"), Problem("m.yaml", 0, 0, "", "x")])
    assert out.fail(problems).exit_code == 2
    first = capsys.readouterr()
    assert first.err.splitlines() == ["m.yaml:3:5: tasks.tool.gain: must be > 0", "m.yaml: x"]
    assert out.fail(UvmsMissionError("disk full")).exit_code == 1
    second = capsys.readouterr()
    assert second.err == "error: disk full\n"
    assert out.interrupted("nothing was run").exit_code == 130
    assert capsys.readouterr().err == "interrupted: nothing was run\n"
    if json_:
        assert json.loads(first.out) == error_document(problems)
        assert json.loads(first.out)["problems"][0]["field"] == "tasks.tool.gain"
        assert json.loads(second.out) == {"ok": False, "error": "disk full"}
    else:
        assert first.out == second.out == ""


def test_reporter_writes_a_command_s_product_as_it_is_in_every_mode(capsys):
    for quiet in (False, True):
        Reporter(quiet).write('{"type": "object"}\n[red]kept[/red]')
    assert capsys.readouterr().out == '{"type": "object"}\n[red]kept[/red]' * 2
