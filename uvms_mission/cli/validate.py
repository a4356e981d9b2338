"""``uvms validate``: check mission files and report every problem with its place."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from uvms_mission import api
from uvms_mission.cli.app import EXIT_INPUT, app, console, errors, report_input_error
from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.mission.loader import load_mission


@app.command()
def validate(files: Annotated[list[Path], typer.Argument(help="mission files to check")]) -> None:
    """Check mission files; print one line per problem (FILE:LINE:COLUMN: field: message)."""
    failed = 0
    for file in files:
        try:
            api.compile(load_mission(file))
        except InputError as error:
            failed += 1
            report_input_error(error)
        except UvmsMissionError as error:
            failed += 1
            errors.print(f"{file}: {error}", markup=False, highlight=False)
        else:
            console.print(f"[green]ok[/green] {file}")
    if failed:
        raise typer.Exit(EXIT_INPUT)
