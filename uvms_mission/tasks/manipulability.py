"""``manipulability``: keep the arm's manipulability above a minimum (a lower bound).

Control variable ``mu = sqrt(det(bJe bJe^T))``, a measure of how far the arm is from a singular
configuration (0 at a singularity). Jacobian ``J = [dmu/dq, 0]``; reference
``gain (target - mu)``; activation ``bell_decreasing(mu, minimum, minimum + buffer)``. The gradient
is small, so a level holding only this task defaults to finer regularization
(``lambda`` 1e-6, ``threshold`` 1e-4).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from uvms_mission.base.jit import kernel
from uvms_mission.models.kinematics import NEEDS_MANIPULABILITY
from uvms_mission.tasks.forms import slots, value_of
from uvms_mission.tasks.parameters import parameter
from uvms_mission.tasks.task import (
    FloatArray,
    IntArray,
    Task,
)

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics, Snapshot


@dataclass(frozen=True)
class ManipulabilityParameters:
    """Parameters of ``manipulability``."""

    target: float = parameter("manipulability the reference drives towards [-]", 0.12)


SLOTS = slots(ManipulabilityParameters)


@kernel
def measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """See the module docstring; ``parameters`` = target."""
    n = snapshot.q.size
    mu = snapshot.manipulability[0]
    for j in range(n):
        J[0, j] = snapshot.manipulability_gradient[j]
    out[0] = value_of(parameters, SLOTS.target) - mu
    bounded[0] = mu
    return mu, True


class Manipulability(Task):
    """Arm manipulability above a minimum (see the module docstring)."""

    name = "manipulability"
    summary = "arm manipulability above a minimum (1 row, lower bound)"
    unit = "-"
    Parameters = ManipulabilityParameters
    kinds = ("lower",)
    defaults: ClassVar[Mapping[str, Any]] = {"kind": "lower", "minimum": 0.02, "buffer": 0.03, "gain": 0.1}
    needs = NEEDS_MANIPULABILITY
    level_parameters: ClassVar[Mapping[str, float]] = {"lambda_": 1e-6, "threshold": 1e-4}
    compiled = measure
    rows = 1

    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """``mu`` [-]."""
        return np.array([kinematics.manipulability[0]])
