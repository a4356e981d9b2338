"""The ``uvms`` application object, its consoles, exit codes and the reporting of errors."""

from __future__ import annotations

import os
import warnings
from typing import Annotated, Any

import typer
from rich.text import Text

from uvms_mission.cli.help import ReadableCommand, ReadableGroup
from uvms_mission.cli.output import PipeConsole
from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.sweep.metrics import metric_text
from uvms_mission.version import __version__

# The order of `uvms --help`: start (examples, new), the workflow (check, run, vary, look back,
# look), then the reference.
COMMAND_ORDER = (
    "examples",
    "new",
    "validate",
    "run",
    "sweep",
    "tune",
    "runs",
    "compare",
    "plot",
    "replay",
    "report",
    "tasks",
    "schema",
)


class _Commands(ReadableGroup):
    """Lists the commands in :data:`COMMAND_ORDER` (then any other), not in import order."""

    def list_commands(self, ctx: Any) -> list[str]:
        names = list(self.commands)
        return sorted(names, key=lambda name: COMMAND_ORDER.index(name) if name in COMMAND_ORDER else len(names))


class _App(typer.Typer):
    """The typer app whose commands show readable help (:mod:`uvms_mission.cli.help`)."""

    def command(  # type: ignore[override]
        self, name: str | None = None, *, cls: type[typer.core.TyperCommand] | None = None, **kwargs: Any
    ) -> Any:
        """Register a command; its class is (or is made) a :class:`ReadableCommand`."""
        if cls is None:
            cls = ReadableCommand
        elif not issubclass(cls, ReadableCommand):
            cls = type(cls.__name__, (ReadableCommand, cls), {"__doc__": cls.__doc__})
        return super().command(name, cls=cls, **kwargs)


app = _App(
    cls=_Commands,
    no_args_is_help=True,
    help="Run UVMS missions under iCAT task-priority control.",
)
# Messages and tables carry users' text (file names, ids, values): nothing in them is markup or an
# emoji code (`:x:`), so both consoles print strings as they are; our own styling goes through Text.
console = PipeConsole(emoji=False, highlight=False, markup=False)
errors = PipeConsole(stderr=True, emoji=False, highlight=False, markup=False)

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
    return Text(printable(str(value)))


def print_error(message: str) -> None:
    """One error line on stderr, printed literally and never wrapped."""
    errors.print(printable(message), soft_wrap=True)


def print_ok(subject: object, detail: str = "") -> None:
    """``ok SUBJECT[: DETAIL]`` on stdout, ``ok`` in green."""
    console.print(Text.assemble(("ok", "green"), " ", printable(str(subject)), printable(detail)), soft_wrap=True)


def report_input_error(error: InputError) -> None:
    """Print every problem of an input error, one line each, to stderr."""
    for problem in error.problems:
        print_error(str(problem))


def fail(error: UvmsMissionError) -> typer.Exit:
    """Report an error and give the exit to raise: 2 for invalid input, 1 for anything else."""
    if isinstance(error, InputError):
        report_input_error(error)
        return typer.Exit(EXIT_INPUT)
    print_error(f"error: {error}")
    return typer.Exit(EXIT_FAILURE)


def cell(value: object) -> str:
    """A parameter or metric for the terminal (sweep.csv keeps every digit)."""
    if isinstance(value, float):
        return f"{value:.4g}"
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
