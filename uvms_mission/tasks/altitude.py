"""Altitude tasks: keep a minimum altitude, regulate the altitude (landing).

Both read the altitude ``h`` of the snapshot (the ray along ``-z_v``) and use
``J = [0, (vRw k)^T, 0]``, the world vertical speed of the vehicle. Without a reading (no sensor,
or no hit within range) the task is inactive for that step and its value is NaN.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from uvms_mission.tasks.task import Activation, Task, TaskState, vehicle_block

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics

_UP = np.array([0.0, 0.0, 1.0])


def _altitude_state(
    kinematics: Kinematics, reference_of_altitude: float | None, activation: np.ndarray | None
) -> TaskState:
    J = vehicle_block(1, linear=kinematics.vRw @ _UP, joints=kinematics.robot.joint_count)
    if reference_of_altitude is None or activation is None:
        return TaskState(J, np.zeros(1), np.zeros(1), math.nan)
    return TaskState(J, np.array([reference_of_altitude]), activation, float(kinematics.altitude))  # type: ignore[arg-type]


class MinimumAltitudeTask(Task):
    """Stay at least ``minimum`` [m] above the seafloor (lower bound).

    ``A = bell_decreasing(h, minimum, minimum + buffer)``; ``xdot_ref = gain (minimum + buffer - h)``:
    the target is the top of the buffer, so the task never pushes down while it is active.
    """

    type_name: ClassVar[str] = "minimum_altitude"
    summary: ClassVar[str] = "altitude above a minimum (1 row, lower bound)"
    rows = 1

    def __init__(self, *, gain: float, max_speed: float | None = None, activation: Activation) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.top_of_buffer = float(activation.lower) + float(activation.buffer)  # type: ignore[arg-type]

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        h = kinematics.altitude
        if h is None:
            return _altitude_state(kinematics, None, None)
        reference = float(self.saturated(np.array([self.gain * (self.top_of_buffer - h)]))[0])
        return _altitude_state(kinematics, reference, self.activation.diagonal(h, 1))


class AltitudeTask(Task):
    """Regulate the altitude to ``target`` [m] (landing): ``xdot_ref = -gain (h - target)``."""

    type_name: ClassVar[str] = "altitude"
    summary: ClassVar[str] = "altitude to a target value, e.g. landing (1 row)"
    rows = 1

    def __init__(
        self, *, target: float, gain: float, max_speed: float | None = None, activation: Activation | None = None
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        self.target = float(target)

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """See the class docstring."""
        h = kinematics.altitude
        if h is None:
            return _altitude_state(kinematics, None, None)
        reference = float(self.saturated(np.array([-self.gain * (h - self.target)]))[0])
        return _altitude_state(kinematics, reference, self.activation.diagonal(h, 1))
