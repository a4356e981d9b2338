import json
import os
import shutil
from datetime import UTC, datetime
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms_mission import api
from uvms_mission.cli import app
from uvms_mission.runs.listing import FROM_MODIFIED, FROM_PROVENANCE, find_runs

ASSETS = Path(__file__).parent / "assets"
runner = CliRunner()


def set_started(run_dir: Path, started_at: str | None) -> None:
    path = run_dir / "summary.json"
    summary = json.loads(path.read_text())
    if started_at is None:
        del summary["provenance"]
    else:
        summary["provenance"]["started_at"] = started_at
    path.write_text(json.dumps(summary))


@pytest.fixture(scope="module")
def runs_dir(tmp_path_factory):
    """runs/: three runs at known times, one written before provenance, a link, a staging folder, a sweep."""
    root = tmp_path_factory.mktemp("listing") / "runs"
    api.run(ASSETS / "small.yaml", overrides=["simulation.duration=2"], output=root / "small" / "first")
    api.run(ASSETS / "small.yaml", overrides=["simulation.duration=3"], output=root / "small" / "second")
    shutil.copytree(root / "small" / "first", root / "old")
    set_started(root / "small" / "first", "2026-12-14T10:00:00Z")
    set_started(root / "small" / "second", "2026-12-14T11:00:00Z")
    set_started(root / "old", None)
    stamp = datetime(2026, 12, 13, 9, 0, 0, tzinfo=UTC).timestamp()
    os.utime(root / "old" / "summary.json", (stamp, stamp))
    (root / "small" / "latest").symlink_to("second")
    shutil.copytree(root / "small" / "first", root / "small" / ".third.partial-x")  # a run being written
    (root / "notes").mkdir()
    (root / "notes" / "summary.json").write_text("{}")  # no results.csv: not a run
    return root


def test_find_runs_lists_each_run_once_newest_first(runs_dir):
    entries = find_runs(runs_dir)
    assert [entry.path.relative_to(runs_dir).as_posix() for entry in entries] == [
        "small/second",
        "small/first",
        "old",
    ]
    second, _, old = entries
    assert second.started_at == datetime(2026, 12, 14, 11, tzinfo=UTC) and second.time_source == FROM_PROVENANCE
    assert old.started_at == datetime(2026, 12, 13, 9, tzinfo=UTC) and old.time_source == FROM_MODIFIED
    assert second.mission == "small" and set(second.final) == {"horizontal", "hold", "position", "orientation"}
    assert find_runs(runs_dir / "small" / "first")[0].path == runs_dir / "small" / "first"


def test_runs_command_table(runs_dir):
    result = runner.invoke(app, ["runs", str(runs_dir)])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    rows = [line for line in lines if line.startswith("│")]
    assert [row.split("│")[1].strip() for row in rows] == ["small/second", "small/first", "old"]
    assert "2026-12-14 11:00:00" in rows[0] and "(file time)" in rows[2]
    summary = json.loads((runs_dir / "small" / "second" / "summary.json").read_text())
    assert f"position={summary['final']['position']:.4g}" in rows[0]
    assert "runs below" in lines[0] and "3" in lines[0]
    header = next(line for line in lines if line.startswith("┃"))
    column = [part.strip() for part in header.split("┃")].index("overrides")
    cells = [[part.strip() for part in row.split("│")][column] for row in rows]
    assert cells == ["simulation.duration=3", "simulation.duration=2", "?"]  # the last has no provenance


def test_runs_command_json_and_limit(runs_dir):
    result = runner.invoke(app, ["runs", str(runs_dir), "--json", "-n", "2"])
    assert result.exit_code == 0
    document = json.loads(result.stdout)
    assert [run["name"] for run in document["runs"]] == ["small/second", "small/first"]
    newest = document["runs"][0]
    assert newest["started_at"] == "2026-12-14T11:00:00Z" and newest["overrides"] == ["simulation.duration=3"]
    assert newest["end_time"] == pytest.approx(3.0, abs=0.02) and newest["completed"] is False
    assert newest["run_dir"] == str(runs_dir / "small" / "second")


def test_runs_of_a_missing_directory_is_an_input_error(tmp_path):
    result = runner.invoke(app, ["runs", str(tmp_path / "nowhere")])
    assert result.exit_code == 2 and "no such directory" in result.output
    empty = runner.invoke(app, ["runs", str(tmp_path)])
    assert empty.exit_code == 0 and "no run directories" in empty.stdout
