"""Where the CLI's output goes: consoles that keep tables whole when piped, JSON documents for scripts."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from typing import Any

from rich.console import Console, ConsoleDimensions

from uvms_mission.errors import InputError, UvmsMissionError

# Wide enough for any table this CLI prints; lines are as long as their content, never padded to it.
PIPE_WIDTH = 10_000


class PipeConsole(Console):
    """A rich console that wraps to the terminal, and to nothing at all when its stream is not one.

    Rich otherwise lays tables out for 80 columns (or the terminal a pipe happens to come from),
    folding cells mid-word: ``statu``/``s``, ``0.149``/``9``. Written to a file or a pipe, a line
    is as long as its content, so ``grep``, ``cut`` and spreadsheets see whole cells.
    """

    @property
    def size(self) -> ConsoleDimensions:
        """The terminal's size; :data:`PIPE_WIDTH` columns when not writing to a terminal."""
        size = super().size
        return size if self.is_terminal else ConsoleDimensions(PIPE_WIDTH, size.height)

    @size.setter
    def size(self, new_size: tuple[int, int]) -> None:
        self._width, self._height = new_size


def finite(value: Any) -> Any:
    """``value`` with every NaN or infinite float replaced by None (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: finite(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [finite(item) for item in value]
    return value


def print_json(document: dict[str, Any]) -> None:
    """Print one JSON document on stdout, and nothing else: what ``--json`` gives scripts."""
    sys.stdout.write(json.dumps(finite(document), indent=2, allow_nan=False, default=str) + "\n")
    sys.stdout.flush()


def error_document(error: UvmsMissionError) -> dict[str, Any]:
    """What ``--json`` prints for a failure: ``ok: false`` and the problems (or the error)."""
    if isinstance(error, InputError):
        return {"ok": False, "problems": [dataclasses.asdict(problem) for problem in error.problems]}
    return {"ok": False, "error": str(error)}
