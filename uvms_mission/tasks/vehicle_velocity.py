"""``vehicle_velocity``: track a body velocity.

The controlled quantity is the commanded body velocity ``nu = [v, omega]`` itself:
``J = [0, I6]``; the reference is a given ``velocity`` or, with ``velocity: measured``, the vehicle
velocity applied in the previous step (command plus current): pinned on top of a second TPIK,
it makes the arm plan for the vehicle motion that actually happens (parallel coordination).
No gain; ``max_speed`` saturates the reference. Value: ``|nu_measured - nu_ref|``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.geometry import norm3
from uvms_mission.jit import kernel
from uvms_mission.tasks.parameters import Vector6, parameter
from uvms_mission.tasks.task import (
    REFERENCE_FIELDS,
    Activation,
    BuildContext,
    CommonParameters,
    FloatArray,
    IntArray,
    Task,
    vector,
)
from uvms_mission.tasks.vehicle_null_velocity import vehicle_rows

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics, Snapshot
    from uvms_mission.robot import Robot


@dataclass(frozen=True)
class VehicleVelocityParameters:
    """Parameters of ``vehicle_velocity``."""

    velocity: Vector6 | Literal["measured"] = parameter(
        "[v, omega] in <v> [m/s, rad/s], or 'measured' (the velocity applied in the previous step)", "measured"
    )


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = velocity (6), ``integers`` = [measured]."""
    vehicle_rows(J)
    measured = snapshot.measured_velocity
    for i in range(6):
        out[i] = measured[i] if integers[0] else parameters[i]
    value = norm3(measured - out)
    bounded[:] = value
    return value, True


class VehicleVelocity(Task):
    """Vehicle body velocity to a given or the measured velocity (see the module docstring)."""

    name = "vehicle_velocity"
    summary = "vehicle body velocity to a given or the measured velocity (6 rows)"
    unit = "m/s, rad/s"
    Parameters = VehicleVelocityParameters
    kinds = ("equality",)
    uses_gain = False
    common_fields = REFERENCE_FIELDS
    rate_frame = "velocity"
    compiled = measure
    rows = 6

    def __init__(
        self,
        *,
        velocity: ArrayLike | None = None,
        measured: bool = False,
        max_speed: float | None = None,
        activation: Activation | None = None,
    ) -> None:
        super().__init__(gain=0.0, max_speed=max_speed, activation=activation)
        self.velocity = np.zeros(6) if velocity is None else vector(velocity, 6, "velocity")  # [m/s, rad/s]
        self.measured = bool(measured)

    @classmethod
    def build(cls, parameters: VehicleVelocityParameters, common: CommonParameters, context: BuildContext) -> Task:
        """See :meth:`Task.build`."""
        measured = parameters.velocity == "measured"
        velocity = None if measured else parameters.velocity
        return cls(velocity=velocity, measured=measured, **cls.common_arguments(common))

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(velocity=[0.2, -0.1, 0.05, 0.0, 0.01, -0.02])

    def pack(self) -> tuple[FloatArray, IntArray]:
        """See :meth:`Task.pack`."""
        return self.velocity, np.array([int(self.measured)], dtype=np.int64)

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """Not a function of the pose: ``J ydot`` is the commanded velocity (``rate_frame`` velocity)."""
        return np.array(kinematics.state.measured_velocity)

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        return {"velocity": "measured" if self.measured else self.velocity.tolist()}
