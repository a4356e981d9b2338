"""``tool_orientation``: turn the tool to a goal orientation.

The goal frame ``wTg`` is seen from the vehicle, ``vTg = (wTv)^-1 wTg``; the error is the rotation
vector ``ang`` taking the tool frame onto the goal frame, in ``<v>`` (versor lemma) [rad].
Jacobian: the angular rows of the tool Jacobian ``Jt`` (rows ``[omega_t; v_t]`` in ``<v>``).
Reference ``gain ang``; value ``|ang|`` [rad].
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from uvms_mission.jit import kernel
from uvms_mission.kinematics import NEEDS_TOOL_JACOBIAN
from uvms_mission.tasks.task import (
    NO_INTEGERS,
    Activation,
    BuildContext,
    CommonParameters,
    FloatArray,
    IntArray,
    Task,
    transform_matrix,
)
from uvms_mission.tasks.tool_position import ToolGoalParameters, example_goal, goal_scene, measure_tool

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from uvms_mission.kinematics import Kinematics, Snapshot
    from uvms_mission.robot import Robot


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = wTg (16, row by row)."""
    s = snapshot
    return measure_tool(s.wTv, s.vTt, s.tool_jacobian, parameters.reshape((4, 4)), True, J, out, bounded)


class ToolOrientation(Task):
    """Tool orientation to a goal orientation (see the module docstring)."""

    name = "tool_orientation"
    summary = "tool orientation to a goal orientation (3 rows)"
    unit = "rad"
    Parameters = ToolGoalParameters
    needs = NEEDS_TOOL_JACOBIAN
    rate_frame = "vehicle"
    compiled = measure
    rows = 3

    def __init__(
        self, *, wTg: ArrayLike, gain: float = 0.5, max_speed: float | None = None, activation: Activation | None = None
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.wTg = transform_matrix(wTg, "wTg")

    @classmethod
    def build(cls, parameters: ToolGoalParameters, common: CommonParameters, context: BuildContext) -> Task:
        """See :meth:`Task.build`."""
        return cls(wTg=context.frame(parameters.goal, "goal"), **cls.common_arguments(common))

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(wTg=example_goal(), gain=0.5)

    def pack(self) -> tuple[FloatArray, IntArray]:
        """See :meth:`Task.pack`."""
        return np.ascontiguousarray(self.wTg.ravel()), NO_INTEGERS

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The tool orientation ``wRt`` (``J ydot`` is its angular rate, expressed in ``<v>``)."""
        return np.array(kinematics.wTt[:3, :3])

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        return goal_scene(self.wTg)
