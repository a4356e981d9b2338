"""``uvms runs`` and ``uvms compare``: the runs kept so far, and how some of them differ."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from uvms_mission.cli.app import EXIT_INPUT, cell, command_set
from uvms_mission.cli.output import Reporter
from uvms_mission.errors import UvmsMissionError

if TYPE_CHECKING:
    from uvms_mission.compare import ComparedValue
    from uvms_mission.run_listing import RunEntry

# The library is imported inside the commands, when one runs (uvms_mission.cli.app).
commands = command_set()


def _final_text(entry: RunEntry) -> str:
    return "  ".join(f"{task}={cell(value)}" for task, value in entry.final.items())


def _runs_table(entries: list[RunEntry], root: Path, shown: int) -> Table:
    from uvms_mission.run_listing import FROM_PROVENANCE

    title = f"runs below {root}: {len(entries)}" + (f", newest {shown} shown" if shown < len(entries) else "")
    table = Table(title=title)
    for name, justify in (("run", "left"), ("mission", "left"), ("started (UTC)", "left"), ("completed", "left")):
        table.add_column(name, justify=justify)  # type: ignore[arg-type]
    table.add_column("end [s]", justify="right")
    table.add_column("final task values")
    for entry in entries[:shown]:
        started = entry.started_at.strftime("%Y-%m-%d %H:%M:%S")
        document = entry.document(root)
        table.add_row(
            document["name"],
            entry.mission,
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
    """List the runs found below DIR (default runs/), newest first: mission, time, outcome, final values."""
    from uvms_mission.run_listing import find_runs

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


def _compare_table(labels: list[str], values: list[ComparedValue], hidden: int) -> Table:
    title = "runs compared" + (f": {hidden} equal quantities hidden (--all shows them)" if hidden else "")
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
    json_: Annotated[
        bool, typer.Option("--json", help="print one JSON document (every quantity, the figures), nothing else")
    ] = False,
) -> None:
    """Compare runs: their summaries and final values side by side, and overlay figures of chosen columns."""
    from uvms_mission.compare import compare_runs
    from uvms_mission.viz.overlay_figures import overlay_figures
    from uvms_mission.viz.run_figures import FORMATS, save_figures

    out = Reporter(json_=json_)
    if fmt not in FORMATS:
        out.error(f"--format: unknown format {fmt!r}; valid choices: {', '.join(FORMATS)}")
        raise typer.Exit(EXIT_INPUT)
    names = [name.strip() for name in (columns or "").split(",") if name.strip()]
    labels = [str(path) for path in run_dirs]
    try:
        comparison = compare_runs(run_dirs)
        shown = comparison.values if show_all else comparison.differing()
        out.show(_compare_table(labels, shown, len(comparison.values) - len(shown)))
        paths = save_figures(overlay_figures(comparison.runs, names, labels), output, fmt) if names else []
    except UvmsMissionError as error:
        raise out.fail(error) from None
    values = [{"name": v.name, "values": v.values, "differs": v.differs} for v in comparison.values]
    out.document({"ok": True, "runs": labels, "values": values, "figures": [str(path) for path in paths]})
    for path in paths:
        out.show(f"wrote {path}")
