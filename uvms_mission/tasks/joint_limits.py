"""``joint_limits``: keep every arm joint inside its limits (two-sided, one row per joint).

Control variable ``q``; ``J = [I, 0]``; activation per joint
``bell_decreasing(q_i, min_i, min_i + buffer_i) + bell_increasing(q_i, max_i - buffer_i, max_i)``:
a joint is left alone in the middle of its range and pushed back near either end; reference
``gain (q_mid - q)`` towards the middle. The limits are the robot's unless the mission gives its
own. Value: the smallest margin to a limit [rad], negative when a limit is violated.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.jit import kernel
from uvms_mission.tasks.parameters import NonNegative, parameter
from uvms_mission.tasks.task import (
    NO_INTEGERS,
    Activation,
    BuildContext,
    CommonParameters,
    FloatArray,
    IntArray,
    Task,
    TaskArgumentError,
)

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics, Snapshot
    from uvms_mission.robot import Robot


@dataclass(frozen=True)
class JointLimitsParameters:
    """Parameters of ``joint_limits``."""

    buffer: NonNegative | list[NonNegative] = parameter("[rad], one for every joint or one per joint", 0.1)
    joint_min: list[float] | None = parameter("lower limits [rad], one per joint; default: the robot's", None)
    joint_max: list[float] | None = parameter("upper limits [rad], one per joint; default: the robot's", None)


@kernel
def joint_margin(q: FloatArray, joint_min: FloatArray, joint_max: FloatArray) -> float:
    """The smallest margin of ``q`` to a limit [rad] (negative: violated)."""
    margin = np.inf
    for i in range(q.size):
        margin = min(margin, min(q[i] - joint_min[i], joint_max[i] - q[i]))
    return margin


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = q_mid, joint_min, joint_max (n each)."""
    q = snapshot.q
    n = q.size
    for i in range(n):
        J[i, i] = 1.0
        out[i] = parameters[i] - q[i]
        bounded[i] = q[i]
    return joint_margin(q, parameters[n : 2 * n], parameters[2 * n : 3 * n]), True


class JointLimits(Task):
    """Arm joints inside their limits (see the module docstring)."""

    name = "joint_limits"
    summary = "arm joints inside their limits (one row per joint, two-sided)"
    unit = "rad"
    Parameters = JointLimitsParameters
    kinds = ("two_sided",)
    defaults: ClassVar[Mapping[str, Any]] = {"kind": "two_sided"}
    common_fields = ("description", "gain", "max_speed", "kind")
    bounds_from_task = True
    compiled = measure

    def __init__(
        self,
        *,
        joint_min: ArrayLike,
        joint_max: ArrayLike,
        buffer: ArrayLike = 0.1,
        gain: float = 0.5,
        max_speed: float | None = None,
    ) -> None:
        low, high = np.array(joint_min, dtype=np.float64), np.array(joint_max, dtype=np.float64)
        if low.ndim != 1 or low.shape != high.shape or low.size == 0:
            raise TaskArgumentError(
                f"joint_min and joint_max must be vectors of one size, got {low.shape}, {high.shape}"
            )
        spread = np.broadcast_to(np.asarray(buffer, dtype=np.float64), low.shape) if np.ndim(buffer) == 0 else None
        if spread is None and np.shape(buffer) != low.shape:
            raise TaskArgumentError(f"buffer must be one value or one per joint ({low.size}), got {np.shape(buffer)}")
        super().__init__(
            gain=gain,
            max_speed=max_speed,
            activation=Activation("two_sided", low, high, np.asarray(buffer, dtype=np.float64)),
        )
        self.joint_min, self.joint_max = low, high  # [rad]
        self.buffer = np.asarray(buffer, dtype=np.float64)  # [rad]
        self.midpoint = 0.5 * (low + high)
        self.rows = int(low.size)

    @classmethod
    def build(cls, parameters: JointLimitsParameters, common: CommonParameters, context: BuildContext) -> Task:
        """See :meth:`Task.build`."""
        robot = context.robot
        joints = robot.joint_count
        limits = {}
        for name, default in (("joint_min", robot.joint_min), ("joint_max", robot.joint_max)):
            given = getattr(parameters, name)
            if given is not None and len(given) != joints:
                context.problem(name, f"has {len(given)} entries, the robot has {joints} joints")
            limits[name] = default if given is None or len(given) != joints else np.array(given)
        buffer = parameters.buffer
        if isinstance(buffer, list) and len(buffer) != joints:
            context.problem("buffer", f"has {len(buffer)} entries, the robot has {joints} joints")
            buffer = buffer[0] if buffer else 0.0
        if not np.all(limits["joint_min"] < limits["joint_max"]):
            context.problem("joint_min", "every joint_min must be below its joint_max")
            limits = {"joint_min": robot.joint_min, "joint_max": robot.joint_max}
        return cls(
            joint_min=limits["joint_min"], joint_max=limits["joint_max"], buffer=buffer, **cls.common_arguments(common)
        )

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(joint_min=robot.joint_min, joint_max=robot.joint_max, buffer=0.2, gain=0.5)

    def pack(self) -> tuple[FloatArray, IntArray]:
        """See :meth:`Task.pack`."""
        return np.concatenate([self.midpoint, self.joint_min, self.joint_max]), NO_INTEGERS

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """``q`` [rad]."""
        return np.array(kinematics.state.q)

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        return {"joint_min": self.joint_min.tolist(), "joint_max": self.joint_max.tolist()}
