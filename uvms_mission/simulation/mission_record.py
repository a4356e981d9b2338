"""A validated mission as plain data: what the run files record of where a run came from.

The loader makes one (``LoadedMission.record()``); the run files (``uvms_mission.runs``) take it,
so they need no schema to write or read a run.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol


@dataclass(frozen=True)
class MissionRecord:
    """A validated mission as plain data.

    Attributes:
        path: the mission file.
        overrides: the ``dotted.path=value`` overrides applied, as given, in order.
        document: the mission as validated (defaults filled in, overrides applied), JSON-ready.
    """

    path: str
    overrides: tuple[str, ...]
    document: dict[str, Any]


class GivesRecord(Protocol):
    """What gives a :class:`MissionRecord` (a loaded mission)."""

    def record(self) -> MissionRecord:
        """The mission as plain data."""
        ...


def record_of(mission: MissionRecord | GivesRecord) -> MissionRecord:
    """``mission`` as plain data: itself, or its ``record()`` (a loaded mission's)."""
    return mission if isinstance(mission, MissionRecord) else mission.record()
