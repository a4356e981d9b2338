"""``uvms tasks`` and ``uvms schema``: what a mission file may contain."""

from __future__ import annotations

import json
from typing import Annotated

import typer

from uvms_mission.cli.app import EXIT_INPUT, command_set, literal
from uvms_mission.cli.output import Reporter

# The library and rich are imported inside the commands, when one runs (uvms_mission.cli.app).
commands = command_set()


def report_plugin_failures(out: Reporter) -> None:
    """One line on stderr per plug-in that failed to load; everything else keeps working."""
    from uvms_mission.tasks.registry import plugin_failures

    for failure in plugin_failures():
        out.error(failure)


def _list_types(out: Reporter) -> None:
    from rich.table import Table

    from uvms_mission.formats.mission.task_specs import parameter_rows, task_spec_model
    from uvms_mission.tasks.registry import registered

    table = Table(title="task types (uvms tasks NAME: one type's math and parameters)")
    table.add_column("type")
    table.add_column("from")
    table.add_column("value [unit]")
    table.add_column("description")
    table.add_column("parameters (default)")
    for name, entry in registered().items():
        parameters = [
            f"{field}={default.strip('`')}" for field, default, _ in parameter_rows(task_spec_model(entry.cls))
        ]
        table.add_row(name, entry.source, entry.cls.unit, entry.cls.summary, ", ".join(parameters))
    out.show(table)


def _show_type(out: Reporter, name: str, markdown: bool) -> None:
    """One type: where it comes from, its unit and kinds, its math, its parameters; exit 2 if unknown."""
    from uvms_mission.formats.mission.task_specs import (
        parameter_rows,
        task_spec_model,
        type_markdown,
        type_math,
        unknown_type_message,
    )
    from uvms_mission.tasks.registry import registered

    types = registered()
    if name not in types:
        out.error(f"uvms tasks: {unknown_type_message(name, list(types))}")
        raise typer.Exit(EXIT_INPUT)
    entry = types[name]
    model = task_spec_model(entry.cls)
    if markdown:
        out.write("\n".join(type_markdown(model)) + "\n")
        return
    from rich.table import Table

    declaration = entry.cls
    headline, body = type_math(declaration)
    measured = "a compiled kernel" if declaration.compiled is not None else "Python (the run's Python path)"
    out.show(literal(f"{name}: {headline}"), style="bold", soft_wrap=True)
    for label, value in (
        ("from", f"{entry.source} ({declaration.__module__}.{declaration.__qualname__})"),
        ("value", f"{declaration.summary} [{declaration.unit}]"),
        ("kinds", ", ".join(declaration.kinds)),
        ("measured by", measured),
    ):
        out.show(literal(f"{label}: {value}"), soft_wrap=True)
    if body:
        out.show()
        for line in body.splitlines():
            out.show(literal(line), soft_wrap=True)
    table = Table(title=f"parameters of {name}")
    table.add_column("parameter")
    table.add_column("default")
    table.add_column("description")
    for field, default, description in parameter_rows(model):
        table.add_row(literal(field), literal(default.strip("`")), literal(description))
    out.show()
    out.show(table)


@commands.command()
def tasks(
    name: Annotated[
        str | None, typer.Argument(metavar="NAME", help="one type: its origin, unit, math and parameters")
    ] = None,
    markdown: Annotated[
        bool, typer.Option("--markdown", help="print the catalogue with the math of each type (docs/tasks.md)")
    ] = False,
) -> None:
    """List the task types (built in and from plug-ins) with their parameters and defaults, or show one."""
    out = Reporter()
    if name is not None:
        _show_type(out, name, markdown)
    elif markdown:
        from uvms_mission.formats.mission.task_specs import catalogue_markdown

        out.write(catalogue_markdown(include_plugins=True))
    else:
        _list_types(out)
    report_plugin_failures(out)


@commands.command()
def schema(
    kind: Annotated[str, typer.Argument(metavar="KIND", help="mission, sweep or study")] = "mission",
    builtin: Annotated[
        bool, typer.Option("--builtin", help="only the built-in task types (as in the committed schemas/)")
    ] = False,
) -> None:
    """Print the JSON Schema of mission files (task types of installed plug-ins included), sweep or study files."""
    out = Reporter()
    if kind == "mission":
        from uvms_mission.formats.mission.schema import mission_json_schema

        out.write(json.dumps(mission_json_schema(include_plugins=not builtin), indent=2) + "\n")
        report_plugin_failures(out)
    elif kind == "sweep":
        from uvms_mission.sweep.schema import SweepSpec

        out.write(json.dumps(SweepSpec.model_json_schema(by_alias=True), indent=2) + "\n")
    elif kind == "study":
        from uvms_mission.study.schema import StudySpec

        out.write(json.dumps(StudySpec.model_json_schema(by_alias=True), indent=2) + "\n")
    else:
        out.error(f"unknown schema {kind!r}; valid choices: mission, study, sweep")
        raise typer.Exit(EXIT_INPUT)
