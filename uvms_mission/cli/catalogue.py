"""``uvms tasks`` and ``uvms schema``: what a mission file may contain."""

from __future__ import annotations

import json
from typing import Annotated, Any

import typer
from rich.table import Table

from uvms_mission.cli.app import EXIT_INPUT, app, console, errors
from uvms_mission.mission.schema import mission_json_schema
from uvms_mission.mission.task_specs import catalogue_markdown, task_spec_model
from uvms_mission.study.schema import StudySpec
from uvms_mission.sweep import SweepSpec
from uvms_mission.tasks.registry import plugin_failures, registered


def report_plugin_failures() -> None:
    """One line on stderr per plug-in that failed to load; everything else keeps working."""
    for failure in plugin_failures():
        errors.print(failure, markup=False, highlight=False, soft_wrap=True)


def _default(info: Any) -> str:
    if info.is_required():
        return "required"
    return str(info.get_default(call_default_factory=True))


@app.command()
def tasks(
    markdown: Annotated[
        bool, typer.Option("--markdown", help="print the catalogue with the math of each type (docs/tasks.md)")
    ] = False,
) -> None:
    """List the task types (built in and from plug-ins) with their parameters and defaults."""
    if markdown:
        typer.echo(catalogue_markdown(include_plugins=True), nl=False)
        report_plugin_failures()
        return
    table = Table(title="task types")
    table.add_column("type")
    table.add_column("from")
    table.add_column("value [unit]")
    table.add_column("description")
    table.add_column("parameters (default)")
    for name, entry in registered().items():
        spec = task_spec_model(entry.cls)
        parameters = [
            f"{field}={_default(info)}"
            for field, info in spec.model_fields.items()
            if field not in ("type", "description")
        ]
        table.add_row(name, entry.source, entry.cls.unit, entry.cls.summary, ", ".join(parameters))
    console.print(table)
    report_plugin_failures()


@app.command()
def schema(
    kind: Annotated[str, typer.Argument(metavar="KIND", help="mission, sweep or study")] = "mission",
    builtin: Annotated[
        bool, typer.Option("--builtin", help="only the built-in task types (as in the committed schemas/)")
    ] = False,
) -> None:
    """Print the JSON Schema of mission files (task types of installed plug-ins included), sweep or study files."""
    if kind == "mission":
        typer.echo(json.dumps(mission_json_schema(include_plugins=not builtin), indent=2))
        report_plugin_failures()
    elif kind == "sweep":
        typer.echo(json.dumps(SweepSpec.model_json_schema(by_alias=True), indent=2))
    elif kind == "study":
        typer.echo(json.dumps(StudySpec.model_json_schema(by_alias=True), indent=2))
    else:
        errors.print(f"unknown schema {kind!r}; valid choices: mission, study, sweep", markup=False)
        raise typer.Exit(EXIT_INPUT)
