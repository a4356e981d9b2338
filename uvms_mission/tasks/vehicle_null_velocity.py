"""``vehicle_null_velocity``: command zero vehicle velocity (hold the vehicle still).

The controlled quantity is the commanded body velocity ``nu = [v, omega]`` itself:
``J = [0, I6]``, reference ``0`` (no gain: there is no error to scale). Value: ``|nu_measured|``,
the speed actually applied in the previous step (with a current it is not zero even when the
command is). Used for fixed-base manipulation: on top of the arm tasks, the vehicle stays put.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import norm3
from uvms_mission.tasks.parameters import NoParameters
from uvms_mission.tasks.task import (
    FloatArray,
    IntArray,
    Task,
)

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot


@kernel
def vehicle_rows(J: FloatArray) -> None:
    """``J = [0, I6]``: the commanded body velocity."""
    n = J.shape[1] - 6
    for i in range(6):
        J[i, n + i] = 1.0


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring (``out`` stays the zero reference)."""
    vehicle_rows(J)
    value = norm3(snapshot.measured_velocity)
    bounded[:] = value
    return value, True


class VehicleNullVelocity(Task):
    """Vehicle commanded velocity to zero (see the module docstring)."""

    name = "vehicle_null_velocity"
    summary = "vehicle commanded velocity to zero (6 rows)"
    unit = "m/s, rad/s"
    Parameters = NoParameters
    kinds = ("equality",)
    uses_gain = False
    common_fields = ("description", "kind")
    rate_frame = "velocity"
    compiled = measure
    rows = 6

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """Not a function of the pose: ``J ydot`` is the commanded velocity (``rate_frame`` velocity)."""
        return np.array(kinematics.state.measured_velocity)
