"""The ``uvms`` application object, its consoles, exit codes and the reporting of errors."""

from __future__ import annotations

from typing import Any

import typer
from rich.console import Console
from typer.core import TyperGroup

from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.sweep.metrics import metric_text

# The order of `uvms --help`: the workflow first (check, run, vary, look), then the reference.
COMMAND_ORDER = ("validate", "run", "sweep", "plot", "replay", "report", "tasks", "schema")


class _Commands(TyperGroup):
    """Lists the commands in :data:`COMMAND_ORDER` (then any other), not in import order."""

    def list_commands(self, ctx: Any) -> list[str]:
        names = list(self.commands)
        return sorted(names, key=lambda name: COMMAND_ORDER.index(name) if name in COMMAND_ORDER else len(names))


app = typer.Typer(
    cls=_Commands,
    add_completion=False,
    no_args_is_help=True,
    help="Run UVMS missions under iCAT task-priority control.",
)
console = Console()
errors = Console(stderr=True)

EXIT_INPUT = 2
EXIT_FAILURE = 1
EXIT_INTERRUPTED = 130


def report_input_error(error: InputError) -> None:
    """Print every problem of an input error, one line each, to stderr."""
    for problem in error.problems:
        errors.print(str(problem), markup=False, highlight=False, soft_wrap=True)


def fail(error: UvmsMissionError) -> typer.Exit:
    """Report an error and give the exit to raise: 2 for invalid input, 1 for anything else."""
    if isinstance(error, InputError):
        report_input_error(error)
        return typer.Exit(EXIT_INPUT)
    errors.print(f"error: {error}", markup=False, highlight=False, soft_wrap=True)
    return typer.Exit(EXIT_FAILURE)


def cell(value: object) -> str:
    """A parameter or metric for the terminal (sweep.csv keeps every digit)."""
    if isinstance(value, float):
        return f"{value:.4g}"
    return metric_text(value)


def main() -> None:
    """Entry point of the ``uvms`` script."""
    app()
