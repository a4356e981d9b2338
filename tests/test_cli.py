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


def test_a_mistyped_task_id_in_set_is_named_unknown_with_the_closest_id(tmp_path):
    mission = Path(__file__).parent.parent / "missions" / "ex3.yaml"
    for command in (
        ["run", str(mission), "-o", str(tmp_path / "out")],
        ["sweep", str(mission), "-o", str(tmp_path / "s")],
    ):
        extra = ["--param", "tasks.alignment.gain=0.1,0.2"] if command[0] == "sweep" else []
        result = runner.invoke(app, [*command, *extra, "--set", "tasks.alignmnt.gain=0.1"])
        assert result.exit_code == 2 and "Traceback" not in result.output
        assert result.output.splitlines() == [
            "--set: tasks.alignmnt: unknown task id 'alignmnt'; did you mean 'alignment'? valid choices: "
            "alignment, horizontal, landing, min_altitude, orientation, position "
            "(a new task needs tasks.alignmnt.type)"
        ]
    assert not (tmp_path / "out").exists()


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


def test_messages_are_printed_literally(tmp_path):
    # Rich would turn :x: into an emoji and [red]...[/red] into colour (or fail on [/x]).
    mission = tmp_path / "m.yaml"
    mission.write_text(
        (ASSETS / "small.yaml").read_text().replace("robot: robust", "robot: ':x: [/bold] [red]r[/red]'")
    )
    result = runner.invoke(app, ["validate", str(mission)])
    assert result.exit_code == 2
    assert "unknown robot ':x: [/bold] [red]r[/red]'" in result.output
    assert "\u274c" not in result.output  # the emoji


def test_problems_in_values_with_newlines_stay_one_line(tmp_path):
    mission = tmp_path / "m.yaml"
    mission.write_text((ASSETS / "small.yaml").read_text().replace("robot: robust", 'robot: "line one\\nline two"'))
    result = runner.invoke(app, ["validate", str(mission)])
    assert result.exit_code == 2
    lines = [line for line in result.output.splitlines() if "robot" in line]
    assert len(lines) == 1 and "line one\\nline two" in lines[0]


def test_a_last_phase_without_condition_ran_to_the_end(tmp_path):
    from uvms_mission.cli.run import _phase_table

    summary = {
        "mission": "m",
        "completed": True,
        "end_reason": "duration",
        "phases": [
            {"name": "go", "action": "go", "entered_at": 0.0},
            {"name": "hold", "action": "hold", "entered_at": 5.0},
        ],
    }
    table = _phase_table(summary)
    assert list(table.columns[3].cells) == ["met", "none (ran to the end)"]
    summary["completed"] = False
    assert list(_phase_table(summary).columns[3].cells)[-1] == "not met (duration)"


def test_max_steps_bounds_run_and_validate(tmp_path):
    run_dir = tmp_path / "r"
    options = ["--set", "simulation.dt=0.001", "--max-steps", "20000", "-q"]
    refused = runner.invoke(app, ["run", str(ASSETS / "small.yaml"), "-o", str(run_dir), *options])
    assert refused.exit_code == 2 and not run_dir.exists()
    assert "30 s at dt = 0.001 s is 3e+04 steps; the limit is 20000 (--max-steps)" in refused.output
    small = runner.invoke(app, ["validate", str(ASSETS / "small.yaml"), "--max-steps", "1000"])
    assert small.exit_code == 2
    assert "simulation.duration: 30 s at dt = 0.01 s is 3e+03 steps; the limit is 1000 (--max-steps)" in small.output
    assert runner.invoke(app, ["validate", str(ASSETS / "small.yaml"), "--max-steps", "3000"]).exit_code == 0


def test_tasks_name_shows_one_type_with_its_origin_unit_math_and_parameters():
    from uvms_mission.tasks import alignment

    shown = runner.invoke(app, ["tasks", "alignment"], env={"COLUMNS": "200"})
    assert shown.exit_code == 0, shown.output
    lines = shown.output.splitlines()
    assert lines[0].startswith("alignment: Point the vehicle x axis at a world point")
    assert "from: uvms-mission (uvms_mission.tasks.alignment.Alignment)" in lines
    assert f"value: {alignment.Alignment.summary} [rad]" in lines
    assert "measured by: a compiled kernel" in lines
    # The math is the module's docstring after its first line, line by line.
    for line in alignment.__doc__.strip().splitlines()[2:]:
        assert line.strip() in shown.output
    for parameter in ("target", "dofs", "gain", "kind"):
        assert any(row.startswith(f"│ {parameter} ") for row in lines), parameter
    # One type's section is the catalogue's (docs/tasks.md), with --markdown.
    section = runner.invoke(app, ["tasks", "alignment", "--markdown"]).output
    catalogue = (ASSETS.parent.parent / "docs" / "tasks.md").read_text()
    assert section.startswith("## `alignment`") and section.strip() in catalogue


def test_tasks_name_of_no_type_exits_2_with_the_choices():
    result = runner.invoke(app, ["tasks", "vehicle_positon"])
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [
        "uvms tasks: unknown task type 'vehicle_positon'; did you mean 'vehicle_position'? valid choices: alignment, "
        "altitude, horizontal_attitude,"
        " joint_limits, manipulability, minimum_altitude, preferred_shape, tool_orientation, tool_position,"
        " vehicle_null_velocity, vehicle_orientation, vehicle_position, vehicle_velocity"
    ]
