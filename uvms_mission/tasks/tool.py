"""Tool tasks: bring the tool frame to a goal frame (position and orientation separately).

The errors are the frame difference between the goal and the tool, both in ``<v>``:
``(ang, lin) = cartesian_error(vTg, vTt)``; the Jacobians are the rows of the tool Jacobian ``Jt``
(rows ``[omega_t; v_t]`` in ``<v>``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.geometry import cartesian_error, invert_transform
from uvms_mission.tasks.task import Activation, Task, TaskState

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics


class _ToolTask(Task):
    rows = 3
    _angular: ClassVar[bool]

    def __init__(
        self, *, wTg: ArrayLike, gain: float, max_speed: float | None = None, activation: Activation | None = None
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.wTg = np.asarray(wTg, dtype=np.float64)

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        vTg = invert_transform(kinematics.wTv) @ self.wTg
        angular, linear = cartesian_error(vTg, kinematics.vTt)
        error = angular if self._angular else linear
        rows = slice(0, 3) if self._angular else slice(3, 6)
        norm = float(np.linalg.norm(error))
        return TaskState(
            kinematics.tool_jacobian[rows], self.saturated(self.gain * error), self.activation.diagonal(norm, 3), norm
        )


class ToolPositionTask(_ToolTask):
    """Tool origin to the goal origin: ``J`` = linear rows of ``Jt``, ``xdot_ref = gain lin`` (in ``<v>``)."""

    type_name: ClassVar[str] = "tool_position"
    summary: ClassVar[str] = "tool origin to a goal point (3 rows)"
    _angular = False


class ToolOrientationTask(_ToolTask):
    """Tool orientation to the goal's: ``J`` = angular rows of ``Jt``, ``xdot_ref = gain ang`` (in ``<v>``)."""

    type_name: ClassVar[str] = "tool_orientation"
    summary: ClassVar[str] = "tool orientation to a goal orientation (3 rows)"
    _angular = True
