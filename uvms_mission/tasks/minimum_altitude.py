"""``minimum_altitude``: stay at least ``minimum`` [m] above the seafloor (a lower bound).

Control variable: the altitude ``h`` of the snapshot (the ray along ``-z_v``). Jacobian
``J = [0, (vRw k)^T, 0]``, the world vertical speed of the vehicle. Activation
``bell_decreasing(h, minimum, minimum + buffer)``; reference ``gain (minimum + buffer - h)``: the
target is the top of the buffer, so the task never pushes down while it is active. Without a
reading (no hit within the sensor range) the task is inactive for that step and its value is NaN.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.models.kinematics import NEEDS_ALTITUDE
from uvms_mission.tasks.forms import slots, value_of
from uvms_mission.tasks.parameters import NoParameters
from uvms_mission.tasks.task import (
    Activation,
    FloatArray,
    IntArray,
    Task,
    TaskArgumentError,
)

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot
    from uvms_mission.models.robot import Robot


SLOTS = slots(NoParameters)


@kernel
def vertical_rows(vRw: FloatArray, J: FloatArray) -> None:
    """``J = [0, (vRw k)^T, 0]``: the world vertical speed of the vehicle origin."""
    n = J.shape[1] - 6
    for j in range(3):
        J[0, n + j] = vRw[j, 2]


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; after the (no) fields, the top of the buffer [m]."""
    vertical_rows(snapshot.vRw, J)
    h = snapshot.altitude[0]
    if math.isnan(h):
        return math.nan, False
    out[0] = value_of(parameters, SLOTS.end) - h
    bounded[0] = h
    return h, True


class MinimumAltitude(Task):
    """Altitude above a minimum (see the module docstring)."""

    name = "minimum_altitude"
    summary = "altitude above a minimum (1 row, lower bound)"
    unit = "m"
    Parameters = NoParameters
    kinds = ("lower",)
    defaults: ClassVar[Mapping[str, Any]] = {"kind": "lower", "buffer": 0.5}
    needs = NEEDS_ALTITUDE
    compiled = measure
    rows = 1

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(activation=Activation("lower", lower=2.0, buffer=1.0), gain=0.5)

    def check(self) -> None:
        """The minimum and the buffer are one number each (the reference aims at their sum)."""
        if np.ndim(np.asarray(self.activation.lower)) != 0 or np.ndim(np.asarray(self.activation.buffer)) != 0:
            raise TaskArgumentError("minimum_altitude takes a scalar minimum and buffer")

    def pack(self) -> tuple[FloatArray, IntArray]:
        """No parameters of its own; the top of the buffer, ``minimum + buffer`` [m], derived."""
        floats, integers = super().pack()
        top_of_buffer = float(self.activation.lower) + float(self.activation.buffer)  # type: ignore[arg-type]
        return np.append(floats, top_of_buffer), integers

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The altitude ``h`` [m] (NaN without a reading)."""
        h = kinematics.altitude
        return np.array([math.nan if h is None else h])
