"""``horizontal_attitude``: keep the vehicle z axis vertical.

``phi`` = the rotation vector taking the world vertical, seen in ``<v>`` (``vRw k``), onto ``k``
(reduced versor lemma); the control variable is the tilt ``theta = |phi|`` [rad]. Jacobian
``J = [0, 0, n^T]`` with ``n = phi / theta`` (zero when level); reference ``-gain theta``.
Usually an upper bound (the default: ``maximum`` 0.1 rad with a 0.075 rad buffer), so that the
vehicle may tilt a little before the task steps in.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import norm3, reduced_versor_lemma
from uvms_mission.tasks.parameters import NoParameters
from uvms_mission.tasks.task import (
    FloatArray,
    IntArray,
    Task,
)

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot

_UP = np.array([0.0, 0.0, 1.0])


@kernel
def tilt_of(vRw: FloatArray) -> tuple[float, FloatArray]:
    """The tilt ``theta`` [rad] of ``z_v`` from the vertical and its unit axis ``n`` in ``<v>`` (zero when level)."""
    phi = reduced_versor_lemma(np.ascontiguousarray(vRw[:, 2]), _UP)
    tilt = norm3(phi)
    return tilt, (phi / tilt if tilt > 0.0 else np.zeros(3))


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring."""
    n = snapshot.q.size
    tilt, axis = tilt_of(snapshot.vRw)
    for j in range(3):
        J[0, n + 3 + j] = axis[j]
    out[0] = -tilt
    bounded[0] = tilt
    return tilt, True


class HorizontalAttitude(Task):
    """Tilt of the vehicle z axis from the vertical (see the module docstring)."""

    name = "horizontal_attitude"
    summary = "tilt of the vehicle z axis from the vertical (1 row)"
    unit = "rad"
    Parameters = NoParameters
    defaults: ClassVar[Mapping[str, Any]] = {"kind": "upper", "maximum": 0.1, "buffer": 0.075, "gain": 0.2}
    compiled = measure
    rows = 1

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The tilt ``theta`` [rad]."""
        return np.array([tilt_of(np.ascontiguousarray(kinematics.vRw))[0]])
