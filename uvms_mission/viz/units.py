"""Units of the quantities a run and a sweep table hold, for axis labels."""

from __future__ import annotations

from collections.abc import Mapping

from uvms_mission.tasks.registry import task_types

COLUMN_UNITS: dict[str, str] = {
    "t": "s",
    "x": "m",
    "y": "m",
    "z": "m",
    "roll": "rad",
    "pitch": "rad",
    "yaw": "rad",
    "altitude": "m",
    "tool_x": "m",
    "tool_y": "m",
    "tool_z": "m",
    "tool_roll": "rad",
    "tool_pitch": "rad",
    "tool_yaw": "rad",
    "velocity_scale": "-",
    "vx": "m/s",
    "vy": "m/s",
    "vz": "m/s",
    "wx": "rad/s",
    "wy": "rad/s",
    "wz": "rad/s",
}
METRIC_UNITS: dict[str, str] = {
    "completed": "1 = yes",
    "end_time": "s",
    "steps": "-",
    "min_altitude": "m",
    "altitude_lost_steps": "-",
    "joint_limit_margin": "rad",
    "velocity_limited_steps": "-",
    "wall_time": "s",
    "tool_error": "m",
}


def task_value_unit(task_type: str) -> str:
    """The unit of a task type's value, from its declaration ("" for a type not installed here)."""
    cls = task_types().get(task_type)
    return "" if cls is None else cls.unit


def column_unit(column: str, task_types: Mapping[str, str]) -> str:
    """Unit of a ``results.csv`` column ("" when unknown)."""
    if column in COLUMN_UNITS:
        return COLUMN_UNITS[column]
    prefix, _, rest = column.partition(".")
    if prefix == "A":
        return "-"
    if prefix == "x":
        return task_value_unit(task_types.get(rest, ""))
    if column.startswith("qdot"):
        return "rad/s"
    if column.startswith("q"):
        return "rad"
    for kind in ("disturbance_", "measured_"):
        if column.startswith(kind):
            return COLUMN_UNITS.get(column[len(kind) :], "")
    return ""


def metric_unit(metric: str, task_types: Mapping[str, str]) -> str:
    """Unit of a sweep metric ("" when unknown)."""
    if metric in METRIC_UNITS:
        return METRIC_UNITS[metric]
    prefix, _, rest = metric.partition(".")
    if prefix == "entered":
        return "s"
    # final.<task> is the last x.<task>; an aggregate has the unit of its column.
    column = f"x.{rest}" if prefix == "final" else rest.partition("@")[0]
    return column_unit(column, task_types)


def labelled(name: str, unit: str) -> str:
    """``name [unit]``, or the name alone when the unit is unknown."""
    return f"{name} [{unit}]" if unit else name
