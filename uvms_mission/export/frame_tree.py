"""The frame tree of a UVMS state: world -> vehicle -> arm base -> every arm link -> tool, and the goals.

Every edge is the pose of a child frame in its parent (``parentTchild``, see docs/conventions.md):

- ``world -> vehicle``: ``wTv`` from the pose ``[x, y, z, roll, pitch, yaw]``;
- ``vehicle -> arm_base``: the mounting ``vTb`` (fixed);
- ``arm_base -> arm_link_1 -> ... -> arm_link_n``: one standard-DH link each,
  ``Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; ``arm_link_n`` is the end-effector ``<e>``;
- ``arm_link_n -> tool``: ``eTt`` (fixed);
- ``world -> goal/<task>`` and ``world -> target/<task>``: the tool goals and vehicle targets of the
  mission's tasks (fixed).

The links come from the robot model's own DH kernel (:func:`uvms_mission.robot.dh_arm_kinematics_into`)
applied to one link at a time, so the product of the chain is the model's ``wTt``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uvms_mission import robot as robot_model
from uvms_mission.geometry import rotation_from_rpy, transform

FloatArray = NDArray[np.float64]

WORLD = "world"
VEHICLE = "vehicle"
ARM_BASE = "arm_base"
TOOL = "tool"


def link_frame(index: int) -> str:
    """The name of the frame after arm link ``index`` (1-based; the last one is the end-effector)."""
    return f"arm_link_{index}"


@dataclass(frozen=True)
class Edge:
    """One transform of the tree: the pose of ``child`` in ``parent`` (4 x 4, [m])."""

    parent: str
    child: str
    matrix: FloatArray


def quaternion_from_rotation(R: ArrayLike) -> tuple[float, float, float, float]:
    """The unit quaternion ``(x, y, z, w)`` of a rotation matrix, ``w >= 0`` (Shepperd's method).

    The largest of the four candidates for the pivot keeps every division well conditioned.
    """
    m = np.asarray(R, dtype=np.float64)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        x, y, z, w = (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        x, y, z, w = 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        x, y, z, w = (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        x, y, z, w = (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s
    sign = -1.0 if w < 0.0 else 1.0
    norm = sign * math.sqrt(x * x + y * y + z * z + w * w)
    return float(x / norm), float(y / norm), float(z / norm), float(w / norm)


def pose_matrix(position: ArrayLike, rpy: ArrayLike) -> FloatArray:
    """``aTb`` from the origin of ``<b>`` in ``<a>`` [m] and its roll, pitch, yaw [rad]."""
    roll, pitch, yaw = (float(v) for v in np.asarray(rpy, dtype=np.float64))
    return transform(rotation_from_rpy(roll, pitch, yaw), np.ascontiguousarray(position, dtype=np.float64))


def goal_frames(tasks: list[dict[str, Any]]) -> dict[str, FloatArray]:
    """The fixed frames a run's tasks aim at, by name, from the scene's task entries.

    A tool goal (``goal_position``, ``goal_rpy``) is ``goal/<task>``; a vehicle position target
    (``target`` as a point, for ``vehicle_position``) is ``target/<task>``, with the world's axes.
    """
    frames: dict[str, FloatArray] = {}
    for task in tasks:
        if "goal_position" in task:
            frames[f"goal/{task['id']}"] = pose_matrix(task["goal_position"], task["goal_rpy"])
        elif task.get("type") == "vehicle_position" and isinstance(task.get("target"), list):
            frames[f"target/{task['id']}"] = pose_matrix(task["target"], (0.0, 0.0, 0.0))
    return frames


class FrameTree:
    """The transforms of the tree for any state of one robot."""

    def __init__(self, robot: robot_model.Robot, goals: dict[str, FloatArray] | None = None) -> None:
        """Prepare the fixed edges and the per-link DH parameters.

        Args:
            robot: the kinematic model (``scene.robot_from_description`` of a run's scene).
            goals: fixed frames in the world, by name (see :func:`goal_frames`).
        """
        self.robot = robot
        self.joint_count = robot.joint_count
        self._links = [
            (
                np.ascontiguousarray(robot.dh_d[i : i + 1], dtype=np.float64),
                np.ascontiguousarray(robot.dh_a[i : i + 1], dtype=np.float64),
                np.ascontiguousarray(robot.dh_alpha[i : i + 1], dtype=np.float64),
            )
            for i in range(self.joint_count)
        ]
        self._fixed_top = Edge(VEHICLE, ARM_BASE, np.asarray(robot.vTb, dtype=np.float64))
        self._fixed_tool = Edge(link_frame(self.joint_count), TOOL, np.asarray(robot.eTt, dtype=np.float64))
        self._goals = [Edge(WORLD, name, matrix) for name, matrix in (goals or {}).items()]
        self._work = (np.empty((6, 1)), np.empty((1, 6, 1)), np.empty((1, 3)), np.empty((1, 3)))

    @property
    def frames(self) -> list[str]:
        """Every frame of the tree, root first."""
        links = [link_frame(i + 1) for i in range(self.joint_count)]
        return [WORLD, VEHICLE, ARM_BASE, *links, TOOL, *(edge.child for edge in self._goals)]

    def link_transform(self, index: int, angle: float) -> FloatArray:
        """``{i-1}T{i}`` of link ``index`` (0-based) at joint angle ``angle`` [rad], by the model's DH kernel."""
        d, a, alpha = self._links[index]
        matrix = np.empty((4, 4))
        bJe, dJdq, axes, origins = self._work
        robot_model.dh_arm_kinematics_into(
            np.array([angle], dtype=np.float64), d, a, alpha, matrix, bJe, dJdq, axes, origins, False
        )
        return matrix

    def edges(self, q: ArrayLike, pose: ArrayLike) -> list[Edge]:
        """Every edge at joints ``q`` [rad] and vehicle pose ``pose`` [m, rad], parents before children."""
        q = np.asarray(q, dtype=np.float64)
        pose = np.asarray(pose, dtype=np.float64)
        edges = [Edge(WORLD, VEHICLE, pose_matrix(pose[:3], pose[3:])), self._fixed_top]
        parent = ARM_BASE
        for index in range(self.joint_count):
            child = link_frame(index + 1)
            edges.append(Edge(parent, child, self.link_transform(index, float(q[index]))))
            parent = child
        edges.append(self._fixed_tool)
        return edges + self._goals


def compose(edges: list[Edge], frame: str) -> FloatArray:
    """The pose of ``frame`` in the root of ``edges`` (the product of the transforms from the root down)."""
    by_child = {edge.child: edge for edge in edges}
    matrix = np.eye(4)
    while frame in by_child:
        edge = by_child[frame]
        matrix = edge.matrix @ matrix
        frame = edge.parent
    return matrix
