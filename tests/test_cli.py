import json
from pathlib import Path

from typer.testing import CliRunner

from uvms_mission.cli import app

ASSETS = Path(__file__).parent / "assets"
runner = CliRunner()


def test_validate_ok_and_broken():
    ok = runner.invoke(app, ["validate", str(ASSETS / "small.yaml")])
    assert ok.exit_code == 0 and "ok" in ok.output
    broken = ASSETS / "broken" / "unknown_id.yaml"
    bad = runner.invoke(app, ["validate", str(broken)])
    assert bad.exit_code == 2
    assert f"{broken}:11:5: hierarchy[1]: unknown task 'orientation'" in bad.output
    assert "Traceback" not in bad.output


def test_run_writes_results_and_prints_tables(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(app, ["run", str(ASSETS / "small.yaml"), "-o", str(out), "--set", "simulation.duration=3"])
    assert result.exit_code == 0, result.output
    assert "final task values" in result.output and "go" in result.output
    assert json.loads((out / "summary.json").read_text())["mission"] == "small"
    again = runner.invoke(app, ["run", str(ASSETS / "small.yaml"), "-o", str(out), "--quiet"])
    assert again.exit_code == 1 and "--force" in again.output


def test_run_bad_override_exits_2(tmp_path):
    result = runner.invoke(
        app, ["run", str(ASSETS / "small.yaml"), "-o", str(tmp_path / "x"), "--set", "simulation.dt=-1"]
    )
    assert result.exit_code == 2
    assert "simulation.dt" in result.output
    assert not (tmp_path / "x").exists()


def test_tasks_and_schema_commands():
    listing = runner.invoke(app, ["tasks"])
    assert listing.exit_code == 0 and "minimum_altitude" in listing.output
    schema = runner.invoke(app, ["schema"])
    assert schema.exit_code == 0 and json.loads(schema.output)["title"] == "MissionSpec"
