"""Where a run came from: package and library versions, start time, overrides, input hash, host.

Every ``summary.json`` carries this under one key, :data:`PROVENANCE_KEY`, apart from the results,
so that a run folder found months later says what produced it.
"""

from __future__ import annotations

import functools
import hashlib
import json
import platform
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

from uvms_mission.simulation.mission_record import MissionRecord
from uvms_mission.version import __version__

PROVENANCE_KEY = "provenance"


@functools.cache  # a process does not change its installed packages; a sweep asks per point
def _installed_version(distribution: str) -> str | None:
    """An installed distribution's version, without importing it (numba is slow to import)."""
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


def mission_hash(mission: MissionRecord) -> str:
    """Content hash of a mission as it runs: defaults filled in, overrides applied, and the package version.

    Two runs with the same hash ran the same mission with the same code release; a sweep's
    ``--resume`` reuses a run folder by this hash.
    """
    content = json.dumps({"mission": mission.document, "version": __version__}, sort_keys=True)
    return hashlib.sha256(content.encode()).hexdigest()


def utc_now() -> datetime:
    """The current time in UTC, to the second."""
    return datetime.now(UTC).replace(microsecond=0)


def iso_utc(moment: datetime) -> str:
    """ISO 8601 in UTC with a ``Z``: ``2026-12-14T20:30:15Z``."""
    return moment.astimezone(UTC).replace(tzinfo=None).isoformat(timespec="seconds") + "Z"


def parse_iso_utc(text: str) -> datetime:
    """Read back :func:`iso_utc` (any ISO 8601 time with a zone).

    Raises:
        ValueError: not an ISO 8601 time.
    """
    moment = datetime.fromisoformat(text)
    return moment if moment.tzinfo is not None else moment.replace(tzinfo=UTC)


def provenance(mission: MissionRecord, started_at: datetime) -> dict[str, Any]:
    """The provenance record of a run of ``mission`` started at ``started_at``.

    Args:
        mission: the validated mission (its file and the overrides as given).
        started_at: when the run started.

    Returns:
        ``uvms_mission`` (version), ``started_at`` (ISO 8601, UTC), ``mission_file`` (absolute
        path), ``overrides`` (as given, in order), ``mission_hash`` (see :func:`mission_hash`),
        ``python``, ``numpy``, ``numba`` (versions), ``platform`` and ``host``.
    """
    return {
        "uvms_mission": __version__,
        "started_at": iso_utc(started_at),
        "mission_file": str(Path(mission.path).resolve()),
        "overrides": list(mission.overrides),
        "mission_hash": mission_hash(mission),
        "python": platform.python_version(),
        "numpy": _installed_version("numpy"),
        "numba": _installed_version("numba"),
        "platform": platform.platform(),
        "host": platform.node(),
    }
