"""A recorded run onto the channels, in time order: what a file holds and a replay serves.

The run is a :class:`~uvms_mission.runs.reading.RunData`: read from a run folder, or made from a
run that just finished (:func:`run_data_from_result`, every digit of the simulation kept).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from uvms_mission.errors import InputError, Problem
from uvms_mission.export.channels import RunChannels
from uvms_mission.runs.reading import RunData
from uvms_mission.runs.results import RESULTS_FILE
from uvms_mission.simulation.run_result import POSE_NAMES, RunResult


def run_data_from_result(result: RunResult, scene: Mapping[str, Any], path: Path) -> RunData:
    """A finished run as the data read back from its folder would be, without the CSV's rounding."""
    columns = {name: np.array(result.data[:, index]) for index, name in enumerate(result.columns) if name != "phase"}
    return RunData(path, columns, result.phases(), dict(result.summary), dict(scene))


def phase_entries(run: RunData) -> list[tuple[float, str]]:
    """``(entry time [s], phase)`` of every phase the run entered, in order."""
    return [(float(p["entered_at"]), p["name"]) for p in run.summary.get("phases", []) if p["entered_at"] is not None]


def phase_actions(run: RunData) -> dict[str, str]:
    """Each phase's action, from the summary."""
    return {p["name"]: p["action"] for p in run.summary.get("phases", []) if "action" in p}


def open_channels(context: Any, run: RunData) -> RunChannels:
    """The channels of a recorded run on a Foxglove context.

    Raises:
        InputError: the run has no scene (``scene.json``) or lacks the pose and joint columns.
    """
    where = str(run.path)
    if "robot" not in run.scene:
        raise InputError([Problem(where, 0, 0, "", "no scene.json with the robot: the frames cannot be drawn")])
    missing = [name for name in ("t", *POSE_NAMES) if not run.has(name)] + ([] if run.joint_names() else ["q1"])
    if missing:
        raise InputError(
            [Problem(str(run.path / RESULTS_FILE), 0, 0, "", f"no column {', '.join(missing)}: not a run table")]
        )
    return RunChannels(context, run.scene, list(run.columns), phase_actions(run))


def publish_run(channels: RunChannels, run: RunData, before: Callable[[float], None] | None = None) -> int:
    """Log every message of a recorded run, in time order (see :meth:`RunChannels.log_rows`); the rows logged.

    Args:
        channels: the run's channels (:func:`open_channels`).
        run: the recorded run.
        before: called with each message's simulated time [s] before it is logged (real-time pacing).
    """
    return channels.log_rows(run.columns, phase_entries(run), before)
