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
from typing_extensions import override

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import norm3
from uvms_mission.tasks.forms import Form, Size, floats_of, slots
from uvms_mission.tasks.parameters import Vector6, parameter
from uvms_mission.tasks.task import (
    REFERENCE_FIELDS,
    FloatArray,
    IntArray,
    Task,
    TaskArgumentError,
    vector,
)
from uvms_mission.tasks.vehicle_null_velocity import vehicle_rows

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot
    from uvms_mission.models.robot import Robot


class VelocityOrMeasured(Form):
    """Six velocities, or ``"measured"``: packed as the 6 (zeros for measured) and a 0/1 flag."""

    floats = Size(7)

    @override
    def check(self, value: Any, name: str) -> FloatArray | str:
        if isinstance(value, str):
            if value != "measured":
                raise TaskArgumentError(f"{name} must be 6 numbers or 'measured', got {value!r}", name)
            return value
        return vector(value, 6, name)

    @override
    def pack(self, value: FloatArray | str) -> FloatArray:
        return np.append(np.zeros(6), 1.0) if isinstance(value, str) else np.append(value, 0.0)


@dataclass(frozen=True)
class VehicleVelocityParameters:
    """Parameters of ``vehicle_velocity``."""

    velocity: Vector6 | Literal["measured"] = parameter(
        "[v, omega] in <v> [m/s, rad/s], or 'measured' (the velocity applied in the previous step)",
        "measured",
        form=VelocityOrMeasured(),
    )


SLOTS = slots(VehicleVelocityParameters)


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring."""
    vehicle_rows(J)
    measured = snapshot.measured_velocity
    velocity = floats_of(parameters, SLOTS.velocity, snapshot.q.size, 6)
    for i in range(6):
        out[i] = measured[i] if velocity[6] != 0.0 else velocity[i]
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

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(velocity=[0.2, -0.1, 0.05, 0.0, 0.01, -0.02])

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """Not a function of the pose: ``J ydot`` is the commanded velocity (``rate_frame`` velocity)."""
        return np.array(kinematics.state.measured_velocity)
