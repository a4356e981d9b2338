"""``uvms validate``: check mission files and report every problem with its place."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from uvms_mission import api
from uvms_mission.cli.app import EXIT_INPUT, app, console, errors, report_input_error
from uvms_mission.cli.output import error_document, print_json
from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.mission.loader import load_mission


@app.command()
def validate(
    files: Annotated[list[Path], typer.Argument(metavar="FILE", help="mission files to check")],
    json_: Annotated[
        bool, typer.Option("--json", help="print one JSON document (each file, ok or its problems), nothing else")
    ] = False,
) -> None:
    """Check mission files; print one line per problem (FILE:LINE:COLUMN: field: message)."""
    failed = 0
    documents = []
    for file in files:
        try:
            api.compile(load_mission(file))
        except InputError as error:
            failed += 1
            report_input_error(error)
            documents.append({"file": str(file), **error_document(error)})
        except UvmsMissionError as error:
            failed += 1
            errors.print(f"{file}: {error}", markup=False, highlight=False)
            documents.append(
                {"file": str(file), **error_document(InputError([Problem(str(file), 0, 0, "", str(error))]))}
            )
        else:
            documents.append({"file": str(file), "ok": True, "problems": []})
            if not json_:
                console.print(f"[green]ok[/green] {file}")
    if json_:
        print_json({"ok": failed == 0, "files": documents})
    if failed:
        raise typer.Exit(EXIT_INPUT)
