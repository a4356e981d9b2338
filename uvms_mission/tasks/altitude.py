"""``altitude``: regulate the altitude to ``target`` [m] (landing).

Control variable: the altitude ``h`` of the snapshot (the ray along ``-z_v``). Jacobian
``J = [0, (vRw k)^T, 0]``, the world vertical speed of the vehicle; reference
``-gain (h - target)``. Usually an equality (landing to ``target`` ~ 0.1 m). Without a reading the
task is inactive for that step and its value is NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from uvms_mission.jit import kernel
from uvms_mission.kinematics import NEEDS_ALTITUDE
from uvms_mission.tasks.minimum_altitude import vertical_rows
from uvms_mission.tasks.parameters import NonNegative, parameter
from uvms_mission.tasks.task import (
    NO_INTEGERS,
    Activation,
    BuildContext,
    CommonParameters,
    FloatArray,
    IntArray,
    Task,
    TaskArgumentError,
)

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics, Snapshot
    from uvms_mission.robot import Robot


@dataclass(frozen=True)
class AltitudeParameters:
    """Parameters of ``altitude``."""

    target: NonNegative = parameter("altitude to reach [m]", 0.1)


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = target [m]."""
    vertical_rows(snapshot.vRw, J)
    h = snapshot.altitude[0]
    if math.isnan(h):
        return math.nan, False
    out[0] = -(h - parameters[0])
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

    def __init__(
        self, *, target: float, gain: float = 0.5, max_speed: float | None = None, activation: Activation | None = None
    ) -> None:
        super().__init__(gain=gain, max_speed=max_speed, activation=activation)
        if not (math.isfinite(target) and target >= 0):
            raise TaskArgumentError(f"target must be a finite, non-negative altitude, got {target}")
        self.target = float(target)  # [m]

    @classmethod
    def build(cls, parameters: AltitudeParameters, common: CommonParameters, context: BuildContext) -> Task:
        """See :meth:`Task.build`."""
        return cls(target=parameters.target, **cls.common_arguments(common))

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(target=0.1, gain=0.5)

    def pack(self) -> tuple[FloatArray, IntArray]:
        """See :meth:`Task.pack`."""
        return np.array([self.target]), NO_INTEGERS

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The altitude ``h`` [m] (NaN without a reading)."""
        h = kinematics.altitude
        return np.array([math.nan if h is None else h])

    def scene(self) -> dict[str, Any]:
        """See :meth:`Task.scene`."""
        return {"target": self.target}
