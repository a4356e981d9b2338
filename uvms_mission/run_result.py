"""A finished run as data: the column layout of its table, the table and its summary.

The step loop fills a :class:`RunResult`; results files, the scene, sweeps and figures read it.
None of them needs the step loop to do so.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uvms_mission.plan import Plan

FloatArray = NDArray[np.float64]

VELOCITY_NAMES = ("vx", "vy", "vz", "wx", "wy", "wz")
PARALLEL_TOP_TASK = "tpik2.measured_velocity"


def result_columns(plan: Plan) -> list[str]:
    """Column names of ``results.csv`` for a plan (a public interface; see the README)."""
    joints = plan.robot.joint_count
    columns = ["t", "phase", "x", "y", "z", "roll", "pitch", "yaw"]
    columns += [f"q{i + 1}" for i in range(joints)]
    columns += [f"qdot{i + 1}" for i in range(joints)]
    columns += list(VELOCITY_NAMES)
    columns += ["altitude", "tool_x", "tool_y", "tool_z", "tool_roll", "tool_pitch", "tool_yaw", "velocity_scale"]
    if plan.disturbances or plan.coordination == "parallel":
        columns += [f"disturbance_{name}" for name in VELOCITY_NAMES]
        columns += [f"measured_{name}" for name in VELOCITY_NAMES]
    columns += [f"A.{task_id}" for task_id in plan.task_ids]
    if plan.coordination == "parallel":
        # TPIK 2's extra top task; the other activations are shared by both TPIKs (same state).
        columns.append(f"A.{PARALLEL_TOP_TASK}")
    columns += [f"x.{task_id}" for task_id in plan.task_ids]
    return columns


@dataclass
class RunResult:
    """A finished run: the logged table and the summary.

    Attributes:
        columns: column names (see :func:`result_columns`).
        data: logged rows, float; the ``phase`` column holds the phase index.
        phase_names: names of the phases, indexed by the ``phase`` column.
        summary: the summary (``summary.json``).
    """

    columns: list[str]
    data: FloatArray
    phase_names: list[str]
    summary: dict[str, Any] = field(default_factory=dict)

    def column(self, name: str) -> FloatArray:
        """One column as an array.

        Raises:
            KeyError: an unknown column; the message lists them.
        """
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"unknown column {name!r}; columns: {', '.join(self.columns)}") from None

    def phases(self) -> list[str]:
        """The phase name of every logged row."""
        return [self.phase_names[int(index)] for index in self.column("phase")]
