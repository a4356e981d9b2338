"""The run folders found below a directory, newest first: what ``uvms runs`` lists.

A run folder is a directory holding ``summary.json`` and ``results.csv`` (``uvms run`` and every
point of a sweep write one) that its manifest lists (see :mod:`uvms_mission.runs.folders`); a folder
without a manifest (written before manifests, or before markers, existed) is a run folder when it
holds the two files. Its time is the provenance's start time, or, for a run written
before provenance existed, the time ``summary.json`` was last modified.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from uvms_mission.errors import InputError, Problem
from uvms_mission.runs.provenance import PROVENANCE_KEY, iso_utc, parse_iso_utc
from uvms_mission.runs.results import SUMMARY_FILE, holds_run, read_json_object

FROM_PROVENANCE = "provenance"
FROM_MODIFIED = "modified"


@dataclass(frozen=True)
class RunEntry:
    """One run folder and what its summary says.

    Attributes:
        path: the run folder.
        summary: its ``summary.json``.
        started_at: when it ran (UTC).
        time_source: ``provenance`` (the recorded start) or ``modified`` (the summary's mtime).
    """

    path: Path
    summary: dict[str, Any]
    started_at: datetime
    time_source: str

    @property
    def mission(self) -> str:
        """The mission's name."""
        return str(self.summary.get("mission", ""))

    @property
    def final(self) -> dict[str, float | None]:
        """Task id -> final control variable."""
        return dict(self.summary.get("final", {}))

    def document(self, root: Path) -> dict[str, Any]:
        """The entry for ``--json``: its folder (relative to ``root``), mission, time and results."""
        provenance = self.summary.get(PROVENANCE_KEY, {})
        return {
            "run_dir": str(self.path),
            "name": _relative(self.path, root),
            "mission": self.mission,
            "started_at": iso_utc(self.started_at),
            "time_source": self.time_source,
            "completed": self.summary.get("completed"),
            "end_reason": self.summary.get("end_reason"),
            "end_time": self.summary.get("end_time"),
            "min_altitude": self.summary.get("min_altitude"),
            "final": self.final,
            "overrides": provenance.get("overrides"),
            "uvms_mission": provenance.get("uvms_mission"),
        }


def _relative(path: Path, root: Path) -> str:
    try:
        return path.relative_to(root).as_posix() or "."
    except ValueError:
        return str(path)


def read_entry(path: Path) -> RunEntry | None:
    """The entry of one run folder; None when its summary does not parse."""
    summary_path = path / SUMMARY_FILE
    try:
        summary = read_json_object(summary_path)
        modified = datetime.fromtimestamp(summary_path.stat().st_mtime, UTC).replace(microsecond=0)
    except (OSError, InputError):
        return None
    try:
        started = parse_iso_utc(str(summary[PROVENANCE_KEY]["started_at"]))
    except (KeyError, TypeError, ValueError):
        return RunEntry(path, summary, modified, FROM_MODIFIED)
    return RunEntry(path, summary, started, FROM_PROVENANCE)


def find_runs(directory: str | Path) -> list[RunEntry]:
    """Every run folder at or below ``directory``, newest first.

    Hidden folders (a run being written is staged in one) and symbolic links (``latest``) are not
    entered, so each run is listed once; a run folder's own subfolders are not searched.

    Raises:
        InputError: ``directory`` is not a directory.
    """
    root = Path(directory)
    if not root.is_dir():
        raise InputError([Problem(str(root), 0, 0, "", "no such directory")])
    entries = []
    for folder, subfolders, _files in os.walk(root):
        path = Path(folder)
        if holds_run(path):
            subfolders.clear()
            entry = read_entry(path)
            if entry is not None:
                entries.append(entry)
            continue
        subfolders[:] = sorted(name for name in subfolders if not name.startswith("."))
    return sorted(entries, key=lambda entry: (entry.started_at, str(entry.path)), reverse=True)
