"""``tool_orientation``: turn the tool to a goal orientation.

The goal frame ``wTg`` is seen from the vehicle, ``vTg = (wTv)^-1 wTg``; the error is the rotation
vector ``ang`` taking the tool frame onto the goal frame, in ``<v>`` (versor lemma) [rad].
Jacobian: the angular rows of the tool Jacobian ``Jt`` (rows ``[omega_t; v_t]`` in ``<v>``).
Reference ``gain ang``; value ``|ang|`` [rad].
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.tasks.forms import floats_of
from uvms_mission.tasks.task import FloatArray, IntArray
from uvms_mission.tasks.tool_position import SLOTS, ToolGoalTask, measure_tool

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = wTg (16, row by row)."""
    s = snapshot
    wTg = floats_of(parameters, SLOTS.goal, s.q.size, 3).reshape((4, 4))
    return measure_tool(s.wTv, s.vTt, s.tool_jacobian, wTg, True, J, out, bounded)


class ToolOrientation(ToolGoalTask):
    """Tool orientation to a goal orientation (see the module docstring)."""

    name = "tool_orientation"
    summary = "tool orientation to a goal orientation (3 rows)"
    unit = "rad"
    compiled = measure

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The tool orientation ``wRt`` (``J ydot`` is its angular rate, expressed in ``<v>``)."""
        return np.array(kinematics.wTt[:3, :3])
