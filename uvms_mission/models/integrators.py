"""Vehicle pose integrators: one explicit step of ``p`` under body velocities ``nu = [v, omega]``.

Each is declared once in :data:`INTEGRATORS` (its name in mission files, ``simulation.integrator``,
its summary, its kernel and its order of accuracy); the schema's choices and the checks every
integrator must pass are read from there.

- ``euler_rpy`` (the default, the course's scheme): position ``+= dt wRv v``; roll-pitch-yaw rates
  from the body rates ``(p, q, r) = omega``::

      roll'  = p + tan(pitch) (sin(roll) q + cos(roll) r)
      pitch' = cos(roll) q - sin(roll) r
      yaw'   = (sin(roll) q + cos(roll) r) / cos(pitch)

  and explicit Euler. Singular at ``pitch = +-pi/2``; angles are not wrapped.
- ``exp``: position ``+= dt wRv v``; ``wRv <- wRv expm(dt [omega]x)``, the exact rotation for a
  constant body rate over the step, with no gimbal lock in the update itself; the pose is stored
  back as roll-pitch-yaw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uvms_mission.base.jit import Kernel, kernel
from uvms_mission.math.geometry import rotation_from_rpy, rotation_from_vector, rpy_from_rotation
from uvms_mission.models.kinds import Kinds

FloatArray = NDArray[np.float64]


def _integrator_signature() -> Any:
    from numba import types

    return types.float64[::1](types.float64[::1], types.float64[::1], types.float64)


@kernel(signature=_integrator_signature)
def integrate_euler_rpy(p: FloatArray, nu: FloatArray, dt: float) -> FloatArray:
    """One explicit Euler step of the pose with roll-pitch-yaw rates.

    Args:
        p: pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
        nu: body velocity ``[v (3), omega (3)]`` in ``<v>`` [m/s, rad/s].
        dt: time step [s].

    Returns:
        The next pose.
    """
    roll, pitch, yaw = p[3], p[4], p[5]
    wRv = rotation_from_rpy(roll, pitch, yaw)
    rate_p, rate_q, rate_r = nu[3], nu[4], nu[5]
    sr, cr = math.sin(roll), math.cos(roll)
    lateral = sr * rate_q + cr * rate_r
    rpy_rate = np.array([rate_p + math.tan(pitch) * lateral, cr * rate_q - sr * rate_r, lateral / math.cos(pitch)])
    return np.concatenate((p[:3] + dt * (wRv @ np.ascontiguousarray(nu[:3])), p[3:] + dt * rpy_rate))


@kernel(signature=_integrator_signature)
def integrate_exp(p: FloatArray, nu: FloatArray, dt: float) -> FloatArray:
    """One step with the exact rotation update ``wRv expm(dt [omega]x)``.

    Args:
        p: pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
        nu: body velocity ``[v (3), omega (3)]`` in ``<v>`` [m/s, rad/s].
        dt: time step [s].

    Returns:
        The next pose.
    """
    wRv = rotation_from_rpy(p[3], p[4], p[5])
    rotation_vector = np.empty(3)
    for i in range(3):
        rotation_vector[i] = dt * nu[3 + i]
    turn = rotation_from_vector(rotation_vector)
    # Products written out: numba's matrix product brings the BLAS dispatch (seconds of compiling).
    wRv_next = np.empty((3, 3))
    pose_next = np.empty(6)
    for i in range(3):
        for j in range(3):
            wRv_next[i, j] = wRv[i, 0] * turn[0, j] + wRv[i, 1] * turn[1, j] + wRv[i, 2] * turn[2, j]
        pose_next[i] = p[i] + dt * (wRv[i, 0] * nu[0] + wRv[i, 1] * nu[1] + wRv[i, 2] * nu[2])
    rpy = rpy_from_rotation(wRv_next)
    for i in range(3):
        pose_next[3 + i] = rpy[i]
    return pose_next


@dataclass(frozen=True)
class Integrator:
    """The declaration of a vehicle pose integrator.

    Attributes:
        name: its name in mission files (``simulation.integrator``).
        summary: one line for the schema and the docs.
        step: the kernel, a unit of the signature ``(pose, body velocity, dt) -> next pose``.
        order: its order of accuracy: under a constant body velocity the pose after a fixed time
            is off by ``O(dt ** order)``.
    """

    name: str
    summary: str
    step: Kernel
    order: int


# Every integrator, the default first.
INTEGRATORS: Kinds[Integrator] = Kinds(
    "integrator",
    Integrator(
        "euler_rpy",
        "the course's scheme: explicit Euler on the roll-pitch-yaw rates, singular at pitch = +-pi/2",
        integrate_euler_rpy,
        order=1,
    ),
    Integrator(
        "exp",
        "the exact rotation update wRv expm(dt [omega]x) for a constant body rate over the step, "
        "stored back as roll-pitch-yaw",
        integrate_exp,
        order=1,
    ),
)


def integrator(name: str) -> Kernel:
    """The kernel of the integrator declared as ``name``.

    Raises:
        UnknownNameError: an unknown name; the message lists the valid ones.
    """
    return INTEGRATORS[name].step
