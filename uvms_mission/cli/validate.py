"""``uvms validate``: check mission and sweep files and report every problem with its place."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from uvms_mission.cli.app import EXIT_INPUT, MaxSteps, command_set
from uvms_mission.cli.output import Reporter, error_document
from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.formats.mission.limits import DEFAULT_MAX_STEPS

commands = command_set()


@commands.command()
def validate(
    files: Annotated[list[Path], typer.Argument(metavar="FILE", help="mission, sweep or study files to check")],
    json_: Annotated[
        bool, typer.Option("--json", help="print one JSON document (each file, ok or its problems), nothing else")
    ] = False,
    max_steps: MaxSteps = DEFAULT_MAX_STEPS,
) -> None:
    """Check mission, sweep and study files (every point too); one line per problem: FILE:LINE:COLUMN: field: msg."""
    # Imported here, not when `uvms` starts (see uvms_mission.cli.app).
    from uvms_mission import api
    from uvms_mission.formats.mission.loader import mission_from_data
    from uvms_mission.formats.yamlfile import read_yaml
    from uvms_mission.sweep.files import is_study_data, is_sweep_data

    out = Reporter(json_=json_)
    failed = 0
    documents = []
    for file in files:
        try:
            data, positions = read_yaml(file)  # read once: whether it is a sweep's, and the mission
            if is_sweep_data(data):
                from uvms_mission.sweep.loader import load_sweep, validate_sweep

                sweep = validate_sweep(load_sweep(file, max_steps=max_steps))
                detail = f": sweep of {len(sweep.points)} runs of {sweep.mission_path}"
            elif is_study_data(data):
                from uvms_mission.study import load_study

                study = load_study(file, max_steps=max_steps)
                detail = f": study of {study.spec.trials} trials of {study.mission_path}"
            else:
                api.compile(mission_from_data(data, positions, file, max_steps=max_steps))
                detail = ""
        except InputError as error:
            failed += 1
            out.problems(error)
            documents.append({"file": str(file), **error_document(error)})
        except UvmsMissionError as error:
            failed += 1
            out.error(f"{file}: {error}")
            documents.append(
                {"file": str(file), **error_document(InputError([Problem(str(file), 0, 0, "", str(error))]))}
            )
        else:
            documents.append({"file": str(file), "ok": True, "problems": []})
            out.ok(file, detail)
    out.document({"ok": failed == 0, "files": documents})
    if failed:
        raise typer.Exit(EXIT_INPUT)
