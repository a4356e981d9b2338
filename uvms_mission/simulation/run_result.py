"""A finished run as data: the column layout of its table, the table and its summary.

The step loop fills a :class:`RunResult`; results files, the scene, sweeps and figures read it.
None of them needs the step loop to do so.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

from uvms_mission.base.arrays import FloatArray
from uvms_mission.simulation.plan import Plan

VELOCITY_NAMES = ("vx", "vy", "vz", "wx", "wy", "wz")
POSE_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")
PARALLEL_TOP_TASK = "tpik2.measured_velocity"


class ColumnSource(enum.IntEnum):
    """Where the value of a logged column comes from (the compiled logger reads these codes).

    A new column of an existing source is one line of :func:`column_layout`; a new source is a
    member here and its branch in the step's logger.
    """

    TIME = 0  # [s]
    PHASE = 1  # the running phase's index
    POSE = 2  # vehicle pose entry [m, rad]
    JOINT = 3  # q_i [rad]
    JOINT_RATE = 4  # commanded qdot_i [rad/s]
    VEHICLE_RATE = 5  # commanded body velocity entry [m/s, rad/s]
    ALTITUDE = 6  # [m], NaN without a reading
    TOOL_POSITION = 7  # tool origin in <w> [m]
    TOOL_RPY = 8  # tool roll-pitch-yaw in <w> [rad]
    VELOCITY_SCALE = 9  # the velocity-limit factor
    DISTURBANCE = 10  # this step's disturbance entry [m/s, rad/s]
    MEASURED = 11  # the measured body velocity entry [m/s, rad/s]
    ACTIVATION = 12  # a task's largest total activation
    VALUE = 13  # a task's value, in its unit
    TPIK2_ACTIVATION = 14  # TPIK 2's top task's activation
    PLANT = 15  # an entry of the dynamic plant's log (uvms_mission.dynamics.plant.plant_columns)


@dataclass(frozen=True)
class Column:
    """One column of ``results.csv``: its name and where its value comes from (``source``, ``index``)."""

    name: str
    source: ColumnSource
    index: int = 0


def column_layout(plan: Plan) -> tuple[Column, ...]:
    """The columns of ``results.csv`` for a plan, in order (a public interface; see docs/outputs.md).

    The names and the logged rows both come from this one definition.
    """
    joints = plan.robot.joint_count
    columns = [Column("t", ColumnSource.TIME), Column("phase", ColumnSource.PHASE)]
    columns += [Column(name, ColumnSource.POSE, i) for i, name in enumerate(POSE_NAMES)]
    columns += [Column(f"q{i + 1}", ColumnSource.JOINT, i) for i in range(joints)]
    columns += [Column(f"qdot{i + 1}", ColumnSource.JOINT_RATE, i) for i in range(joints)]
    columns += [Column(name, ColumnSource.VEHICLE_RATE, i) for i, name in enumerate(VELOCITY_NAMES)]
    columns.append(Column("altitude", ColumnSource.ALTITUDE))
    columns += [Column(f"tool_{name}", ColumnSource.TOOL_POSITION, i) for i, name in enumerate(POSE_NAMES[:3])]
    columns += [Column(f"tool_{name}", ColumnSource.TOOL_RPY, i) for i, name in enumerate(POSE_NAMES[3:])]
    columns.append(Column("velocity_scale", ColumnSource.VELOCITY_SCALE))
    if plan.disturbances or plan.coordination == "parallel":
        columns += [Column(f"disturbance_{name}", ColumnSource.DISTURBANCE, i) for i, name in enumerate(VELOCITY_NAMES)]
        columns += [Column(f"measured_{name}", ColumnSource.MEASURED, i) for i, name in enumerate(VELOCITY_NAMES)]
    columns += [Column(f"A.{task_id}", ColumnSource.ACTIVATION, i) for i, task_id in enumerate(plan.task_ids)]
    if plan.coordination == "parallel":
        # TPIK 2's own top task; the other activations are shared by both TPIKs (same state).
        columns.append(Column(f"A.{PARALLEL_TOP_TASK}", ColumnSource.TPIK2_ACTIVATION))
    columns += [Column(f"x.{task_id}", ColumnSource.VALUE, i) for i, task_id in enumerate(plan.task_ids)]
    if plan.plant is not None:
        from uvms_mission.dynamics.plant import plant_columns

        columns += [Column(name, ColumnSource.PLANT, i) for i, name in enumerate(plant_columns(plan.plant))]
    return tuple(columns)


def result_columns(plan: Plan) -> list[str]:
    """Column names of ``results.csv`` for a plan (see :func:`column_layout`)."""
    return [column.name for column in column_layout(plan)]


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
