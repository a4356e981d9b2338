"""``preferred_shape``: chosen arm joints towards preferred values.

Control variable: the chosen joints ``q_j``; ``J`` = their rows of ``[I, 0]``; reference
``gain (q_pref - q_j)``. As an inequality, an upper bound on ``|q_j - q_pref|`` per joint (a joint
may stray by ``maximum`` before it is pulled back). Value ``|q_j - q_pref|`` [rad]. Joints are
numbered from 1 in mission files.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import norm3
from uvms_mission.tasks.forms import floats_of, integers_of, slots
from uvms_mission.tasks.parameters import JointNumbers, parameter
from uvms_mission.tasks.task import (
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
class PreferredShapeParameters:
    """Parameters of ``preferred_shape``."""

    joints: JointNumbers = parameter("1-based joint numbers")
    shape: list[float] = parameter("preferred positions of those joints [rad]")


SLOTS = slots(PreferredShapeParameters)


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring."""
    rows = out.size
    joints = integers_of(integers, SLOTS.joints, snapshot.q.size, rows)  # 0-based
    shape = floats_of(parameters, SLOTS.shape, snapshot.q.size, rows)
    deviation = np.empty(rows)
    for row in range(rows):
        joint = joints[row]
        J[row, joint] = 1.0
        deviation[row] = snapshot.q[joint] - shape[row]
        out[row] = -deviation[row]
        bounded[row] = abs(deviation[row])
    return norm3(deviation), True


class PreferredShape(Task):
    """Chosen arm joints towards preferred values (see the module docstring)."""

    name = "preferred_shape"
    summary = "chosen arm joints towards preferred values (one row per joint)"
    unit = "rad"
    Parameters = PreferredShapeParameters
    compiled = measure

    @property
    def rows(self) -> int:  # type: ignore[override]
        """One per chosen joint."""
        return int(self.joints.size)

    def check(self) -> None:
        """As many preferred positions as joints."""
        if self.shape.size != self.joints.size:
            raise TaskArgumentError(f"joints has {self.joints.size} entries but shape has {self.shape.size}", "shape")

    @classmethod
    def resolve(cls, values: dict[str, Any], context: BuildContext) -> dict[str, Any] | None:
        """The joints must exist on the robot."""
        count = context.robot.joint_count
        too_big = [joint for joint in values["joints"] if joint > count]
        if too_big:
            context.problem("joints", f"joint {too_big[0]} does not exist; the robot has joints 1..{count}")
            return None
        return values

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(joints=[1, 2, 3, 4], shape=[0.0, 1.2, 0.0, -1.2])

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The chosen joints ``q_j`` [rad]."""
        return np.array(kinematics.state.q[self.joints - 1])
