"""``uvms export``: a run folder in another tool's format (MCAP, for Foxglove)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from uvms_mission.cli.app import command_set
from uvms_mission.cli.output import Reporter
from uvms_mission.errors import InputError, Problem, UvmsMissionError

# The library is imported inside the command, when it runs (uvms_mission.cli.app).
commands = command_set()

FORMATS = ("mcap",)


@commands.command()
def export(
    run_dir: Annotated[
        Path, typer.Argument(metavar="RUN_DIR", help="run directory, or runs/<mission> (its latest run)")
    ],
    fmt: Annotated[
        str, typer.Option("--format", "-f", metavar="FORMAT", help="mcap (Foxglove, ros2 bag, PlotJuggler)")
    ] = "mcap",
    output: Annotated[
        Path | None, typer.Option("--output", "-o", metavar="FILE", help="the file (default RUN_DIR/run.mcap)")
    ] = None,
) -> None:
    r"""Write a run as one MCAP file: frames, site scene, task values, activations, commands, phases, metadata.

    Needs the foxglove extra (pip install 'uvms-mission\[foxglove]'). Exit codes: 0 written, 1 the
    extra missing or the file not writable, 2 not a run directory or an unknown format.
    """
    out = Reporter()
    try:
        if fmt not in FORMATS:
            raise InputError(
                [Problem("--format", 0, 0, "", f"unknown format {fmt!r}; valid choices: {', '.join(FORMATS)}")]
            )
        from uvms_mission.export.mcap_file import export_run  # on demand: the CLI's start-up stays light

        path = export_run(run_dir, output)
    except UvmsMissionError as error:
        raise out.fail(error) from None
    out.show(f"wrote {path}: open it in Foxglove (topics and frames: docs/foxglove.md)")
