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
from numpy.typing import ArrayLike

from uvms_mission.geometry import norm3, rotation_from_rpy, rpy_from_rotation, versor_lemma
from uvms_mission.jit import kernel
from uvms_mission.tasks.parameters import Vector3, parameter
from uvms_mission.tasks.task import (
    NO_INTEGERS,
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
class VehicleOrientationParameters:
    """Parameters of ``vehicle_orientation``."""

    target: Vector3 = parameter("roll, pitch, yaw of the target orientation in the world [rad]")


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = wRg (9, row by row)."""
    n = snapshot.q.size
    rho = versor_lemma(snapshot.wRv, parameters.reshape((3, 3)))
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

    def __init__(
        self, *, wRg: ArrayLike, gain: float = 0.5, max_speed: float | None = None, activation: Activation | None = None
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        rotation = np.array(wRg, dtype=np.float64)
        if rotation.shape != (3, 3) or not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9):
            raise TaskArgumentError(f"wRg must be a 3x3 rotation matrix, got shape {rotation.shape}")
        self.wRg = rotation

    @classmethod
    def build(cls, parameters: VehicleOrientationParameters, common: CommonParameters, context: BuildContext) -> Task:
        """See :meth:`Task.build`."""
        roll, pitch, yaw = vector(parameters.target, 3, "target")
        return cls(wRg=rotation_from_rpy(roll, pitch, yaw), **cls.common_arguments(common))

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(wRg=rotation_from_rpy(0.2, -0.1, 1.0), gain=0.5)

    def pack(self) -> tuple[FloatArray, IntArray]:
        """See :meth:`Task.pack`."""
        return np.ascontiguousarray(self.wRg.ravel()), NO_INTEGERS

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """``wRv`` (3x3)."""
        return np.array(kinematics.wRv)

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        return {"target_rpy": rpy_from_rotation(self.wRg).tolist()}
