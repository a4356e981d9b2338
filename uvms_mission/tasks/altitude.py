"""``altitude``: regulate the altitude to ``target`` [m] (landing).

Control variable: the altitude ``h`` of the snapshot (the ray along ``-z_v``). Jacobian
``J = [0, (vRw k)^T, 0]``, the world vertical speed of the vehicle; reference
``-gain (h - target)``. Usually an equality (landing to ``target`` ~ 0.1 m). Without a reading the
task is inactive for that step and its value is NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.models.kinematics import NEEDS_ALTITUDE
from uvms_mission.tasks.forms import slots, value_of
from uvms_mission.tasks.minimum_altitude import vertical_rows
from uvms_mission.tasks.parameters import NonNegative, parameter
from uvms_mission.tasks.task import FloatArray, IntArray, Task

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot


@dataclass(frozen=True)
class AltitudeParameters:
    """Parameters of ``altitude``."""

    target: NonNegative = parameter("altitude to reach [m]", 0.1)


SLOTS = slots(AltitudeParameters)


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = target [m]."""
    vertical_rows(snapshot.vRw, J)
    h = snapshot.altitude[0]
    if math.isnan(h):
        return math.nan, False
    out[0] = -(h - value_of(parameters, SLOTS.target))
    bounded[0] = h
    return h, True


class Altitude(Task):
    """Altitude to a target value (see the module docstring)."""

    name = "altitude"
    summary = "altitude to a target value, e.g. landing (1 row)"
    unit = "m"
    Parameters = AltitudeParameters
    needs = NEEDS_ALTITUDE
    compiled = measure
    rows = 1

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The altitude ``h`` [m] (NaN without a reading)."""
        h = kinematics.altitude
        return np.array([math.nan if h is None else h])
