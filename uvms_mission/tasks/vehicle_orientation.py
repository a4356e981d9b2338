"""``vehicle_orientation``: turn the vehicle to a world orientation.

Control variable: the vehicle orientation ``wRv``; error ``rho``, the rotation vector taking
``<v>`` onto the target orientation ``wRg``, in ``<w>`` (versor lemma) [rad].
Jacobian ``J = [0, 0, wRv]``: the world angular velocity from the body rate ``omega``.
Reference ``gain rho``; value ``|rho|`` [rad] (the angle still to turn).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from typing_extensions import override

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import norm3, rotation_from_rpy, rpy_from_rotation, versor_lemma
from uvms_mission.tasks.forms import FloatVector, Size, floats_of, slots
from uvms_mission.tasks.parameters import Vector3, parameter
from uvms_mission.tasks.task import (
    FloatArray,
    IntArray,
    Task,
)

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot
    from uvms_mission.models.robot import Robot


class RotationFromRpy(FloatVector):
    """Roll, pitch and yaw [rad], packed as the rotation matrix ``wRg`` they give (row by row)."""

    def __init__(self) -> None:
        super().__init__(3)
        self.floats = Size(9)

    @override
    def pack(self, value: FloatArray) -> FloatArray:
        roll, pitch, yaw = value
        return np.ascontiguousarray(rotation_from_rpy(roll, pitch, yaw).ravel())


@dataclass(frozen=True)
class VehicleOrientationParameters:
    """Parameters of ``vehicle_orientation``."""

    target: Vector3 = parameter("roll, pitch, yaw of the target orientation in the world [rad]", form=RotationFromRpy())


SLOTS = slots(VehicleOrientationParameters)


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = wRg (9, row by row)."""
    n = snapshot.q.size
    rho = versor_lemma(snapshot.wRv, floats_of(parameters, SLOTS.target, n, 3).reshape((3, 3)))
    for i in range(3):
        out[i] = rho[i]
        for j in range(3):
            J[i, n + 3 + j] = snapshot.wRv[i, j]
    value = norm3(rho)
    bounded[:] = value
    return value, True


class VehicleOrientation(Task):
    """Vehicle attitude to a world orientation (see the module docstring)."""

    name = "vehicle_orientation"
    summary = "vehicle attitude to a world orientation (3 rows)"
    unit = "rad"
    Parameters = VehicleOrientationParameters
    compiled = measure
    rows = 3

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(target=[0.2, -0.1, 1.0])

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """``wRv`` (3x3)."""
        return np.array(kinematics.wRv)

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        roll, pitch, yaw = self.target
        return {"target_rpy": rpy_from_rotation(rotation_from_rpy(roll, pitch, yaw)).tolist()}
