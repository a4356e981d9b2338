"""The ``uvms`` command line: parse, call the library, report with rich."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from uvms_mission import api
from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.mission.loader import load_mission
from uvms_mission.mission.schema import TASK_SPECS, MissionSpec
from uvms_mission.tasks.registry import TASK_TYPES

app = typer.Typer(
    add_completion=False, no_args_is_help=True, help="Run UVMS missions under iCAT task-priority control."
)
console = Console()
errors = Console(stderr=True)

EXIT_INPUT = 2
EXIT_FAILURE = 1


def _report_input_error(error: InputError) -> None:
    for problem in error.problems:
        errors.print(str(problem), markup=False, highlight=False, soft_wrap=True)


@app.command()
def validate(files: Annotated[list[Path], typer.Argument(help="mission files to check")]) -> None:
    """Check mission files; print one line per problem (FILE:LINE:COLUMN: field: message)."""
    failed = 0
    for file in files:
        try:
            api.compile(load_mission(file))
        except InputError as error:
            failed += 1
            _report_input_error(error)
        except UvmsMissionError as error:
            failed += 1
            errors.print(f"{file}: {error}", markup=False, highlight=False)
        else:
            console.print(f"[green]ok[/green] {file}")
    if failed:
        raise typer.Exit(EXIT_INPUT)


def _phase_table(summary: dict) -> Table:
    table = Table(title=f"mission {summary['mission']}")
    table.add_column("phase")
    table.add_column("action")
    table.add_column("entered at [s]", justify="right")
    table.add_column("exit condition", justify="center")
    phases = summary["phases"]
    for index, phase in enumerate(phases):
        entered = phase["entered_at"]
        next_entered = phases[index + 1]["entered_at"] if index + 1 < len(phases) else None
        if entered is None:
            met = "not reached"
        elif index + 1 < len(phases):
            met = "met" if next_entered is not None else "not met"
        else:
            met = "met" if summary["end_reason"] == "condition" else "not met (duration)"
        table.add_row(phase["name"], phase["action"], "-" if entered is None else f"{entered:.3f}", met)
    return table


def _final_table(summary: dict) -> Table:
    table = Table(title="final task values")
    table.add_column("task")
    table.add_column("control variable", justify="right")
    for task_id, value in summary["final"].items():
        table.add_row(task_id, "n/a" if value is None else f"{value:.4g}")
    return table


@app.command()
def run(
    file: Annotated[Path, typer.Argument(help="mission file")],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="run directory (default runs/<mission name>)")
    ] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="override: dotted.path=value (repeatable)")] = None,
    force: Annotated[bool, typer.Option("--force", help="replace an existing run directory")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar and no tables")] = False,
) -> None:
    """Run a mission and write results.csv, summary.json and mission.yaml."""
    try:
        mission = load_mission(file, set_ or [])
        run_dir = output or Path("runs") / mission.spec.name
        duration = mission.spec.simulation.duration
        if quiet:
            result = api.run(mission, output=run_dir, force=force)
        else:
            with Progress(
                TextColumn("[bold]{task.fields[phase]}"),
                BarColumn(),
                TextColumn("t = {task.completed:.1f} / {task.total:.1f} s"),
                TimeElapsedColumn(),
                console=console,
                transient=True,
            ) as bar:
                job = bar.add_task("run", total=duration, phase="")
                result = api.run(
                    mission,
                    output=run_dir,
                    force=force,
                    progress=lambda t, phase: bar.update(job, completed=t, phase=phase),
                )
    except InputError as error:
        _report_input_error(error)
        raise typer.Exit(EXIT_INPUT) from None
    except UvmsMissionError as error:
        errors.print(f"error: {error}", markup=False, highlight=False)
        raise typer.Exit(EXIT_FAILURE) from None
    summary = result.summary
    if not quiet:
        console.print(_phase_table(summary))
        console.print(_final_table(summary))
        altitude = summary["min_altitude"]
        console.print(
            f"{'completed' if summary['completed'] else 'timed out'} at t = {summary['end_time']:.3f} s, "
            f"{summary['steps']} steps in {summary['wall_time_s']:.2f} s "
            f"({summary['steps'] / max(summary['wall_time_s'], 1e-9):.0f} steps/s); "
            f"min altitude {'n/a' if altitude is None else f'{altitude:.3f} m'}; results in {run_dir}"
        )


@app.command()
def tasks() -> None:
    """List the task types with their parameters."""
    table = Table(title="task types")
    table.add_column("type")
    table.add_column("description")
    table.add_column("parameters (default)")
    common = {"description", "type"}
    for name, cls in TASK_TYPES.items():
        spec = TASK_SPECS[name]
        parameters = []
        for field_name, info in spec.model_fields.items():
            if field_name in common:
                continue
            default = "required" if info.is_required() else info.get_default(call_default_factory=True)
            parameters.append(f"{field_name}={default}")
        table.add_row(name, cls.summary, ", ".join(parameters))
    console.print(table)


@app.command()
def schema() -> None:
    """Print the JSON Schema of mission files."""
    typer.echo(json.dumps(MissionSpec.model_json_schema(by_alias=True), indent=2))


def main() -> None:
    """Entry point of the ``uvms`` script."""
    app()
