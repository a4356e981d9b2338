"""The CLI's output: one :class:`Reporter` per command, for people (rich), for quiet runs and for scripts (JSON).

Every command reports through a reporter made from its ``--quiet`` and ``--json`` options:
errors and notes on stderr in every mode, tables, lines and progress bars on stdout only for
people, one JSON document only for scripts. Rich is imported when a table, a line or a progress
bar is shown (:mod:`uvms_mission.cli.consoles`), so a command that prints only one-line messages
(``uvms validate``) does not import it.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import typer

from uvms_mission.cli.app import EXIT_FAILURE, EXIT_INPUT, EXIT_INTERRUPTED, printable
from uvms_mission.errors import InputError, UvmsMissionError

if TYPE_CHECKING:
    from rich.console import RenderableType
    from rich.progress import Progress, ProgressColumn, TaskID


def finite(value: Any) -> Any:
    """``value`` with every NaN or infinite float replaced by None (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: finite(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [finite(item) for item in value]
    return value


def error_document(error: UvmsMissionError) -> dict[str, Any]:
    """What ``--json`` prints for a failure: ``ok: false`` and the problems (or the error)."""
    if isinstance(error, InputError):
        return {"ok": False, "problems": [dataclasses.asdict(problem) for problem in error.problems]}
    return {"ok": False, "error": str(error)}


class Mode(enum.Enum):
    """Who reads a command's output."""

    RICH = "rich"  # a person: tables, lines, progress bars
    QUIET = "quiet"  # a person who wants only the errors and the closing line of a check (--quiet)
    JSON = "json"  # a script: one JSON document on stdout and nothing else there (--json)


class ProgressBar:
    """One task of a rich progress display, or nothing at all (quiet and JSON modes)."""

    def __init__(self, progress: Progress | None = None, job: TaskID | None = None) -> None:
        self._progress = progress
        self._job = job

    def update(self, **fields: Any) -> None:
        """Move the bar: ``completed=``, ``advance=``, or the fields its columns show."""
        if self._progress is not None and self._job is not None:
            self._progress.update(self._job, **fields)


class Reporter:
    """How one command reports: every message of every command goes through one of these.

    Args:
        quiet: ``--quiet``: no progress bar, no table, no summary lines.
        json_: ``--json``: one JSON document on stdout, nothing else there (implies quiet).
    """

    def __init__(self, quiet: bool = False, json_: bool = False) -> None:
        self.mode = Mode.JSON if json_ else Mode.QUIET if quiet else Mode.RICH

    @property
    def rich(self) -> bool:
        """Whether tables, lines and progress bars are shown."""
        return self.mode is Mode.RICH

    # stderr, in every mode: one line per message, printed literally and never wrapped.

    def error(self, message: str) -> None:
        """One error line on stderr."""
        typer.echo(printable(message), err=True)

    def note(self, message: str) -> None:
        """``note: MESSAGE`` on stderr (something slow happens once, a shipped example is used...)."""
        self.error(f"note: {message}")

    def problems(self, error: InputError) -> None:
        """Every problem of an input error, one line each, on stderr."""
        for problem in error.problems:
            self.error(str(problem))

    def fail(self, error: UvmsMissionError) -> typer.Exit:
        """Report an error (with ``--json``, its document too); the exit to raise: 2 invalid input, 1 else."""
        self.document(error_document(error))
        if isinstance(error, InputError):
            self.problems(error)
            return typer.Exit(EXIT_INPUT)
        self.error(f"error: {error}")
        return typer.Exit(EXIT_FAILURE)

    def interrupted(self, message: str) -> typer.Exit:
        """``interrupted: MESSAGE`` on stderr; the exit to raise (130)."""
        self.error(f"interrupted: {message}")
        return typer.Exit(EXIT_INTERRUPTED)

    # stdout.

    def ok(self, subject: object, detail: str = "") -> None:
        """``ok SUBJECT[: DETAIL]``, ``ok`` in green (not with ``--json``)."""
        if self.mode is Mode.JSON:
            return
        ok = "ok" if "NO_COLOR" in os.environ else typer.style("ok", fg="green")
        typer.echo(f"{ok} {printable(str(subject))}{printable(detail)}")

    def write(self, text: str) -> None:
        """Text that is what the command prints (a JSON Schema, Markdown), on stdout as it is, in every mode."""
        typer.echo(text, nl=False)

    def show(self, *renderables: RenderableType, soft_wrap: bool = False, style: str | None = None) -> None:
        """Tables and lines for people (rich mode only); strings are printed as they are, never as markup."""
        if self.rich:
            from uvms_mission.cli.consoles import console

            console.print(*renderables, soft_wrap=soft_wrap, style=style)

    def document(self, document: dict[str, Any]) -> None:
        """The JSON document of ``--json`` (JSON mode only): what scripts read on stdout."""
        if self.mode is Mode.JSON:
            print_json(document)

    @contextmanager
    def progress(
        self,
        title: str,
        counter: str,
        total: float,
        *,
        bar: bool = True,
        columns: tuple[ProgressColumn, ...] = (),
        **fields: Any,
    ) -> Iterator[ProgressBar]:
        """A transient progress bar on stdout while the block runs (rich mode only; else one that shows nothing).

        Args:
            title: the bold label (a rich template: ``{task.fields[phase]}``).
            counter: how far it got (``{task.completed}/{task.total}``).
            total: what ``completed`` reaches at the end.
            bar: with the bar itself and the elapsed time (else the label and the counter only).
            columns: more columns after the others (the viewer's status).
            fields: the task's fields the templates read, at their start values.
        """
        if not self.rich:
            yield ProgressBar()
            return
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        from uvms_mission.cli.consoles import console

        shown: list[ProgressColumn | str] = [TextColumn(f"[bold]{title}")]
        shown += [BarColumn(), TextColumn(counter), TimeElapsedColumn()] if bar else [TextColumn(counter)]
        with Progress(*shown, *columns, console=console, transient=True) as display:
            yield ProgressBar(display, display.add_task(title, total=total, **fields))


def print_json(document: dict[str, Any]) -> None:
    """Print one JSON document on stdout, and nothing else: what ``--json`` gives scripts."""
    sys.stdout.write(json.dumps(finite(document), indent=2, allow_nan=False, default=str) + "\n")
    sys.stdout.flush()
