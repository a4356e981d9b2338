"""The per-step kinematics snapshot: everything the tasks read, computed once from the state.

Tasks never call the robot model themselves; the simulator builds one :class:`Kinematics` at the
top of each step and every task reads from it. Quantities only some tasks need (manipulability,
altitude) are computed on first use and then kept.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from uvms_mission.environment import Environment
from uvms_mission.geometry import rotation_from_rpy, transform
from uvms_mission.robot import Robot, _manipulability, tool_jacobian_from

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class State:
    """The simulated state.

    Attributes:
        q: arm joint positions [rad].
        pose: vehicle pose ``[x, y, z, roll, pitch, yaw]`` in the world [m, rad].
        measured_velocity: body velocity ``[v, omega]`` actually applied in the previous step
            (command + disturbance) [m/s, rad/s]: a perfect velocity sensor with one step of delay.
    """

    q: FloatArray
    pose: FloatArray
    measured_velocity: FloatArray


class Kinematics:
    """Transforms and Jacobians of one state.

    Attributes:
        robot: the robot model.
        environment: the scene (seafloor, named points).
        state: the state the snapshot was computed from.
        wTv: vehicle pose in the world; ``wRv``, ``vRw`` its rotation and the inverse.
        bTe: end-effector in the arm base; ``bJe`` its Jacobian, ``dJdq`` the derivatives.
        vTe: end-effector in the vehicle frame; ``vTt``: the tool; ``wTt``: the tool in the world.
    """

    def __init__(
        self,
        robot: Robot,
        environment: Environment,
        state: State,
        altitude_reading: Callable[[], float | None] | None = None,
    ) -> None:
        self._altitude_reading = altitude_reading
        self.robot = robot
        self.environment = environment
        self.state = state
        pose = state.pose
        self.wRv = rotation_from_rpy(pose[3], pose[4], pose[5])
        self.vRw = self.wRv.T
        self.wTv = transform(self.wRv, pose[:3])
        self.bTe, self.bJe, self.dJdq = robot.arm_kinematics(state.q)
        self.vTe = robot.vTb @ self.bTe
        self.vTt = self.vTe @ robot.eTt
        self.wTt = self.wTv @ self.vTt

    @property
    def position_vehicle_in_world(self) -> FloatArray:
        """Vehicle origin ``o_v`` in ``<w>`` [m]."""
        return self.state.pose[:3]

    @cached_property
    def tool_jacobian(self) -> FloatArray:
        """``Jt`` (6 x 13): tool ``[omega; v]`` w.r.t. the world, in ``<v>``."""
        return tool_jacobian_from(self.robot.vTb[:3, :3], self.vTe, self.vTt, self.bJe)

    @cached_property
    def manipulability(self) -> tuple[float, FloatArray]:
        """``(mu, dmu_dq)`` of the arm."""
        return _manipulability(self.bJe, self.dJdq)

    @cached_property
    def altitude(self) -> float | None:
        """Altitude [m]: vertical component of the ray along ``-z_v`` to the seafloor.

        ``None`` when the robot has no altitude sensor or the ray hits nothing within its range.
        With an ``altitude_reading`` (a live link that measures it), the reading replaces the ray.
        """
        if self.robot.altitude_range is None:
            return None
        if self._altitude_reading is not None:
            return self._altitude_reading()
        return self.environment.altitude(self.position_vehicle_in_world, -self.wRv[:, 2], self.robot.altitude_range)
