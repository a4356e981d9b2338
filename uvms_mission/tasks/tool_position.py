"""``tool_position``: bring the tool origin to a goal point.

The goal frame ``wTg`` (a site frame, or a position and roll-pitch-yaw) is seen from the vehicle,
``vTg = (wTv)^-1 wTg``; the error is the position part of the frame difference between the goal
and the tool, both in ``<v>``: ``lin = o_g - o_t`` [m]. Jacobian: the linear rows of the tool
Jacobian ``Jt`` (rows ``[omega_t; v_t]`` in ``<v>``, arm and vehicle columns: the vehicle moves the
tool too). Reference ``gain lin``; value ``|lin|`` [m].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import norm3, rpy_from_rotation, versor_lemma
from uvms_mission.models.kinematics import NEEDS_TOOL_JACOBIAN
from uvms_mission.tasks.forms import floats_of, slots
from uvms_mission.tasks.parameters import GoalRef, parameter
from uvms_mission.tasks.task import (
    FloatArray,
    IntArray,
    Task,
)

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot
    from uvms_mission.models.robot import Robot


@dataclass(frozen=True)
class ToolGoalParameters:
    """Parameters of the tool tasks."""

    goal: GoalRef = parameter("a site frame name, or {position, rpy} in the world")  # kept as wTg (4x4)


SLOTS = slots(ToolGoalParameters)


@kernel
def tool_error(wTv: FloatArray, vTt: FloatArray, wTg: FloatArray, angular: bool) -> FloatArray:
    """The angular (rotation vector) or linear part of the goal-minus-tool frame error, in ``<v>``.

    With ``vTg = (wTv)^-1 wTg``: its origin ``vRw (o_g - o_v)`` less the tool's, or the rotation
    vector taking ``vRt`` onto ``vRg = vRw wRg`` (only the part asked for is computed).
    """
    error = np.empty(3)
    if not angular:
        for i in range(3):
            total = 0.0
            for k in range(3):
                total += wTv[k, i] * (wTg[k, 3] - wTv[k, 3])
            error[i] = total - vTt[i, 3]
        return error
    vRg = np.empty((3, 3))
    vRt = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            total = 0.0
            for k in range(3):
                total += wTv[k, i] * wTg[k, j]
            vRg[i, j] = total
            vRt[i, j] = vTt[i, j]
    rotation = versor_lemma(vRg, vRt)
    for i in range(3):  # entry by entry: no broadcasting code to compile
        error[i] = -rotation[i]
    return error


@kernel
def measure_tool(
    wTv: FloatArray,
    vTt: FloatArray,
    tool_jacobian: FloatArray,
    wTg: FloatArray,
    angular: bool,
    J: FloatArray,
    out: FloatArray,
    bounded: FloatArray,
) -> tuple[float, bool]:
    """``J`` = the angular or the linear rows of ``Jt``; ``out`` the matching error (see the module docstring)."""
    error = tool_error(wTv, vTt, wTg, angular)
    first = 0 if angular else 3
    for i in range(3):
        out[i] = error[i]
        for j in range(J.shape[1]):
            J[i, j] = tool_jacobian[first + i, j]
    value = norm3(error)
    bounded[:] = value
    return value, True


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring."""
    s = snapshot
    wTg = floats_of(parameters, SLOTS.goal, s.q.size, 3).reshape((4, 4))
    return measure_tool(s.wTv, s.vTt, s.tool_jacobian, wTg, False, J, out, bounded)


class ToolGoalTask(Task):
    """What the tool tasks share: a goal frame ``wTg`` (the ``goal`` parameter) and its scene.

    A concrete type gives its name, unit, compiled measurement and control variable.
    """

    Parameters = ToolGoalParameters
    needs = NEEDS_TOOL_JACOBIAN
    rate_frame = "vehicle"
    rows = 3

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(goal=example_goal())

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        return goal_scene(self.goal)


class ToolPosition(ToolGoalTask):
    """Tool origin to a goal point (see the module docstring)."""

    name = "tool_position"
    summary = "tool origin to a goal point (3 rows)"
    unit = "m"
    compiled = measure

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The tool origin in ``<w>`` [m] (``J ydot`` is its rate, expressed in ``<v>``)."""
        return np.array(kinematics.wTt[:3, 3])


def goal_scene(wTg: FloatArray) -> dict[str, Any]:
    """The goal of a tool task for drawings: position and roll-pitch-yaw in the world."""
    return {"goal_position": wTg[:3, 3].tolist(), "goal_rpy": rpy_from_rotation(np.ascontiguousarray(wTg)).tolist()}


def example_goal() -> FloatArray:
    """A goal frame for the tool tasks' examples: 1 m left, 2 m ahead, tool pointing down."""
    goal = np.eye(4)
    goal[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
    goal[:3, 3] = [1.0, 2.0, -38.0]
    return goal
