"""``uvms runs`` and ``uvms compare``: the runs kept so far, and how some of them differ."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table
from rich.text import Text

from uvms_mission.cli.app import EXIT_INPUT, cell, command_set, literal
from uvms_mission.cli.output import Reporter
from uvms_mission.errors import UvmsMissionError

if TYPE_CHECKING:
    from uvms_mission.runs.compare import ComparedValue
    from uvms_mission.runs.listing import RunEntry

# The library is imported inside the commands, when one runs (uvms_mission.cli.app).
commands = command_set()


def _final_text(entry: RunEntry) -> str:
    return "  ".join(f"{task}={cell(value)}" for task, value in entry.final.items())


def _overrides_text(overrides: list[str] | None) -> Text:
    """The ``--set`` overrides of a run, one per line; ``-`` for none, ``?`` when not recorded (an old run)."""
    if not isinstance(overrides, list):
        return literal("?")
    return Text("\n").join(literal(override) for override in overrides) if overrides else literal("-")


def _runs_table(entries: list[RunEntry], root: Path, shown: int) -> Table:
    from uvms_mission.runs.listing import FROM_PROVENANCE

    title = f"runs below {root}: {len(entries)}" + (f", newest {shown} shown" if shown < len(entries) else "")
    table = Table(title=title)
    for name in ("run", "mission", "overrides", "started (UTC)", "completed"):
        table.add_column(name)
    table.add_column("end [s]", justify="right")
    table.add_column("final task values")
    for entry in entries[:shown]:
        started = entry.started_at.strftime("%Y-%m-%d %H:%M:%S")
        document = entry.document(root)
        table.add_row(
            document["name"],
            entry.mission,
            _overrides_text(document["overrides"]),
            started if entry.time_source == FROM_PROVENANCE else f"{started} (file time)",
            {True: "yes", False: "no"}.get(document["completed"], "?"),
            cell(document["end_time"]),
            _final_text(entry),
        )
    return table


@commands.command()
def runs(
    directory: Annotated[
        Path, typer.Argument(metavar="DIR", help="where to look for run directories, at any depth")
    ] = Path("runs"),
    limit: Annotated[int | None, typer.Option("--limit", "-n", min=1, metavar="N", help="the newest N only")] = None,
    json_: Annotated[bool, typer.Option("--json", help="print one JSON document (the runs), nothing else")] = False,
) -> None:
    """List the runs found below DIR (default runs/), newest first: mission, overrides, time, outcome, final values."""
    from uvms_mission.runs.listing import find_runs

    out = Reporter(json_=json_)
    try:
        entries = find_runs(directory)
    except UvmsMissionError as error:
        raise out.fail(error) from None
    shown = len(entries) if limit is None else min(limit, len(entries))
    out.document({"ok": True, "directory": str(directory), "runs": [e.document(directory) for e in entries[:shown]]})
    out.show(_runs_table(entries, directory, shown) if entries else f"no run directories below {directory}")


def _value_text(value: ComparedValue, index: int) -> str:
    item = value.values[index]
    if value.name == "provenance.mission_hash" and isinstance(item, str):
        return item[:12]
    return "-" if item is None else cell(item)


def _compare_table(labels: list[str], values: list[ComparedValue], hidden: int, rtol: float, atol: float) -> Table:
    title = f"runs compared (numbers equal within --rtol {rtol:g}, --atol {atol:g})" + (
        f": {hidden} equal quantities hidden (--all shows them)" if hidden else ""
    )
    table = Table(title=title)
    table.add_column("quantity")
    for label in labels:
        table.add_column(label, justify="right")
    two = len(labels) == 2
    if two:
        table.add_column("difference", justify="right")
    for value in values:
        cells = [_value_text(value, index) for index in range(len(labels))]
        if two:
            difference = value.difference
            cells.append("" if difference is None or not value.differs else f"{difference:+.4g}")
        table.add_row(value.name, *cells, style=None if value.differs else "dim")
    return table


@commands.command()
def compare(
    run_dirs: Annotated[list[Path], typer.Argument(metavar="RUN_DIR", help="two or more run directories")],
    columns: Annotated[
        str | None,
        typer.Option(
            "--columns", "-c", metavar="NAME,NAME", help="results.csv columns to overlay in figures: z,x.alignment"
        ),
    ] = None,
    output: Annotated[Path, typer.Option("--output", "-o", metavar="DIR", help="where the overlay figures go")] = Path(
        "comparison"
    ),
    fmt: Annotated[str, typer.Option("--format", "-f", metavar="FORMAT", help="png, svg or pdf")] = "png",
    show_all: Annotated[bool, typer.Option("--all", help="also list the quantities equal in every run")] = False,
    rtol: Annotated[
        float | None,
        typer.Option("--rtol", min=0.0, metavar="R", help="numbers within R times the larger are equal (default 1e-9)"),
    ] = None,
    atol: Annotated[
        float | None,
        typer.Option(
            "--atol", min=0.0, metavar="A", help="numbers within A are equal: the floor near zero (default 1e-12)"
        ),
    ] = None,
    json_: Annotated[
        bool, typer.Option("--json", help="print one JSON document (every quantity, the figures), nothing else")
    ] = False,
) -> None:
    """Compare runs: their summaries and final values side by side, and overlay figures of chosen columns.

    Numbers count as equal when ``|a - b| <= max(R * max(|a|, |b|), A)`` (--rtol R, --atol A), so
    rounding noise is not listed as a difference.
    """
    from uvms_mission.runs.compare import DEFAULT_ATOL, DEFAULT_RTOL, compare_runs
    from uvms_mission.viz.overlay_figures import overlay_figures
    from uvms_mission.viz.run_figures import FORMATS, save_figures

    out = Reporter(json_=json_)
    if fmt not in FORMATS:
        out.error(f"--format: unknown format {fmt!r}; valid choices: {', '.join(FORMATS)}")
        raise typer.Exit(EXIT_INPUT)
    rtol = DEFAULT_RTOL if rtol is None else rtol
    atol = DEFAULT_ATOL if atol is None else atol
    names = [name.strip() for name in (columns or "").split(",") if name.strip()]
    labels = [str(path) for path in run_dirs]
    try:
        comparison = compare_runs(run_dirs, rtol=rtol, atol=atol)
        shown = comparison.values if show_all else comparison.differing()
        out.show(_compare_table(labels, shown, len(comparison.values) - len(shown), rtol, atol))
        # The legends name the overrides that set the runs apart; the table's columns name the folders given.
        paths = save_figures(overlay_figures(comparison.runs, names), output, fmt) if names else []
    except UvmsMissionError as error:
        raise out.fail(error) from None
    values = [{"name": v.name, "values": v.values, "differs": v.differs} for v in comparison.values]
    figures = [str(path) for path in paths]
    out.document({"ok": True, "runs": labels, "rtol": rtol, "atol": atol, "values": values, "figures": figures})
    for path in paths:
        out.show(f"wrote {path}")
