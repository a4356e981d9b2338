"""The frame tree of a UVMS state: world -> vehicle -> arm base -> every arm link -> tool, and the goals.

Every edge is the pose of a child frame in its parent (``parentTchild``, see docs/conventions.md):

- ``world -> vehicle``: ``wTv`` from the pose ``[x, y, z, roll, pitch, yaw]``;
- ``vehicle -> arm_base``: the mounting ``vTb`` (fixed);
- ``arm_base -> arm_link_1 -> ... -> arm_link_n``: one standard-DH link each,
  ``Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; ``arm_link_n`` is the end-effector ``<e>``;
- ``arm_link_n -> tool``: ``eTt`` (fixed);
- ``world -> goal/<task>`` and ``world -> target/<task>``: the tool goals and vehicle targets of the
  mission's tasks (fixed).

Each link is ``Rz(q_i)`` times the robot model's own DH link at ``q_i = 0``
(:meth:`uvms_mission.models.robot.Robot.arm_kinematics` of that link alone), so the product of the chain
is the model's ``wTt``; many states are computed at once (a recorded run's every row).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.base.arrays import FloatArray
from uvms_mission.math.geometry import rotation_from_rpy, transform
from uvms_mission.models import robot as robot_model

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


def quaternions_from_rotations(R: ArrayLike) -> FloatArray:
    """The unit quaternions ``(x, y, z, w)`` of rotation matrices (``... x 3 x 3``), ``w >= 0`` (Shepperd's method).

    For each matrix the largest of the four candidates is the pivot, which keeps every division
    well conditioned (half turns included).
    """
    m = np.asarray(R, dtype=np.float64)
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    candidates = np.stack([1.0 + m00 - m11 - m22, 1.0 - m00 + m11 - m22, 1.0 - m00 - m11 + m22, 1.0 + m00 + m11 + m22])
    pivot = np.argmax(candidates, axis=0)
    s = 2.0 * np.sqrt(np.maximum(np.take_along_axis(candidates, pivot[np.newaxis], axis=0)[0], 1e-300))
    zy, yz = m[..., 2, 1], m[..., 1, 2]
    xz, zx = m[..., 0, 2], m[..., 2, 0]
    yx, xy = m[..., 1, 0], m[..., 0, 1]
    by_pivot = [
        (0.25 * s, (xy + yx) / s, (xz + zx) / s, (zy - yz) / s),  # x largest
        ((xy + yx) / s, 0.25 * s, (yz + zy) / s, (xz - zx) / s),  # y largest
        ((xz + zx) / s, (yz + zy) / s, 0.25 * s, (yx - xy) / s),  # z largest
        ((zy - yz) / s, (xz - zx) / s, (yx - xy) / s, 0.25 * s),  # w largest
    ]
    q = np.zeros((*m.shape[:-2], 4))
    for index, components in enumerate(by_pivot):
        chosen = pivot == index
        q[chosen] = np.stack(components, axis=-1)[chosen]
    q *= np.where(q[..., 3:] < 0.0, -1.0, 1.0)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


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
    """The transforms of the tree for any state of one robot.

    A link's transform is ``Rz(q_i) C_i`` with ``C_i = Tz(d_i) Tx(a_i) Rx(alpha_i)`` the model's DH
    link at ``q_i = 0``, so many states are computed at once.

    Attributes:
        names: ``(parent, child)`` of every edge, parents before children.
    """

    def __init__(self, robot: robot_model.Robot, goals: dict[str, FloatArray] | None = None) -> None:
        """Prepare the fixed edges and each link's fixed part.

        Args:
            robot: the kinematic model (``scene.robot_from_description`` of a run's scene).
            goals: fixed frames in the world, by name (see :func:`goal_frames`).
        """
        self.robot = robot
        self.joint_count = robot.joint_count
        links = [link_frame(i + 1) for i in range(self.joint_count)]
        goals = goals or {}
        self.names = [(WORLD, VEHICLE), (VEHICLE, ARM_BASE)]
        self.names += list(zip([ARM_BASE, *links[:-1]], links, strict=True))
        self.names += [(links[-1], TOOL), *((WORLD, name) for name in goals)]
        self._link_parts = np.array([self._link_at_zero(i) for i in range(self.joint_count)])
        self._fixed_after_arm = [np.asarray(robot.eTt, dtype=np.float64), *goals.values()]

    @property
    def frames(self) -> list[str]:
        """Every frame of the tree, root first."""
        return [WORLD, *(child for _, child in self.names)]

    def _link_at_zero(self, index: int) -> FloatArray:
        """``C_i``: the model's forward kinematics of link ``index`` alone, at ``q_i = 0``."""
        one = slice(index, index + 1)
        link = replace(
            self.robot,
            dh_d=self.robot.dh_d[one],
            dh_a=self.robot.dh_a[one],
            dh_alpha=self.robot.dh_alpha[one],
            joint_min=self.robot.joint_min[one],
            joint_max=self.robot.joint_max[one],
            q0=self.robot.q0[one],
            velocity_limits=robot_model.VelocityLimits(),
        )
        return link.arm_kinematics(np.zeros(1))[0]

    def matrices(self, q: ArrayLike, poses: ArrayLike) -> FloatArray:
        """The transform of every edge (in :attr:`names` order) for many states.

        Args:
            q: joint angles [rad], one row per state (``N x n``).
            poses: vehicle poses ``[x, y, z, roll, pitch, yaw]`` [m, rad], one row per state (``N x 6``).

        Returns:
            ``N x edges x 4 x 4``.
        """
        q = np.atleast_2d(np.asarray(q, dtype=np.float64))
        poses = np.atleast_2d(np.asarray(poses, dtype=np.float64))
        states = len(q)
        out = np.empty((states, len(self.names), 4, 4))
        out[:, 0, 3] = (0.0, 0.0, 0.0, 1.0)
        out[:, 0, :3, 3] = poses[:, :3]
        out[:, 0, :3, :3] = [rotation_from_rpy(roll, pitch, yaw) for roll, pitch, yaw in poses[:, 3:].tolist()]
        out[:, 1] = self.robot.vTb
        cos, sin = np.cos(q), np.sin(q)
        for index, part in enumerate(self._link_parts):
            c, s = cos[:, index, np.newaxis], sin[:, index, np.newaxis]
            link = out[:, 2 + index]
            link[:, 0] = c * part[0] - s * part[1]  # Rz(q) C: rows 0 and 1 turn, rows 2 and 3 stay
            link[:, 1] = s * part[0] + c * part[1]
            link[:, 2:] = part[2:]
        out[:, 2 + self.joint_count :] = self._fixed_after_arm
        return out

    def edges(self, q: ArrayLike, pose: ArrayLike) -> list[Edge]:
        """Every edge at joints ``q`` [rad] and vehicle pose ``pose`` [m, rad], parents before children."""
        matrices = self.matrices(
            np.asarray(q, dtype=np.float64)[np.newaxis], np.asarray(pose, dtype=np.float64)[np.newaxis]
        )[0]
        return [Edge(parent, child, matrix) for (parent, child), matrix in zip(self.names, matrices, strict=True)]


def compose(edges: list[Edge], frame: str) -> FloatArray:
    """The pose of ``frame`` in the root of ``edges`` (the product of the transforms from the root down)."""
    by_child = {edge.child: edge for edge in edges}
    matrix = np.eye(4)
    while frame in by_child:
        edge = by_child[frame]
        matrix = edge.matrix @ matrix
        frame = edge.parent
    return matrix
