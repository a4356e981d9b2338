"""A finished run as data: the column layout of its table, the table and its summary.

The step loop fills a :class:`RunResult`; results files, the scene, sweeps and figures read it.
None of them needs the step loop to do so.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from uvms_mission.arrays import FloatArray
from uvms_mission.plan import Plan

VELOCITY_NAMES = ("vx", "vy", "vz", "wx", "wy", "wz")
POSE_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")
PARALLEL_TOP_TASK = "tpik2.measured_velocity"

# Where the value of a logged column comes from (the compiled logger reads these codes).
TIME, PHASE, POSE, JOINT, JOINT_RATE, VEHICLE_RATE, ALTITUDE = 0, 1, 2, 3, 4, 5, 6
TOOL_POSITION, TOOL_RPY, VELOCITY_SCALE, DISTURBANCE, MEASURED, ACTIVATION, VALUE, TPIK2_ACTIVATION = range(7, 15)
PLANT = 15  # an entry of the dynamic plant's log (uvms_mission.dynamics.plant.plant_columns)


@dataclass(frozen=True)
class Column:
    """One column of ``results.csv``: its name and where its value comes from (``source``, ``index``)."""

    name: str
    source: int
    index: int = 0


def column_layout(plan: Plan) -> tuple[Column, ...]:
    """The columns of ``results.csv`` for a plan, in order (a public interface; see docs/outputs.md).

    The names and the logged rows both come from this one definition.
    """
    joints = plan.robot.joint_count
    columns = [Column("t", TIME), Column("phase", PHASE)]
    columns += [Column(name, POSE, i) for i, name in enumerate(POSE_NAMES)]
    columns += [Column(f"q{i + 1}", JOINT, i) for i in range(joints)]
    columns += [Column(f"qdot{i + 1}", JOINT_RATE, i) for i in range(joints)]
    columns += [Column(name, VEHICLE_RATE, i) for i, name in enumerate(VELOCITY_NAMES)]
    columns.append(Column("altitude", ALTITUDE))
    columns += [Column(f"tool_{name}", TOOL_POSITION, i) for i, name in enumerate(POSE_NAMES[:3])]
    columns += [Column(f"tool_{name}", TOOL_RPY, i) for i, name in enumerate(POSE_NAMES[3:])]
    columns.append(Column("velocity_scale", VELOCITY_SCALE))
    if plan.disturbances or plan.coordination == "parallel":
        columns += [Column(f"disturbance_{name}", DISTURBANCE, i) for i, name in enumerate(VELOCITY_NAMES)]
        columns += [Column(f"measured_{name}", MEASURED, i) for i, name in enumerate(VELOCITY_NAMES)]
    columns += [Column(f"A.{task_id}", ACTIVATION, i) for i, task_id in enumerate(plan.task_ids)]
    if plan.coordination == "parallel":
        # TPIK 2's own top task; the other activations are shared by both TPIKs (same state).
        columns.append(Column(f"A.{PARALLEL_TOP_TASK}", TPIK2_ACTIVATION))
    columns += [Column(f"x.{task_id}", VALUE, i) for i, task_id in enumerate(plan.task_ids)]
    if plan.plant is not None:
        from uvms_mission.dynamics.plant import plant_columns

        columns += [Column(name, PLANT, i) for i, name in enumerate(plant_columns(plan.plant))]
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
