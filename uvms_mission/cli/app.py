"""The ``uvms`` application object and its exit codes (commands report through :mod:`uvms_mission.cli.output`).

A command's module is imported when the command is called (or listed by ``uvms --help``), not
when ``uvms`` starts: ``uvms validate`` pays for validating, not for the sweep executors, the
figures or the viewer. The modules import the library inside their commands for the same reason.
"""

from __future__ import annotations

import importlib
import os
import warnings
from typing import TYPE_CHECKING, Annotated, Any

import typer
import typer.main

from uvms_mission.cli.help import ReadableCommand, ReadableGroup
from uvms_mission.version import __version__

if TYPE_CHECKING:
    from rich.text import Text

# Every command -> the module of uvms_mission.cli that defines it (in its `commands`), in the
# order of `uvms --help`: start (examples, new), the workflow (check, run, vary, look back, look),
# then the reference.
COMMAND_MODULES = {
    "examples": "examples",
    "new": "examples",
    "validate": "validate",
    "run": "run",
    "sweep": "sweep",
    "tune": "tune",
    "runs": "runs",
    "compare": "runs",
    "plot": "figures",
    "replay": "figures",
    "report": "figures",
    "export": "export",
    "tasks": "catalogue",
    "schema": "catalogue",
}
COMMAND_ORDER = tuple(COMMAND_MODULES)


class _Commands(ReadableGroup):
    """The ``uvms`` group: lists :data:`COMMAND_MODULES` in order and loads a command's module on first use."""

    def list_commands(self, ctx: Any) -> list[str]:
        """The command names, in the order of :data:`COMMAND_ORDER` (then any added in code)."""
        return [*COMMAND_ORDER, *(name for name in self.commands if name not in COMMAND_MODULES)]

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        """The command ``cmd_name``, its module imported the first time (``None``: no such command)."""
        if cmd_name not in self.commands and cmd_name in COMMAND_MODULES:
            self.commands.update(module_commands(COMMAND_MODULES[cmd_name]))
        return self.commands.get(cmd_name)


def module_commands(module: str) -> dict[str, Any]:
    """The click commands that ``uvms_mission.cli.<module>`` declares in its ``commands``, by name."""
    declared = importlib.import_module(f"uvms_mission.cli.{module}").commands
    return dict(typer.main.get_group(declared).commands)


class _App(typer.Typer):
    """A typer app whose commands show readable help (:mod:`uvms_mission.cli.help`)."""

    def command(  # type: ignore[override]
        self, name: str | None = None, *, cls: type[typer.core.TyperCommand] | None = None, **kwargs: Any
    ) -> Any:
        """Register a command; its class is (or is made) a :class:`ReadableCommand`."""
        if cls is None:
            cls = ReadableCommand
        elif not issubclass(cls, ReadableCommand):
            cls = type(cls.__name__, (ReadableCommand, cls), {"__doc__": cls.__doc__})
        return super().command(name, cls=cls, **kwargs)


def command_set() -> typer.Typer:
    """The ``commands`` of one module of the CLI: register them with ``@commands.command()``."""
    return _App()


app = _App(
    cls=_Commands,
    no_args_is_help=True,
    help="Run UVMS missions under iCAT task-priority control.",
)

EXIT_INPUT = 2
EXIT_FAILURE = 1
EXIT_INTERRUPTED = 130

MaxSteps = Annotated[
    int, typer.Option("--max-steps", min=1, metavar="N", help="the most steps (duration / dt) a mission may need")
]
"""The ``--max-steps`` option of ``validate``, ``run`` and ``sweep`` (default :data:`DEFAULT_MAX_STEPS`)."""


def printable(text: str) -> str:
    """``text`` with every character a terminal would not show as itself escaped, as Python escapes it.

    A message stays one line, and a lone surrogate or a control sequence in a user's value
    neither breaks the output encoding nor reaches the terminal.
    """
    if text.isprintable():
        return text
    return "".join(char if char.isprintable() else char.encode("unicode_escape").decode("ascii") for char in text)


def literal(value: object) -> Text:
    """A value for a table cell or a message, shown as it is (no markup)."""
    from rich.text import Text

    return Text(printable(str(value)))


def cell(value: object) -> str:
    """A parameter or metric for the terminal (sweep.csv keeps every digit)."""
    if isinstance(value, float):
        return f"{value:.4g}"
    from uvms_mission.sweep.metrics import metric_text  # imported by the commands that show metrics

    return metric_text(value)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"uvms-mission {__version__}")
        raise typer.Exit()


@app.callback()
def uvms(
    version: Annotated[
        bool,
        typer.Option("--version", "-V", callback=_print_version, is_eager=True, help="Print the version and exit."),
    ] = False,
) -> None:
    """The options of ``uvms`` itself (the app's help text is given to :data:`app`)."""


def quiet_numeric_warnings() -> None:
    """Keep numpy's RuntimeWarnings (overflow, invalid value) off the terminal, in workers too.

    Numeric trouble is reported where it matters: invalid input at validation, a non-finite state
    as a SimulationError naming the time; the warnings on the way there would only be noise.
    """
    warnings.simplefilter("ignore", RuntimeWarning)
    # Sweep workers are spawned: they read their filters from the environment.
    os.environ["PYTHONWARNINGS"] = ",".join(filter(None, (os.environ.get("PYTHONWARNINGS"), "ignore::RuntimeWarning")))


def main() -> None:
    """Entry point of the ``uvms`` script."""
    quiet_numeric_warnings()
    app()
