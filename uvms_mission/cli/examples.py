"""``uvms examples`` and ``uvms new``: the shipped example missions, and a new mission from one."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from uvms_mission.cli.app import EXIT_INPUT, command_set
from uvms_mission.cli.output import Reporter
from uvms_mission.errors import UnknownNameError, UvmsMissionError

# The library is imported inside the commands, when one runs (uvms_mission.cli.app).
commands = command_set()


@commands.command(name="examples")
def list_examples() -> None:
    """List the example missions and sweeps shipped with the package (uvms run NAME runs one)."""
    from uvms_mission.formats.examples import examples

    table = Table(title="shipped examples: uvms run NAME, uvms sweep NAME, uvms new FILE --from NAME")
    table.add_column("name")
    table.add_column("kind")
    table.add_column("description")
    for example in examples():
        table.add_row(example.name, example.kind, example.description)
    Reporter().show(table)


@commands.command()
def new(
    name: Annotated[
        Path, typer.Argument(metavar="NAME", help="writes NAME.yaml, a mission named NAME (with --task: a task type)")
    ],
    template: Annotated[
        str, typer.Option("--from", metavar="EXAMPLE", help="the shipped mission to start from (uvms examples)")
    ] = "ex3",
    task: Annotated[
        bool, typer.Option("--task", help="write uvms-NAME/, a plug-in package of a new task type NAME, instead")
    ] = False,
) -> None:
    """Write NAME.yaml, a commented mission copied from a shipped example; or, with --task, a plug-in package."""
    from uvms_mission.formats.examples import write_new_mission
    from uvms_mission.tasks.template import write_task_package

    out = Reporter()
    try:
        if task:
            folder = write_task_package(str(name))
            out.show(
                f"wrote {folder}/, the task type {name}: cd {folder} && pip install -e '.[test]' && python -m pytest -q"
            )
            return
        path = write_new_mission(name, template)
    except UnknownNameError as error:
        out.error(f"--from: {error}")
        raise typer.Exit(EXIT_INPUT) from None
    except UvmsMissionError as error:
        raise out.fail(error) from None
    out.show(f"wrote {path} from the example {template}: uvms validate {path}; uvms run {path}")


def resolve_or_note(argument: Path, missions: bool = True, out: Reporter | None = None) -> Path:
    """The file ``argument`` names; says on stderr (through ``out``) when it is a shipped example rather than a path."""
    from uvms_mission.formats.examples import resolve_input

    path, example = resolve_input(argument, missions)
    if example is not None:
        (out or Reporter()).error(
            f"{argument}: no such file here; using the shipped example {example.name} ({example.path})"
        )
    return path
