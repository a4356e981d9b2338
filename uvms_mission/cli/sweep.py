"""``uvms sweep``: run the variants of a sweep file (or of ``--param`` options) on an executor, print the table."""

from __future__ import annotations

import itertools
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table
from rich.text import Text

from uvms_mission.base.interrupts import sigint_handled
from uvms_mission.cli.app import EXIT_FAILURE, MaxSteps, cell, command_set, literal
from uvms_mission.cli.examples import resolve_or_note
from uvms_mission.cli.foxglove import McapOption, mcap_files
from uvms_mission.cli.options import (
    DEFAULT_POINT_TIMEOUT_S,
    DaskOption,
    ExecutorOptions,
    QuietOption,
    RunsOptions,
    WorkersOption,
)
from uvms_mission.cli.output import Mode, Reporter
from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.formats.mission.limits import DEFAULT_MAX_STEPS
from uvms_mission.sweep.intervals import DEFAULT_LEVEL

if TYPE_CHECKING:
    from uvms_mission.runs.results import MoreFiles
    from uvms_mission.sweep import LoadedSweep, SweepReport, SweepRow

# The library is imported inside the command, when it runs (uvms_mission.cli.app).
commands = command_set()

MAX_TABLE_ROWS = 200  # rows printed on the console; sweep.csv has them all

SweepArgument = Annotated[
    Path,
    typer.Argument(
        metavar="SWEEP",
        help="sweep file or shipped sweep (uvms examples); or a mission file (or shipped mission) with --param",
    ),
]
OutputOption = Annotated[
    Path | None, typer.Option("--output", "-o", metavar="DIR", help="sweep directory (default runs/<sweep name>)")
]
ResumeOption = Annotated[bool, typer.Option("--resume", help="reuse runs whose mission and parameters are unchanged")]
ForceOption = Annotated[
    bool, typer.Option("--force", help="redo an existing sweep from scratch (replaces only the sweep's own runs)")
]
PointTimeoutOption = Annotated[
    float,
    typer.Option(
        "--point-timeout",
        min=0,
        help=r"time limit of one point \[s]; a point over it fails, the sweep goes on; 0: none",
    ),
]
DryRunOption = Annotated[
    bool, typer.Option("--dry-run", help="validate the sweep and every point's mission, list the points; run nothing")
]
JsonOption = Annotated[
    bool, typer.Option("--json", help="print one JSON document (the rows and where the table is), nothing else")
]
ParamOption = Annotated[
    list[str] | None,
    typer.Option(
        "--param", metavar="PATH=V1,V2,...", help="vary a parameter: dotted.path=v1,v2,... (repeatable; YAML values)"
    ),
]
SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", metavar="PATH=VALUE", help="fixed override for every run: dotted.path=value (repeatable)"),
]
ModeOption = Annotated[
    str | None,
    typer.Option(
        "--mode",
        metavar="grid|zip|random",
        help="with --param on a mission file: grid (default), zip, or random (--n draws)",
    ),
]
NameOption = Annotated[
    str | None, typer.Option("--name", metavar="NAME", help="with --param on a mission file: the sweep's name")
]
DrawsOption = Annotated[
    int | None, typer.Option("--n", min=1, metavar="N", help="with --mode random: the number of runs")
]
SeedOption = Annotated[
    int | None, typer.Option("--seed", min=0, metavar="S", help="with --mode random: the seed of the draws")
]
SuccessOption = Annotated[
    str | None,
    typer.Option(
        "--success",
        metavar="CONDITION",
        help="a run succeeds when this holds ('completed and final.alignment < 0.05'); reports the rate",
    ),
]
LevelOption = Annotated[
    float,
    typer.Option("--level", min=0, max=1, metavar="LEVEL", help="confidence level of the success rate's intervals"),
]
UntilHalfwidthOption = Annotated[
    float | None,
    typer.Option(
        "--until-halfwidth",
        min=0,
        metavar="W",
        help="stop once the Wilson interval of the first runs (in order) is within +-W",
    ),
]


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
def interrupt_acknowledged(out: Reporter) -> Iterator[None]:
    """Ctrl-C says at once that the sweep is stopping; a second one is ignored while it stops."""
    interrupted = threading.Event()

    def acknowledge(number: int, frame: FrameType | None) -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        out.error("interrupted: stopping the workers...")
        interrupted.set()
        raise KeyboardInterrupt

    with sigint_handled(acknowledge):
        yield
        # Raised inside a C callback (numba compiling), the interrupt is printed and swallowed there.
        if interrupted.is_set():
            raise KeyboardInterrupt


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


def input_file(file: Path, params: list[str], out: Reporter) -> Path:
    """The file named: here, else a shipped sweep (or study), else (with ``--param``) a shipped mission too."""
    if not params:
        return resolve_or_note(file, missions=False, out=out)
    try:
        return resolve_or_note(file, missions=True, out=out)
    except InputError:
        return resolve_or_note(file, missions=False, out=out)


def _load(
    file: Path,
    params: list[str],
    set_: list[str],
    max_steps: int,
    success: str | None,
    fields: dict[str, Any],
    out: Reporter,
) -> LoadedSweep:
    """A sweep file with its command-line additions, or a multirun of a mission file.

    ``fields`` are the options only a sweep of a mission file takes (mode, name, n, seed).
    """
    from uvms_mission.sweep import is_sweep_file, load_sweep, multirun

    file = input_file(file, params, out)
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


@dataclass
class _Progress:
    """Where a sweep writes and how far it got, for the message when it is interrupted."""

    sweep_dir: Path | None = None
    finished: int = 0
    failed: int = 0


@commands.command()
def sweep(
    file: SweepArgument,
    output: OutputOption = None,
    workers: WorkersOption = None,
    dask: DaskOption = None,
    resume: ResumeOption = False,
    force: ForceOption = False,
    point_timeout: PointTimeoutOption = DEFAULT_POINT_TIMEOUT_S,
    dry_run: DryRunOption = False,
    quiet: QuietOption = False,
    json_: JsonOption = False,
    param: ParamOption = None,
    set_: SetOption = None,
    mode: ModeOption = None,
    name: NameOption = None,
    n: DrawsOption = None,
    seed: SeedOption = None,
    success: SuccessOption = None,
    level: LevelOption = DEFAULT_LEVEL,
    until_halfwidth: UntilHalfwidthOption = None,
    max_steps: MaxSteps = DEFAULT_MAX_STEPS,
    mcap: McapOption = False,
) -> None:
    """Run every variant of a mission that a sweep file (or --param) describes; write DIR/sweep.csv and DIR/runs/.

    Exit codes: 0 every point ok, 1 some points failed (the count is printed) or the output folder
    was refused, 2 invalid input (sweep file, mission, overrides), 130 interrupted (sweep.csv then
    holds the finished points; --resume continues).
    """
    out = Reporter(quiet, json_)
    progress = _Progress()
    try:
        more_files = mcap_files(mcap)  # the extra checked before anything runs
        fields = {"mode": mode, "name": name, "n": n, "seed": seed}
        loaded = _load(file, param or [], set_ or [], max_steps, success, fields, out)
        if dry_run:
            _dry_run(out, file, loaded)
            return
        runs = RunsOptions(output, ExecutorOptions(workers, dask, point_timeout), resume, force)
        report = _run(out, loaded, runs, progress, level, until_halfwidth, more_files)
    except UvmsMissionError as error:
        raise out.fail(error) from None
    except KeyboardInterrupt:
        raise _interrupted(out, progress) from None
    _report(out, loaded, report, until_halfwidth)


def _dry_run(out: Reporter, file: Path, loaded: LoadedSweep) -> None:
    """``--dry-run``: every point's mission validated, the points listed (JSON: all of them)."""
    from uvms_mission.sweep import validate_sweep

    validate_sweep(loaded)
    points = [{"index": index, **point} for index, point in enumerate(loaded.points)]
    out.document({"ok": True, "sweep": loaded.spec.name, "mission": str(loaded.mission_path), "points": points})
    if out.mode is Mode.QUIET:
        out.ok(file, f": {len(loaded.points)} runs")
    out.show(_dry_run_table(loaded))


def _run(
    out: Reporter,
    loaded: LoadedSweep,
    runs: RunsOptions,
    progress: _Progress,
    level: float,
    until_halfwidth: float | None,
    more_files: MoreFiles | None,
) -> SweepReport:
    """Run the sweep on its executor under a progress bar; ``progress`` follows it."""
    from uvms_mission.simulation.simulate import prepare_kernels
    from uvms_mission.sweep import run_sweep

    sweep_dir = runs.folder(loaded.spec.name)
    progress.sweep_dir = sweep_dir
    prepare_kernels(out.note)  # said before the workers start, since they would compile in silence
    counter = "{task.completed}/{task.total}, {task.fields[failed]} failed"
    with (
        interrupt_acknowledged(out),
        runs.executor.executor() as executor,
        out.progress("runs", counter, len(loaded.points), failed=0) as bar,
    ):

        def advance(row: SweepRow) -> None:
            progress.finished += 1
            progress.failed += row.status == "failed"
            bar.update(advance=1, failed=progress.failed)

        return run_sweep(
            loaded,
            sweep_dir,
            executor,
            runs.resume,
            runs.force,
            advance,
            level,
            until_halfwidth,
            more_files=more_files,
        )


def _interrupted(out: Reporter, progress: _Progress) -> typer.Exit:
    """What an interrupted sweep says: what ``sweep.csv`` holds and how to go on."""
    from uvms_mission.sweep.runner import TABLE_FILE

    table = None if progress.sweep_dir is None else progress.sweep_dir / TABLE_FILE
    finished = progress.finished
    out.document(
        {"ok": False, "interrupted": True, "table": None if table is None else str(table), "finished": finished}
    )
    if table is None:
        return out.interrupted("nothing was run")
    header_only = " (header only)" if finished == 0 else ""
    return out.interrupted(
        f"{table} holds the {finished} finished points{header_only}; run it again with --resume to continue"
    )


def _report(out: Reporter, loaded: LoadedSweep, report: SweepReport, until_halfwidth: float | None) -> None:
    """The sweep's JSON document, or its table and closing lines; exit 1 when some points failed."""
    rows = report.rows
    success = report.success.document() if report.success is not None else None
    out.document(_sweep_document(loaded, report, rows, success, until_halfwidth))
    out.show(_sweep_table(report, rows))
    out.show(
        f"{report.runs - report.failed} ok ({report.reused} reused), {report.failed} failed; table in {report.table}"
    )
    if report.stopped_at is not None:
        out.show(f"stopped after {report.stopped_at} runs: the Wilson interval is within +-{until_halfwidth:g}")
    if success is not None:
        out.show(success_line(success), soft_wrap=True)
    if report.failed:
        out.error(f"{report.failed} of {report.runs} points failed")
        raise typer.Exit(EXIT_FAILURE)


def _sweep_document(
    loaded: LoadedSweep,
    report: SweepReport,
    rows: list[SweepRow],
    success: dict[str, Any] | None,
    until_halfwidth: float | None,
) -> dict[str, Any]:
    """What ``--json`` prints for a finished sweep: where its table is, its counts and every row."""
    from uvms_mission.sweep.runner import table_columns

    return {
        "ok": report.failed == 0,
        "sweep": loaded.spec.name,
        "directory": str(report.table.parent),
        "table": str(report.table),
        "executor": report.executor,
        "failed": report.failed,
        "reused": report.reused,
        **({"success": success} if success is not None else {}),
        **({"stopped_at": report.stopped_at} if until_halfwidth is not None else {}),
        "columns": table_columns(loaded),
        "rows": [_row_document(row, report.parameters, report.metrics, success is not None) for row in rows],
    }
