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
from numpy.typing import ArrayLike

from uvms_mission.geometry import norm3
from uvms_mission.jit import kernel
from uvms_mission.tasks.parameters import JointNumbers, parameter
from uvms_mission.tasks.task import (
    Activation,
    BuildContext,
    CommonParameters,
    FloatArray,
    IntArray,
    Task,
    TaskArgumentError,
    vector,
)

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics, Snapshot
    from uvms_mission.robot import Robot


@dataclass(frozen=True)
class PreferredShapeParameters:
    """Parameters of ``preferred_shape``."""

    joints: JointNumbers = parameter("1-based joint numbers")
    shape: list[float] = parameter("preferred positions of those joints [rad]")


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = shape, ``integers`` = joint indices (0-based)."""
    rows = integers.size
    deviation = np.empty(rows)
    for row in range(rows):
        joint = integers[row]
        J[row, joint] = 1.0
        deviation[row] = snapshot.q[joint] - parameters[row]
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

    def __init__(
        self,
        *,
        joints: ArrayLike,
        shape: ArrayLike,
        gain: float = 0.5,
        max_speed: float | None = None,
        activation: Activation | None = None,
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        indices = np.array(joints, dtype=np.int64)  # 0-based
        if indices.ndim != 1 or indices.size == 0 or np.any(indices < 0) or len(set(indices.tolist())) != indices.size:
            raise TaskArgumentError(f"joints must be distinct 0-based joint indices, got {np.asarray(joints).tolist()}")
        self.joints = indices
        self.shape = vector(shape, indices.size, "shape")  # [rad]
        self.rows = int(indices.size)

    @classmethod
    def build(cls, parameters: PreferredShapeParameters, common: CommonParameters, context: BuildContext) -> Task:
        """See :meth:`Task.build`."""
        count = context.robot.joint_count
        too_big = [joint for joint in parameters.joints if joint > count]
        if too_big:
            context.problem("joints", f"joint {too_big[0]} does not exist; the robot has joints 1..{count}")
        if len(parameters.joints) != len(parameters.shape):
            context.problem(
                "shape", f"joints has {len(parameters.joints)} entries but shape has {len(parameters.shape)}"
            )
        if len(set(parameters.joints)) != len(parameters.joints):
            context.problem("joints", "a joint appears twice in joints")
        if (
            too_big
            or len(parameters.joints) != len(parameters.shape)
            or len(set(parameters.joints)) != len(parameters.joints)
        ):
            return cls(joints=[0], shape=[0.0], **cls.common_arguments(common))
        joints = [joint - 1 for joint in parameters.joints]
        return cls(joints=joints, shape=parameters.shape, **cls.common_arguments(common))

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(joints=[0, 1, 2, 3], shape=[0.0, 1.2, 0.0, -1.2], gain=0.5)

    def pack(self) -> tuple[FloatArray, IntArray]:
        """See :meth:`Task.pack`."""
        return self.shape, self.joints

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The chosen joints ``q_j`` [rad]."""
        return np.array(kinematics.state.q[self.joints])

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        return {"joints": [int(j) + 1 for j in self.joints], "shape": self.shape.tolist()}
