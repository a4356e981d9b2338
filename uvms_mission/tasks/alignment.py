"""``alignment``: point the vehicle x axis at a world point, in the horizontal plane.

``b = vRw P (target - o_v)`` with ``P = diag(1, 1, 0)``: the horizontal direction to the target,
in ``<v>``. The control variable is the angle ``theta`` between ``x_v`` and ``b`` [rad], ``n`` the
unit axis of the rotation taking ``x_v`` onto ``b`` (reduced versor lemma). Jacobian
``J = n^T [0, -[b]x vRw P wRv / |b|^2, -I]``: moving sideways and turning both change the angle;
``dofs: rotation`` keeps only the angular block (align by turning), ``translation`` only the
linear one. Reference ``-gain theta``. Right above the target (``|b|^2 < 1e-12``) there is no
direction to align to: the task is inactive for that step (value 0).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import norm3, reduced_versor_lemma, skew
from uvms_mission.tasks.forms import choice_of, floats_of, slots
from uvms_mission.tasks.parameters import PointRef, parameter
from uvms_mission.tasks.task import FloatArray, IntArray, Task

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot
    from uvms_mission.models.robot import Robot

Dofs = Literal["both", "rotation", "translation"]  # packed as 0, 1, 2
_X_AXIS = np.array([1.0, 0.0, 0.0])
_HORIZONTAL = np.diag(np.array([1.0, 1.0, 0.0]))


@dataclass(frozen=True)
class AlignmentParameters:
    """Parameters of ``alignment``."""

    target: PointRef = parameter("world point [m] to face: coordinates or a site point name")
    dofs: Dofs = parameter("which vehicle velocities may align: both, rotation or translation", "both")


SLOTS = slots(AlignmentParameters)


@kernel
def direction_to(vRw: FloatArray, position_vehicle_in_world: FloatArray, target: FloatArray) -> FloatArray:
    """``b = vRw P (target - o_v)``: the horizontal direction to the target in ``<v>``."""
    return vRw @ (_HORIZONTAL @ (target - position_vehicle_in_world))


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring."""
    n = snapshot.q.size
    b = direction_to(snapshot.vRw, snapshot.position_vehicle_in_world, floats_of(parameters, SLOTS.target, n, 1))
    b_norm_sq = b[0] * b[0] + b[1] * b[1] + b[2] * b[2]
    if b_norm_sq < 1e-12:
        return 0.0, False
    rho = reduced_versor_lemma(_X_AXIS, b / np.sqrt(b_norm_sq))
    angle = norm3(rho)
    axis = rho / angle if angle > 0.0 else np.zeros(3)
    dofs = choice_of(integers, SLOTS.dofs)
    if dofs != 1:
        linear = axis @ (-skew(b) @ snapshot.vRw @ _HORIZONTAL @ snapshot.wRv) / b_norm_sq
        for j in range(3):
            J[0, n + j] = linear[j]
    if dofs != 2:
        for j in range(3):
            J[0, n + 3 + j] = -axis[j]
    out[0] = -angle
    bounded[0] = angle
    return angle, True


class Alignment(Task):
    """Vehicle x axis towards a point, horizontally (see the module docstring)."""

    name = "alignment"
    summary = "vehicle x axis towards a point, horizontally (1 row)"
    unit = "rad"
    Parameters = AlignmentParameters
    compiled = measure
    rows = 1

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """See :meth:`Task.example`."""
        return cls(target=[10.0, 5.0, -39.0], gain=0.5)

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The angle ``theta`` [rad] between ``x_v`` and the horizontal direction to the target."""
        b = direction_to(kinematics.vRw, kinematics.position_vehicle_in_world, self.target)
        return np.array([norm3(reduced_versor_lemma(_X_AXIS, b / np.linalg.norm(b)))])
