"""``uvms sweep``: run the variants of a sweep file (or of ``--param`` options) on an executor, print the table."""

from __future__ import annotations

import itertools
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table
from rich.text import Text

from uvms_mission.cli.app import EXIT_FAILURE, EXIT_INTERRUPTED, MaxSteps, cell, command_set, fail, literal, print_ok
from uvms_mission.cli.consoles import console, errors
from uvms_mission.cli.examples import resolve_or_note
from uvms_mission.cli.foxglove import McapOption, mcap_files
from uvms_mission.cli.output import error_document, print_json
from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.mission.limits import DEFAULT_MAX_STEPS
from uvms_mission.sweep.intervals import DEFAULT_LEVEL

if TYPE_CHECKING:
    from uvms_mission.sweep import LoadedSweep, SweepReport, SweepRow

# The library is imported inside the command, when it runs (uvms_mission.cli.app).
commands = command_set()

DEFAULT_POINT_TIMEOUT_S = 3600.0
MAX_TABLE_ROWS = 200  # rows printed on the console; sweep.csv has them all

WorkersOption = Annotated[
    int | None, typer.Option("--workers", "-w", min=1, metavar="N", help="worker processes (default: one per core)")
]
"""``--workers`` of the commands that run on the sweep executors (``sweep``, ``tune``)."""
DaskOption = Annotated[
    str | None,
    typer.Option(
        "--dask", metavar="ADDRESS", help="Dask scheduler address (tcp://host:8786), or 'local' for a LocalCluster"
    ),
]
"""``--dask`` of the commands that run on the sweep executors."""


def _sweep_table(report: SweepReport, rows: list[SweepRow]) -> Table:
    parameters, metrics = report.parameters, report.metrics
    shown = f"the first {MAX_TABLE_ROWS} of " if len(rows) > MAX_TABLE_ROWS else ""
    table = Table(title=f"sweep: {shown}{report.runs} runs on {report.executor}")
    success = report.success is not None
    for name in ["#", "status", *parameters, *metrics, *(["success"] if success else [])]:
        table.add_column(name, justify="left" if name in ("status",) else "right", overflow="fold")
    for row in rows[:MAX_TABLE_ROWS]:
        status = (
            Text.assemble(("ok", "green"), " (reused)" if row.reused else "")
            if row.status == "ok"
            else Text("failed", style="red")
        )
        cells = [literal(cell(row.parameters[p])) for p in parameters]
        values = (
            [literal(cell(row.metrics.get(m))) for m in metrics]
            if row.status == "ok"
            else [literal(row.error)] + [Text("")] * (len(metrics) - 1)
        )
        verdict = [literal(cell(row.success))] if success else []
        table.add_row(str(row.index), status, *cells, *values, *verdict)
    return table


def success_line(document: dict[str, Any]) -> str:
    """The success rate and its intervals in one line (``sweep.json``'s ``success`` block)."""
    if not document["runs"]:
        return "success: no runs"
    level = f"{100 * document['level']:g} %"
    wilson, exact = document["wilson"], document["clopper_pearson"]
    return (
        f"success: {document['successes']} of {document['runs']} runs, rate {document['rate']:.4g}; "
        f"{level} intervals: Wilson [{wilson[0]:.4f}, {wilson[1]:.4f}], "
        f"Clopper-Pearson [{exact[0]:.4f}, {exact[1]:.4f}]"
    )


def _row_document(row: SweepRow, parameters: list[str], metrics: list[str], success: bool) -> dict[str, Any]:
    """A row with the columns of sweep.csv, values typed (numbers, booleans, lists, null)."""
    return {
        "index": row.index,
        "status": row.status,
        **{name: row.parameters[name] for name in parameters},
        **{name: row.metrics.get(name) for name in metrics},
        **({"success": row.success} if success else {}),
        "error": row.error,
        "run_dir": row.run_dir,
        "reused": row.reused,
    }


@contextmanager
def interrupt_acknowledged() -> Iterator[None]:
    """Ctrl-C says at once that the sweep is stopping; a second one is ignored while it stops."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    interrupted = threading.Event()

    def acknowledge(number: int, frame: FrameType | None) -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        errors.print("interrupted: stopping the workers...", markup=False, highlight=False, soft_wrap=True)
        interrupted.set()
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, acknowledge)
    try:
        yield
        # Raised inside a C callback (numba compiling), the interrupt is printed and swallowed there.
        if interrupted.is_set():
            raise KeyboardInterrupt
    finally:
        signal.signal(signal.SIGINT, previous)


def _dry_run_table(loaded: LoadedSweep) -> Table:
    parameters = list(loaded.spec.parameters)
    count = len(loaded.points)
    shown = f" (the first {MAX_TABLE_ROWS})" if count > MAX_TABLE_ROWS else ""
    table = Table(title=f"sweep {loaded.spec.name}: {count} runs of {loaded.spec.mission}{shown}")
    for name in ["#", *parameters]:
        table.add_column(name, justify="right")
    for index, point in enumerate(itertools.islice(loaded.points, MAX_TABLE_ROWS)):
        table.add_row(str(index), *(literal(cell(point[p])) for p in parameters))
    return table


def input_file(file: Path, params: list[str]) -> Path:
    """The file named: here, else a shipped sweep (or study), else (with ``--param``) a shipped mission too."""
    if not params:
        return resolve_or_note(file, missions=False)
    try:
        return resolve_or_note(file, missions=True)
    except InputError:
        return resolve_or_note(file, missions=False)


def _load(
    file: Path,
    params: list[str],
    set_: list[str],
    max_steps: int,
    success: str | None,
    fields: dict[str, Any],
) -> LoadedSweep:
    """A sweep file with its command-line additions, or a multirun of a mission file.

    ``fields`` are the options only a sweep of a mission file takes (mode, name, n, seed).
    """
    from uvms_mission.sweep import is_sweep_file, load_sweep, multirun

    file = input_file(file, params)
    if is_sweep_file(file):
        given = [f"--{key}" for key, value in fields.items() if value is not None]
        if given:
            message = f"is for a sweep of a mission file; {file} is a sweep file, which sets it"
            raise InputError([Problem(option, 0, 0, "", message) for option in given])
        return load_sweep(file, set_, params, max_steps, success)
    if not params:
        message = f"{file} is a mission file: vary it with --param path=v1,v2,... (or run it once with uvms run)"
        raise InputError([Problem("--param", 0, 0, "", message)])
    mode = fields["mode"] or "grid"
    return multirun(file, params, mode, fields["name"], set_, max_steps, fields["n"], fields["seed"], success)


@commands.command()
def sweep(
    file: Annotated[
        Path,
        typer.Argument(
            metavar="SWEEP",
            help="sweep file or shipped sweep (uvms examples); or a mission file (or shipped mission) with --param",
        ),
    ],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", metavar="DIR", help="sweep directory (default runs/<sweep name>)")
    ] = None,
    workers: WorkersOption = None,
    dask: DaskOption = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="reuse runs whose mission and parameters are unchanged")
    ] = False,
    force: Annotated[
        bool, typer.Option("--force", help="redo an existing sweep from scratch (replaces only the sweep's own runs)")
    ] = False,
    point_timeout: Annotated[
        float,
        typer.Option(
            "--point-timeout",
            min=0,
            help="time limit of one point [s]; a point over it fails, the sweep goes on; 0: none",
        ),
    ] = DEFAULT_POINT_TIMEOUT_S,
    dry_run: Annotated[
        bool,
        typer.Option("--dry-run", help="validate the sweep and every point's mission, list the points; run nothing"),
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar and no table")] = False,
    json_: Annotated[
        bool, typer.Option("--json", help="print one JSON document (the rows and where the table is), nothing else")
    ] = False,
    param: Annotated[
        list[str] | None,
        typer.Option(
            "--param",
            metavar="PATH=V1,V2,...",
            help="vary a parameter: dotted.path=v1,v2,... (repeatable; YAML values)",
        ),
    ] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option(
            "--set", metavar="PATH=VALUE", help="fixed override for every run: dotted.path=value (repeatable)"
        ),
    ] = None,
    mode: Annotated[
        str | None,
        typer.Option(
            "--mode",
            metavar="grid|zip|random",
            help="with --param on a mission file: grid (default), zip, or random (--n draws)",
        ),
    ] = None,
    name: Annotated[
        str | None, typer.Option("--name", metavar="NAME", help="with --param on a mission file: the sweep's name")
    ] = None,
    n: Annotated[
        int | None, typer.Option("--n", min=1, metavar="N", help="with --mode random: the number of runs")
    ] = None,
    seed: Annotated[
        int | None, typer.Option("--seed", min=0, metavar="S", help="with --mode random: the seed of the draws")
    ] = None,
    success: Annotated[
        str | None,
        typer.Option(
            "--success",
            metavar="CONDITION",
            help="a run succeeds when this holds ('completed and final.alignment < 0.05'); reports the rate",
        ),
    ] = None,
    level: Annotated[
        float,
        typer.Option("--level", min=0, max=1, metavar="LEVEL", help="confidence level of the success rate's intervals"),
    ] = DEFAULT_LEVEL,
    until_halfwidth: Annotated[
        float | None,
        typer.Option(
            "--until-halfwidth",
            min=0,
            metavar="W",
            help="stop once the Wilson interval of the first runs (in order) is within +-W",
        ),
    ] = None,
    max_steps: MaxSteps = DEFAULT_MAX_STEPS,
    mcap: McapOption = False,
) -> None:
    """Run every variant of a mission that a sweep file (or --param) describes; write DIR/sweep.csv and DIR/runs/.

    Exit codes: 0 every point ok, 1 some points failed (the count is printed) or the output folder
    was refused, 2 invalid input (sweep file, mission, overrides), 130 interrupted (sweep.csv then
    holds the finished points; --resume continues).
    """
    from uvms_mission.run_folders import default_folder
    from uvms_mission.simulate import prepare_kernels
    from uvms_mission.sweep import make_executor, run_sweep, validate_sweep
    from uvms_mission.sweep.runner import TABLE_FILE, table_columns

    quiet = quiet or json_
    sweep_dir: Path | None = None
    finished = 0
    try:
        more_files = mcap_files(mcap)  # the extra checked before anything runs
        fields = {"mode": mode, "name": name, "n": n, "seed": seed}
        loaded = _load(file, param or [], set_ or [], max_steps, success, fields)
        parameters = list(loaded.spec.parameters)
        if dry_run:
            validate_sweep(loaded)
        if dry_run and json_:
            points = [{"index": index, **point} for index, point in enumerate(loaded.points)]  # the whole list
            print_json({"ok": True, "sweep": loaded.spec.name, "mission": str(loaded.mission_path), "points": points})
            return
        if dry_run and quiet:
            print_ok(file, f": {len(loaded.points)} runs")
            return
        if dry_run:
            console.print(_dry_run_table(loaded))
            return
        sweep_dir = output if output is not None else default_folder(loaded.spec.name)

        def count(row: SweepRow) -> None:
            nonlocal finished
            finished += 1

        # Said before the workers start, since they would compile in silence.
        prepare_kernels(lambda message: errors.print(f"note: {message}", markup=False, highlight=False, soft_wrap=True))
        with interrupt_acknowledged(), make_executor(workers, dask, point_timeout or None) as executor:
            if quiet:
                report = run_sweep(
                    loaded, sweep_dir, executor, resume, force, count, level, until_halfwidth, more_files=more_files
                )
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

                    def advance(row: SweepRow) -> None:
                        nonlocal failed
                        count(row)
                        failed += row.status == "failed"
                        bar.update(job, advance=1, failed=failed)

                    report = run_sweep(
                        loaded, sweep_dir, executor, resume, force, advance, level, until_halfwidth, more_files
                    )
    except UvmsMissionError as error:
        if json_:
            print_json(error_document(error))
        raise fail(error) from None
    except KeyboardInterrupt:
        if json_:
            table_path = None if sweep_dir is None else str(sweep_dir / TABLE_FILE)
            print_json({"ok": False, "interrupted": True, "table": table_path, "finished": finished})
        if sweep_dir is None:
            errors.print("interrupted: nothing was run", markup=False, highlight=False, soft_wrap=True)
            raise typer.Exit(EXIT_INTERRUPTED) from None
        errors.print(
            f"interrupted: {sweep_dir / TABLE_FILE} holds the {finished} finished points"
            f"{' (header only)' if finished == 0 else ''}; run it again with --resume to continue",
            markup=False,
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(EXIT_INTERRUPTED) from None
    parameters, metric_names = report.parameters, report.metrics
    rows = report.rows
    success_document = report.success.document() if report.success is not None else None
    if json_:
        print_json(
            {
                "ok": report.failed == 0,
                "sweep": loaded.spec.name,
                "directory": str(sweep_dir),
                "table": str(report.table),
                "executor": report.executor,
                "failed": report.failed,
                "reused": report.reused,
                **({"success": success_document} if success_document is not None else {}),
                **({"stopped_at": report.stopped_at} if until_halfwidth is not None else {}),
                "columns": table_columns(loaded),
                "rows": [_row_document(row, parameters, metric_names, success_document is not None) for row in rows],
            }
        )
    if not quiet:
        console.print(_sweep_table(report, rows))
        console.print(
            f"{report.runs - report.failed} ok ({report.reused} reused), {report.failed} failed; "
            f"table in {report.table}"
        )
        if report.stopped_at is not None:
            within = f"the Wilson interval is within +-{until_halfwidth:g}"
            console.print(f"stopped after {report.stopped_at} runs: {within}")
        if success_document is not None:
            console.print(success_line(success_document), soft_wrap=True)
    if report.failed:
        errors.print(f"{report.failed} of {report.runs} points failed", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(EXIT_FAILURE)
