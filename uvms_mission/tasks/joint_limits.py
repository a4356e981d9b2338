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

from uvms_mission.base.jit import kernel
from uvms_mission.tasks.forms import FloatList, Unpacked, float_array, floats_of, slots
from uvms_mission.tasks.parameters import NonNegative, parameter
from uvms_mission.tasks.task import (
    Activation,
    BuildContext,
    FloatArray,
    IntArray,
    Task,
    TaskArgumentError,
)

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot
    from uvms_mission.models.robot import Robot


@dataclass(frozen=True)
class JointLimitsParameters:
    """Parameters of ``joint_limits``."""

    buffer: NonNegative | list[NonNegative] = parameter(
        "[rad], one for every joint or one per joint", 0.1, form=Unpacked()
    )
    joint_min: list[float] | None = parameter(
        "lower limits [rad], one per joint; default: the robot's", None, form=FloatList("joint")
    )
    joint_max: list[float] | None = parameter(
        "upper limits [rad], one per joint; default: the robot's", None, form=FloatList("joint")
    )


SLOTS = slots(JointLimitsParameters)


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
    """See the module docstring."""
    q = snapshot.q
    n = q.size
    joint_min = floats_of(parameters, SLOTS.joint_min, n, n)
    joint_max = floats_of(parameters, SLOTS.joint_max, n, n)
    for i in range(n):
        J[i, i] = 1.0
        out[i] = 0.5 * (joint_min[i] + joint_max[i]) - q[i]
        bounded[i] = q[i]
    return joint_margin(q, joint_min, joint_max), True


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

    @property
    def rows(self) -> int:  # type: ignore[override]
        """One per joint."""
        return int(self.joint_min.size)

    def check(self) -> None:
        """Limits of one size, lower below upper, a buffer per joint or one; the two-sided activation."""
        low, high = self.joint_min, self.joint_max
        if low is None or high is None:
            raise TaskArgumentError("joint_min and joint_max are needed (a mission gives the robot's)", "joint_min")
        if low.shape != high.shape:
            raise TaskArgumentError(
                f"joint_min and joint_max must be vectors of one size, got {low.shape}, {high.shape}", "joint_max"
            )
        if not np.all(low < high):
            raise TaskArgumentError("every joint_min must be below its joint_max", "joint_min")
        buffer = float_array(self.buffer, "buffer")
        if buffer.ndim != 0 and buffer.shape != low.shape:
            raise TaskArgumentError(
                f"buffer must be one value or one per joint ({low.size}), got {buffer.shape}", "buffer"
            )
        self.activation = Activation("two_sided", low, high, buffer)

    @classmethod
    def resolve(cls, values: dict[str, Any], context: BuildContext) -> dict[str, Any] | None:
        """Limits not given are the robot's; every list has one entry per joint."""
        robot = context.robot
        joints = robot.joint_count
        wrong = False
        for name, default in (("joint_min", robot.joint_min), ("joint_max", robot.joint_max)):
            given = values[name]
            if given is not None and len(given) != joints:
                context.problem(name, f"has {len(given)} entries, the robot has {joints} joints")
                wrong = True
            values[name] = default if given is None else given
        if isinstance(values["buffer"], list) and len(values["buffer"]) != joints:
            context.problem("buffer", f"has {len(values['buffer'])} entries, the robot has {joints} joints")
            wrong = True
        return None if wrong else values

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(joint_min=robot.joint_min, joint_max=robot.joint_max, buffer=0.2)

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """``q`` [rad]."""
        return np.array(kinematics.state.q)

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        return {"joint_min": self.joint_min.tolist(), "joint_max": self.joint_max.tolist()}
