"""Vehicle tasks: waypoint position and orientation, null velocity, velocity tracking."""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.geometry import versor_lemma
from uvms_mission.tasks.task import Activation, FloatArray, Task, TaskState, vehicle_block

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics


class VehiclePositionTask(Task):
    """Drive the vehicle origin to a world point.

    ``x = o_v`` (world), ``J = [0, wRv, 0]``, ``xdot_ref = gain (target - o_v)``; value ``|target - o_v|``.
    As an inequality, an upper bound on the error norm (every row gets the same activation).
    """

    type_name: ClassVar[str] = "vehicle_position"
    summary: ClassVar[str] = "vehicle origin to a world point (3 rows)"
    rows = 3

    def __init__(
        self, *, target: ArrayLike, gain: float, max_speed: float | None = None, activation: Activation | None = None
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.target = np.asarray(target, dtype=np.float64)

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        error = self.target - kinematics.position_vehicle_in_world
        norm = float(np.linalg.norm(error))
        J = vehicle_block(3, linear=kinematics.wRv, joints=kinematics.robot.joint_count)
        return TaskState(J, self.saturated(self.gain * error), self.activation.diagonal(norm, 3), norm)


class VehicleOrientationTask(Task):
    """Turn the vehicle to a world orientation.

    ``rho`` = rotation vector taking ``<v>`` onto the target (world), ``J = [0, 0, wRv]`` (the world
    angular velocity), ``xdot_ref = gain rho``; value ``|rho|`` [rad].
    """

    type_name: ClassVar[str] = "vehicle_orientation"
    summary: ClassVar[str] = "vehicle attitude to a world orientation (3 rows)"
    rows = 3

    def __init__(
        self, *, wRg: ArrayLike, gain: float, max_speed: float | None = None, activation: Activation | None = None
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.wRg = np.asarray(wRg, dtype=np.float64)

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        rho = versor_lemma(kinematics.wRv, self.wRg)
        angle = float(np.linalg.norm(rho))
        J = vehicle_block(3, angular=kinematics.wRv, joints=kinematics.robot.joint_count)
        return TaskState(J, self.saturated(self.gain * rho), self.activation.diagonal(angle, 3), angle)


class VehicleNullVelocityTask(Task):
    """Command zero vehicle velocity: ``J = [0, I6]``, ``xdot_ref = 0``; value ``|nu_measured|``."""

    type_name: ClassVar[str] = "vehicle_null_velocity"
    summary: ClassVar[str] = "vehicle commanded velocity to zero (6 rows)"
    rows = 6

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        J = vehicle_block(6, joints=kinematics.robot.joint_count)
        J[:, kinematics.robot.joint_count :] = np.eye(6)
        value = float(np.linalg.norm(kinematics.state.measured_velocity))
        return TaskState(J, np.zeros(6), self.activation.diagonal(value, 6), value)


class VehicleVelocityTask(Task):
    """Track a body velocity: ``J = [0, I6]``, ``xdot_ref`` = a given ``nu`` or the measured one.

    With ``measured=True`` the reference is the vehicle velocity applied in the previous step
    (the top task of the second TPIK in parallel coordination). Value: ``|nu_measured - nu_ref|``.
    """

    type_name: ClassVar[str] = "vehicle_velocity"
    summary: ClassVar[str] = "vehicle body velocity to a given or the measured velocity (6 rows)"
    rows = 6

    def __init__(
        self,
        *,
        velocity: ArrayLike | None = None,
        measured: bool = False,
        gain: float = 1.0,
        max_speed: float | None = None,
        activation: Activation | None = None,
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.velocity: FloatArray = np.zeros(6) if velocity is None else np.asarray(velocity, dtype=np.float64)
        self.measured = measured

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        J = vehicle_block(6, joints=kinematics.robot.joint_count)
        J[:, kinematics.robot.joint_count :] = np.eye(6)
        measured = kinematics.state.measured_velocity
        reference = measured.copy() if self.measured else self.velocity
        value = float(np.linalg.norm(measured - reference))
        return TaskState(J, self.saturated(reference), self.activation.diagonal(value, 6), value)
