"""``vehicle_position``: drive the vehicle origin to a world point.

Control variable: the vehicle origin ``o_v`` in ``<w>``; error ``e = target - o_v`` [m].
Jacobian ``J = [0, wRv, 0]``: the world velocity of ``o_v`` from the body velocity ``v``.
Reference ``gain e``; value ``|e|`` [m]. As an inequality, an upper bound on ``|e|`` (every row
gets the same activation): the vehicle only has to come within ``maximum`` of the target.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import norm3
from uvms_mission.tasks.forms import floats_of, slots
from uvms_mission.tasks.parameters import PointRef, parameter
from uvms_mission.tasks.task import (
    FloatArray,
    IntArray,
    Task,
)

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot
    from uvms_mission.models.robot import Robot


@dataclass(frozen=True)
class VehiclePositionParameters:
    """Parameters of ``vehicle_position``."""

    target: PointRef = parameter("world point [m]: coordinates or a site point name")


SLOTS = slots(VehiclePositionParameters)


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = target (3)."""
    n = snapshot.q.size
    target = floats_of(parameters, SLOTS.target, n, 3)
    for i in range(3):
        out[i] = target[i] - snapshot.position_vehicle_in_world[i]
        for j in range(3):
            J[i, n + j] = snapshot.wRv[i, j]
    value = norm3(out)
    bounded[:] = value
    return value, True


class VehiclePosition(Task):
    """Vehicle origin to a world point (see the module docstring)."""

    name = "vehicle_position"
    summary = "vehicle origin to a world point (3 rows)"
    unit = "m"
    Parameters = VehiclePositionParameters
    compiled = measure
    rows = 3

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(target=[3.0, -1.0, -36.0], gain=0.5)

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """``o_v`` in ``<w>`` [m]."""
        return np.array(kinematics.position_vehicle_in_world)
