"""The scene of a run as plain data (``scene.json``): what figures and the replay need to draw.

A run directory is meant to be understood without the mission's robot and site files: this file
holds the robot's arm model and mounting, the seafloor sampled around the trajectory, the objects
and named points, every task's bounds and targets, and the phases with their tasks.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from uvms_mission.models.robot import Robot
from uvms_mission.simulation.plan import Plan
from uvms_mission.simulation.run_result import RunResult
from uvms_mission.tasks.task import Task

SCENE_FORMAT = 1
SEAFLOOR_MARGIN = 4.0  # [m] sampled around the trajectory
SEAFLOOR_SAMPLES = 41  # per side


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.floating | np.integer):
        return value.item()
    return value


def robot_description(robot: Robot) -> dict[str, Any]:
    """The robot fields the replay and the figures use."""
    return {
        "name": robot.name,
        "dh_d": robot.dh_d.tolist(),
        "dh_a": robot.dh_a.tolist(),
        "dh_alpha": robot.dh_alpha.tolist(),
        "joint_min": robot.joint_min.tolist(),
        "joint_max": robot.joint_max.tolist(),
        "vTb": robot.vTb.tolist(),
        "eTt": robot.eTt.tolist(),
        "altitude_range": robot.altitude_range,
    }


def robot_from_description(data: dict[str, Any]) -> Robot:
    """Rebuild the kinematic model from :func:`robot_description` (for forward kinematics)."""
    joints = len(data["dh_d"])
    return Robot(
        name=data["name"],
        dh_d=np.array(data["dh_d"]),
        dh_a=np.array(data["dh_a"]),
        dh_alpha=np.array(data["dh_alpha"]),
        joint_min=np.array(data["joint_min"]),
        joint_max=np.array(data["joint_max"]),
        q0=np.zeros(joints),
        vTb=np.array(data["vTb"]),
        eTt=np.array(data["eTt"]),
        altitude_range=data.get("altitude_range"),
    )


def _task_description(task_id: str, task: Task) -> dict[str, Any]:
    """A task's scene entry: its type, unit and bounds, and what its declaration says drawings need."""
    activation = task.activation
    return {
        "id": task_id,
        "type": task.name,
        "unit": task.unit,
        "kind": activation.kind,
        "minimum": _plain(activation.lower),
        "maximum": _plain(activation.upper),
        "buffer": _plain(activation.buffer),
        **task.scene(),
    }


def _seafloor_grid(plan: Plan, result: RunResult) -> dict[str, Any]:
    x, y = result.column("x"), result.column("y")
    points = [p[:2] for p in plan.environment.points.values()]
    xs = np.concatenate([x, [p[0] for p in points]]) if points else x
    ys = np.concatenate([y, [p[1] for p in points]]) if points else y
    # A square window keeps the replay's aspect ratio honest.
    half = 0.5 * float(max(np.ptp(x), np.ptp(y))) + SEAFLOOR_MARGIN
    centre_x, centre_y = 0.5 * (x.min() + x.max()), 0.5 * (y.min() + y.max())
    half = max(half, float(np.max(np.abs(xs - centre_x))) + 1.0, float(np.max(np.abs(ys - centre_y))) + 1.0)
    grid_x = np.linspace(centre_x - half, centre_x + half, SEAFLOOR_SAMPLES)
    grid_y = np.linspace(centre_y - half, centre_y + half, SEAFLOOR_SAMPLES)
    x_list, y_list = grid_x.tolist(), grid_y.tolist()
    return {"x": x_list, "y": y_list, "z": plan.environment.seafloor.heights_over(x_list, y_list)}


def scene_description(plan: Plan, result: RunResult) -> dict[str, Any]:
    """Everything a run's figures and replay draw besides ``results.csv``.

    Args:
        plan: the compiled mission.
        result: its run (the seafloor is sampled around the trajectory).

    Returns:
        A JSON-ready mapping (``scene.json``).
    """
    environment = plan.environment
    return {
        "format": SCENE_FORMAT,
        "mission": plan.name,
        "robot": robot_description(plan.robot),
        "environment": {
            "name": environment.name,
            "seafloor": _seafloor_grid(plan, result),
            "points": {name: point.tolist() for name, point in environment.points.items()},
            "objects": [
                {
                    "name": obj.name,
                    "shape": obj.shape,
                    "centre": obj.centre.tolist(),
                    "radius": obj.radius,
                    "axis": None if obj.axis is None else obj.axis.tolist(),
                    "length": obj.length,
                }
                for obj in environment.objects
            ],
        },
        "tasks": [_task_description(task_id, task) for task_id, task in zip(plan.task_ids, plan.tasks, strict=True)],
        "phases": [
            {
                "name": phase.name,
                "action": phase.action,
                "tasks": [t for t, on in zip(plan.task_ids, phase.members, strict=True) if on],
            }
            for phase in plan.phases
        ],
        "coordination": plan.coordination,
        "altitude_source": result.summary.get("altitude_source"),  # "site", "viewer", or None without a sensor
    }
