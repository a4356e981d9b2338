"""Attitude tasks: keep the vehicle horizontal, align its x axis to a target."""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.geometry import reduced_versor_lemma, skew
from uvms_mission.tasks.task import Activation, Task, TaskState, vehicle_block

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics

_UP = np.array([0.0, 0.0, 1.0])
_X_AXIS = np.array([1.0, 0.0, 0.0])
_HORIZONTAL = np.diag([1.0, 1.0, 0.0])


def _unit_axis(rho: np.ndarray) -> tuple[float, np.ndarray]:
    angle = float(np.linalg.norm(rho))
    return angle, (rho / angle if angle > 0.0 else np.zeros(3))


class HorizontalAttitudeTask(Task):
    """Keep the vehicle z axis vertical.

    ``phi`` = rotation vector taking the world vertical onto ``z_v``, in ``<v>``; the control variable
    is the tilt ``theta = |phi|`` [rad], ``J = [0, 0, n^T]`` with ``n = phi / theta``, and
    ``xdot_ref = -gain theta``. Usually an upper bound (e.g. 0.1 rad with a 0.075 rad buffer).
    """

    type_name: ClassVar[str] = "horizontal_attitude"
    summary: ClassVar[str] = "tilt of the vehicle z axis from the vertical (1 row)"
    rows = 1

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        tilt, axis = _unit_axis(reduced_versor_lemma(kinematics.vRw @ _UP, _UP))
        J = vehicle_block(1, angular=axis, joints=kinematics.robot.joint_count)
        return TaskState(J, self.saturated(np.array([-self.gain * tilt])), self.activation.diagonal(tilt, 1), tilt)


class AlignmentTask(Task):
    """Point the vehicle x axis at a world point, in the horizontal plane.

    ``b = vRw P (target - o_v)`` with ``P = diag(1, 1, 0)``; ``theta`` = angle between ``x_v`` and
    ``b``, ``n`` its unit axis; ``J = n^T [0, -[b]x vRw P wRv / |b|^2, -I]`` (``dofs: rotation``
    keeps only the angular block, ``translation`` only the linear one); ``xdot_ref = -gain theta``.
    """

    type_name: ClassVar[str] = "alignment"
    summary: ClassVar[str] = "vehicle x axis towards a point, horizontally (1 row)"
    rows = 1

    def __init__(
        self,
        *,
        target: ArrayLike,
        gain: float,
        dofs: Literal["both", "rotation", "translation"] = "both",
        max_speed: float | None = None,
        activation: Activation | None = None,
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.target = np.asarray(target, dtype=np.float64)
        self.dofs = dofs

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        b = kinematics.vRw @ (_HORIZONTAL @ (self.target - kinematics.position_vehicle_in_world))
        b_norm_sq = float(b @ b)
        joints = kinematics.robot.joint_count
        if b_norm_sq < 1e-12:
            # Right above the target: no horizontal direction to align to.
            return TaskState(np.zeros((1, joints + 6)), np.zeros(1), np.zeros(1), 0.0)
        angle, axis = _unit_axis(reduced_versor_lemma(_X_AXIS, b / np.sqrt(b_norm_sq)))
        linear = axis @ (-skew(b) @ kinematics.vRw @ _HORIZONTAL @ kinematics.wRv) / b_norm_sq
        angular = -axis
        J = vehicle_block(
            1,
            linear=None if self.dofs == "rotation" else linear,
            angular=None if self.dofs == "translation" else angular,
            joints=joints,
        )
        return TaskState(J, self.saturated(np.array([-self.gain * angle])), self.activation.diagonal(angle, 1), angle)
