"""The exceptions of uvms-mission: one base class, and input errors that point into files."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass


class UvmsMissionError(Exception):
    """Base of every error this package raises on purpose."""


@dataclass(frozen=True)
class Problem:
    """One problem in an input file, located as precisely as the file allows."""

    file: str
    line: int  # 1-based; 0 when unknown
    column: int  # 1-based; 0 when unknown
    field: str  # dotted path of the field, "" for the document itself
    message: str

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}:{self.column}" if self.line else self.file
        return f"{where}: {self.field}: {self.message}" if self.field else f"{where}: {self.message}"


def shorten(text: str, limit: int = 40) -> str:
    """``text`` cut to ``limit`` characters (ending in ``...``), to quote a user's value in a message."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


class InputError(UvmsMissionError):
    """An input file (mission, robot, site, sweep) or override is wrong; lists every problem found."""

    def __init__(self, problems: Sequence[Problem]) -> None:
        self.problems = list(problems)
        super().__init__("\n".join(str(problem) for problem in self.problems))


SIMILAR = 0.7  # how alike a mistyped name and a valid one must be to suggest it (difflib's ratio)


def did_you_mean(name: object, choices: Iterable[str]) -> str:
    """``did you mean 'alignment'? `` for the valid choice closest to a mistyped ``name``; empty when none is close.

    A swapped, missing or extra letter is close; ``orientation`` is not offered ``position``.
    """
    import difflib  # only for a mistake: a valid input does not import it

    close = difflib.get_close_matches(str(name), list(choices), n=1, cutoff=SIMILAR)
    return f"did you mean {close[0]!r}? " if close else ""


def unknown_message(
    what: str, name: object, choices: Iterable[str], where: str = "", none: str = "(none defined)"
) -> str:
    """``unknown task 'alignmnt'; did you mean 'alignment'? valid choices: ...`` (no guess when none is close).

    Args:
        what: what the name is of (``task``, ``frame``).
        name: the name given.
        choices: the valid names (listed sorted).
        where: said after the name (`` in site rock_field``).
        none: what stands for the choices when there are none.
    """
    listed = sorted(choices)
    return f"unknown {what} {name!r}{where}; {did_you_mean(name, listed)}valid choices: {', '.join(listed) or none}"


class UnknownNameError(UvmsMissionError, KeyError):
    """A name (robot, site, task type, integrator...) is not known; the message lists the valid ones."""

    def __init__(self, kind: str, name: str, choices: Sequence[str]) -> None:
        self.kind = kind
        self.name = name
        self.choices = sorted(choices)
        super().__init__(unknown_message(kind, name, self.choices))

    def __str__(self) -> str:
        return str(self.args[0])


class OutputError(UvmsMissionError):
    """An output folder cannot be written: refused (not ours, a dangerous place), read-only, or full."""


class OutputExistsError(OutputError):
    """An output folder already holds results and replacing them was not asked for (or is not allowed)."""


class SimulationError(UvmsMissionError):
    """The simulation could not go on (non-finite state, singular integration...)."""
