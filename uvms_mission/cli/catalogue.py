"""``uvms tasks`` and ``uvms schema``: what a mission file may contain."""

from __future__ import annotations

import json
from typing import Annotated

import typer
from pydantic import BaseModel
from rich.table import Table

from uvms_mission.cli.app import EXIT_INPUT, app, console, errors
from uvms_mission.mission.schema import TASK_SPECS, MissionSpec
from uvms_mission.sweep import SweepSpec
from uvms_mission.tasks.registry import TASK_TYPES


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
def schema(
    kind: Annotated[str, typer.Argument(metavar="KIND", help="mission or sweep")] = "mission",
) -> None:
    """Print the JSON Schema of mission files (or of sweep files)."""
    models: dict[str, type[BaseModel]] = {"mission": MissionSpec, "sweep": SweepSpec}
    if kind not in models:
        errors.print(f"unknown schema {kind!r}; valid choices: {', '.join(models)}", markup=False)
        raise typer.Exit(EXIT_INPUT)
    typer.echo(json.dumps(models[kind].model_json_schema(by_alias=True), indent=2))
