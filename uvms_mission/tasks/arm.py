"""Arm tasks: joint limits, manipulability, preferred shape."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.tasks.task import Activation, Task, TaskState

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics


def _joint_rows(joints: Sequence[int], joint_count: int) -> np.ndarray:
    J = np.zeros((len(joints), joint_count + 6))
    J[np.arange(len(joints)), np.asarray(joints)] = 1.0
    return J


class JointLimitsTask(Task):
    """Keep every joint inside its limits (two-sided, per joint).

    ``x = q``, ``J = [I, 0]``, ``A_ii = bell_decreasing(q_i, min_i, min_i + buffer_i)
    + bell_increasing(q_i, max_i - buffer_i, max_i)``, ``xdot_ref = gain (q_mid - q)``.
    Value: the smallest margin to a limit [rad] (negative when a limit is violated).
    """

    type_name: ClassVar[str] = "joint_limits"
    summary: ClassVar[str] = "arm joints inside their limits (one row per joint, two-sided)"

    def __init__(
        self,
        *,
        joint_min: ArrayLike,
        joint_max: ArrayLike,
        buffer: ArrayLike,
        gain: float,
        max_speed: float | None = None,
    ) -> None:
        joint_min = np.asarray(joint_min, dtype=np.float64)
        joint_max = np.asarray(joint_max, dtype=np.float64)
        super().__init__(
            gain=gain,
            max_speed=max_speed,
            activation=Activation("two_sided", joint_min, joint_max, np.asarray(buffer, dtype=np.float64)),
        )
        self.joint_min, self.joint_max = joint_min, joint_max
        self.midpoint = 0.5 * (joint_min + joint_max)
        self.rows = int(joint_min.size)

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        q = kinematics.state.q
        margin = float(np.min(np.minimum(q - self.joint_min, self.joint_max - q)))
        J = _joint_rows(range(self.rows), kinematics.robot.joint_count)
        return TaskState(
            J, self.saturated(self.gain * (self.midpoint - q)), self.activation.diagonal(q, self.rows), margin
        )


class ManipulabilityTask(Task):
    """Keep the arm's manipulability ``mu = sqrt(det(bJe bJe^T))`` above a minimum (lower bound).

    ``J = [dmu/dq, 0]``, ``xdot_ref = gain (target - mu)``. Its level usually runs with
    ``(lambda, threshold) = (1e-6, 1e-4)``: the gradient is small.
    """

    type_name: ClassVar[str] = "manipulability"
    summary: ClassVar[str] = "arm manipulability above a minimum (1 row, lower bound)"
    rows = 1

    def __init__(self, *, target: float, gain: float, max_speed: float | None = None, activation: Activation) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.target = float(target)

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        mu, gradient = kinematics.manipulability
        J = np.zeros((1, kinematics.robot.joint_count + 6))
        J[0, : gradient.size] = gradient
        return TaskState(
            J, self.saturated(np.array([self.gain * (self.target - mu)])), self.activation.diagonal(mu, 1), mu
        )


class PreferredShapeTask(Task):
    """Chosen joints towards preferred values: ``J`` = their rows of ``[I, 0]``, ``xdot_ref = gain (q_pref - q_j)``.

    As an inequality, an upper bound on ``|q_j - q_pref|`` per joint. Value: ``|q_j - q_pref|``.
    """

    type_name: ClassVar[str] = "preferred_shape"
    summary: ClassVar[str] = "chosen arm joints towards preferred values (one row per joint)"

    def __init__(
        self,
        *,
        joints: Sequence[int],
        shape: ArrayLike,
        gain: float,
        max_speed: float | None = None,
        activation: Activation | None = None,
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.joints = np.asarray(joints, dtype=np.int64)  # 0-based
        self.shape = np.asarray(shape, dtype=np.float64)
        self.rows = int(self.joints.size)

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        deviation = kinematics.state.q[self.joints] - self.shape
        J = _joint_rows(list(self.joints), kinematics.robot.joint_count)
        activation = self.activation.diagonal(np.abs(deviation), self.rows)
        return TaskState(J, self.saturated(-self.gain * deviation), activation, float(np.linalg.norm(deviation)))
