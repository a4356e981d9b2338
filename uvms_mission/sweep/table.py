"""``sweep.csv``: appended one finished row at a time, sorted once at the end, valid CSV at every instant.

The header is written first (aside, then renamed into place); each finished row is appended as
one line in a single write, so a sweep killed at any moment leaves a valid table of the rows
that finished (in completion order). :meth:`TableWriter.finish` rewrites it once, sorted by
index, aside and renamed. Readers (:func:`read_table_rows`) ignore a last line cut short.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from uvms_mission.base.files import write_text_atomic
from uvms_mission.errors import OutputError
from uvms_mission.sweep.metrics import metric_text


def _line(cells: Sequence[str]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(cells)
    return buffer.getvalue()


def _complete_text(path: Path) -> str:
    """The file's text up to its last complete line."""
    text = path.read_text(encoding="utf-8")
    return text if text.endswith("\n") else text[: text.rfind("\n") + 1]


class TableWriter:
    """An open table: ``start`` writes the header, ``append`` a row, ``finish`` sorts.

    Args:
        path: the table file.
        columns: the header.
    """

    def __init__(self, path: Path, columns: Sequence[str]) -> None:
        self.path = path
        self.columns = list(columns)
        self._handle: IO[str] | None = None

    def start(self) -> None:
        """Replace the table by its header alone, then open it for appending.

        Raises:
            OutputError: it cannot be written.
        """
        try:
            write_text_atomic(self.path, _line(self.columns))
            self._handle = self.path.open("a", encoding="utf-8", newline="")
        except OSError as error:
            raise OutputError(f"cannot write {self.path}: {error.strerror or error}") from None

    def append(self, cells: Sequence[Any]) -> None:
        """Append one row (values written as :func:`~uvms_mission.sweep.metrics.metric_text` does), in one write."""
        assert self._handle is not None, "start() first"
        self._handle.write(_line([metric_text(value) for value in cells]))
        self._handle.flush()

    def finish(self, keep: Callable[[int], bool] | None = None) -> int:
        """Close the table and rewrite it sorted by index (only the indices ``keep`` accepts); the rows kept.

        A row listed twice (a point redone) keeps its last line.
        """
        self.close()
        rows = {int(row[0]): row for row in _rows(_complete_text(self.path))}
        kept = [rows[index] for index in sorted(rows) if keep is None or keep(index)]
        write_text_atomic(self.path, "".join(_line(row) for row in [self.columns, *kept]))
        return len(kept)

    def close(self) -> None:
        """Close the file (the table stays as it is)."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None

    def __enter__(self) -> TableWriter:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


def _rows(text: str) -> Iterator[list[str]]:
    reader = csv.reader(io.StringIO(text))
    next(reader, None)
    for row in reader:
        if row and row[0].isdigit():
            yield row


def read_table_rows(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """The header and the rows of a table as text, in index order (a last line cut short is left out)."""
    text = _complete_text(path)
    reader = csv.reader(io.StringIO(text))
    header = next(reader, [])
    rows = sorted(_rows(text), key=lambda row: int(row[0]))
    return header, [dict(zip(header, row, strict=False)) for row in rows]


def typed_cell(text: str) -> Any:
    """A table cell as a value: empty -> None, ``true`` / ``false``, numbers, JSON lists; else the text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    if text[0] in "[{":
        try:
            return json.loads(text)
        except ValueError:
            return text
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text
