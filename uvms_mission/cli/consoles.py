"""The CLI's rich console, for tables, lines and progress bars: it keeps tables whole when piped.

Apart from :mod:`uvms_mission.cli.app` so that a command that prints only lines (``uvms
validate``) does not import rich.
"""

from __future__ import annotations

from rich.console import Console, ConsoleDimensions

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


# Tables and lines carry users' text (file names, ids, values): nothing in them is markup or an
# emoji code (`:x:`), so the console prints strings as they are; our own styling goes through Text.
# Errors and notes are one-line messages on stderr, without rich (uvms_mission.cli.output).
console = PipeConsole(emoji=False, highlight=False, markup=False)
