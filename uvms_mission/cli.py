"""The ``uvms`` command line: parse, call the library, report with rich."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer
from pydantic import BaseModel
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from uvms_mission import api
from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.mission.loader import load_mission
from uvms_mission.mission.schema import TASK_SPECS, MissionSpec
from uvms_mission.sweep import SweepReport, SweepSpec, load_sweep, make_executor, run_sweep
from uvms_mission.sweep.metrics import metric_text
from uvms_mission.sweep.runner import TABLE_FILE
from uvms_mission.tasks.registry import TASK_TYPES
from uvms_mission.viz import (
    RunData,
    read_run_data,
    run_figures,
    save_figures,
    sweep_figures,
    write_replay,
    write_report,
)
from uvms_mission.viz.run_figures import FORMATS

app = typer.Typer(
    add_completion=False, no_args_is_help=True, help="Run UVMS missions under iCAT task-priority control."
)
console = Console()
errors = Console(stderr=True)

EXIT_INPUT = 2
EXIT_FAILURE = 1
EXIT_INTERRUPTED = 130
MAX_FAILED_EXIT = 100


def _report_input_error(error: InputError) -> None:
    for problem in error.problems:
        errors.print(str(problem), markup=False, highlight=False, soft_wrap=True)


def _fail(error: UvmsMissionError) -> typer.Exit:
    if isinstance(error, InputError):
        _report_input_error(error)
        return typer.Exit(EXIT_INPUT)
    errors.print(f"error: {error}", markup=False, highlight=False)
    return typer.Exit(EXIT_FAILURE)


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
    except UvmsMissionError as error:
        raise _fail(error) from None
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


def _cell(value: object) -> str:
    """A parameter or metric for the terminal (sweep.csv keeps every digit)."""
    if isinstance(value, float):
        return f"{value:.4g}"
    return metric_text(value)


def _sweep_table(report: SweepReport, parameters: list[str], metrics: list[str]) -> Table:
    table = Table(title=f"sweep: {len(report.rows)} runs on {report.executor}")
    for name in ["#", "status", *parameters, *metrics]:
        table.add_column(name, justify="left" if name in ("status",) else "right", overflow="fold")
    for row in report.rows:
        status = (
            "[green]ok[/green]" + (" (reused)" if row.reused else "") if row.status == "ok" else "[red]failed[/red]"
        )
        cells = [_cell(row.parameters[p]) for p in parameters]
        values = (
            [_cell(row.metrics.get(m)) for m in metrics]
            if row.status == "ok"
            else [row.error] + [""] * (len(metrics) - 1)
        )
        table.add_row(str(row.index), status, *cells, *values)
    return table


@app.command()
def sweep(
    file: Annotated[Path, typer.Argument(help="sweep file")],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="sweep directory (default runs/<sweep name>)")
    ] = None,
    workers: Annotated[
        int | None, typer.Option("--workers", "-w", min=1, help="worker processes (default: one per core)")
    ] = None,
    dask: Annotated[
        str | None,
        typer.Option("--dask", help="Dask scheduler address (tcp://host:8786), or 'local' for a LocalCluster"),
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="reuse runs whose mission and parameters are unchanged")
    ] = False,
    force: Annotated[bool, typer.Option("--force", help="redo an existing sweep directory from scratch")] = False,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="validate and list the points; run nothing")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar and no table")] = False,
) -> None:
    """Run every variant of a mission that a sweep file describes; write DIR/sweep.csv and DIR/runs/.

    The exit code is the number of failed runs (at most 100); 2 for an invalid sweep file.
    """
    try:
        loaded = load_sweep(file)
        parameters = list(loaded.spec.parameters)
        if dry_run and quiet:
            console.print(f"[green]ok[/green] {file}: {len(loaded.points)} runs")
            return
        if dry_run:
            table = Table(title=f"sweep {loaded.spec.name}: {len(loaded.points)} runs of {loaded.spec.mission}")
            for name in ["#", *parameters]:
                table.add_column(name, justify="right")
            for index, point in enumerate(loaded.points):
                table.add_row(str(index), *(_cell(point[p]) for p in parameters))
            console.print(table)
            return
        sweep_dir = output or Path("runs") / loaded.spec.name
        with make_executor(workers, dask) as executor:
            if quiet:
                report = run_sweep(loaded, sweep_dir, executor, resume=resume, force=force)
            else:
                with Progress(
                    TextColumn("[bold]runs"),
                    BarColumn(),
                    TextColumn("{task.completed}/{task.total}, {task.fields[failed]} failed"),
                    TimeElapsedColumn(),
                    console=console,
                    transient=True,
                ) as bar:
                    job = bar.add_task("sweep", total=len(loaded.points), failed=0)
                    failed = 0

                    def advance(row: object) -> None:
                        nonlocal failed
                        failed += getattr(row, "status", "") == "failed"
                        bar.update(job, advance=1, failed=failed)

                    report = run_sweep(loaded, sweep_dir, executor, resume=resume, force=force, on_row=advance)
    except UvmsMissionError as error:
        raise _fail(error) from None
    except KeyboardInterrupt:
        errors.print("interrupted: sweep.csv holds the finished runs; --resume continues", markup=False)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    if not quiet:
        console.print(_sweep_table(report, parameters, [m.name for m in loaded.metrics]))
        console.print(
            f"{len(report.rows) - report.failed} ok ({report.reused} reused), {report.failed} failed; "
            f"table in {report.table}"
        )
    if report.failed:
        raise typer.Exit(min(report.failed, MAX_FAILED_EXIT))


@app.command()
def plot(
    directory: Annotated[Path, typer.Argument(help="run directory (uvms run) or sweep directory (uvms sweep)")],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="where the figures go (default DIRECTORY/figures)")
    ] = None,
    fmt: Annotated[str, typer.Option("--format", "-f", help="png, svg or pdf")] = "png",
) -> None:
    """Draw the figures of a run (activations, pose, altitude, joints, tool, current) or of a sweep."""
    if fmt not in FORMATS:
        errors.print(f"--format: unknown format {fmt!r}; valid choices: {', '.join(FORMATS)}", markup=False)
        raise typer.Exit(EXIT_INPUT)
    try:
        if (directory / TABLE_FILE).is_file():
            figures = sweep_figures(directory)
        else:
            figures = run_figures(read_run_data(directory))
        paths = save_figures(figures, output or directory / "figures", fmt)
    except UvmsMissionError as error:
        raise _fail(error) from None
    for path in paths:
        console.print(f"wrote {path}", highlight=False)


def _write_page(run_dir: Path, output: Path | None, name: str, write: Callable[[RunData, Path], Path]) -> Path:
    try:
        return write(read_run_data(run_dir), output or run_dir / name)
    except UvmsMissionError as error:
        raise _fail(error) from None


@app.command()
def replay(
    run_dir: Annotated[Path, typer.Argument(help="run directory")],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="HTML file (default RUN_DIR/replay.html)")
    ] = None,
) -> None:
    """Write a self-contained 3D replay (HTML, works offline) of a run."""
    path = _write_page(run_dir, output, "replay.html", write_replay)
    console.print(f"wrote {path}: open it in a browser (drag to orbit, wheel to zoom)", highlight=False)


@app.command()
def report(
    run_dir: Annotated[Path, typer.Argument(help="run directory")],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="HTML file (default RUN_DIR/report.html)")
    ] = None,
) -> None:
    """Write one HTML page with the run's summary tables and every figure, for sharing."""
    path = _write_page(run_dir, output, "report.html", write_report)
    console.print(f"wrote {path}", highlight=False)


@app.command()
def schema(
    kind: Annotated[str, typer.Argument(help="mission or sweep")] = "mission",
) -> None:
    """Print the JSON Schema of mission files (or of sweep files)."""
    models: dict[str, type[BaseModel]] = {"mission": MissionSpec, "sweep": SweepSpec}
    if kind not in models:
        errors.print(f"unknown schema {kind!r}; valid choices: {', '.join(models)}", markup=False)
        raise typer.Exit(EXIT_INPUT)
    typer.echo(json.dumps(models[kind].model_json_schema(by_alias=True), indent=2))


def main() -> None:
    """Entry point of the ``uvms`` script."""
    app()
