"""The fixed change of frames between Fossen's (NED world, FRD body) and the product's (z up).

The product's world ``<w>`` has z up and its vehicle frame ``<v>`` is x forward, y to port
(left), z up (FLU). Fossen's NED world and FRD body are the product's frames turned by pi about
their x axis: ``F = Rx(pi) = diag(1, -1, -1)`` maps coordinates either way (``F = F^-1``)::

    position_ned   = F position_world          v_frd = F v_flu,  omega_frd = F omega_flu
    R_ned_frd      = F wRv F                   current_ned = F current_world

With ``wRv = Rz(yaw) Ry(pitch) Rx(roll)``, ``F wRv F = Rz(-yaw) Ry(-pitch) Rx(roll)``: Fossen's
Euler angles are ``(phi, theta, psi) = (roll, -pitch, -yaw)``. The product's world x axis is
Fossen's north; nothing here knows a geographic heading.

Matrices change as ``F M F`` (3x3) or ``blkdiag(F, F) M blkdiag(F, F)`` (6x6); diagonal ones
(damping) are unchanged.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uvms_mission.base.jit import kernel

FloatArray = NDArray[np.float64]

# Signs of the fixed change: F = diag(1, -1, -1) on each 3-vector.
AXIS_SIGNS = np.array([1.0, -1.0, -1.0])
WRENCH_SIGNS = np.concatenate((AXIS_SIGNS, AXIS_SIGNS))


@kernel
def eta_from_pose_into(pose: FloatArray, eta: FloatArray) -> None:
    """Fossen's ``eta`` (NED) from the product's pose ``[x, y, z, roll, pitch, yaw]`` (world z up)."""
    eta[0] = pose[0]
    eta[1] = -pose[1]
    eta[2] = -pose[2]
    eta[3] = pose[3]
    eta[4] = -pose[4]
    eta[5] = -pose[5]


@kernel
def pose_from_eta_into(eta: FloatArray, pose: FloatArray) -> None:
    """The product's pose from Fossen's ``eta`` (the same change: it is its own inverse)."""
    eta_from_pose_into(eta, pose)


@kernel
def flip_into(source: FloatArray, target: FloatArray) -> None:
    """``blkdiag(F, F) source`` into ``target`` for 6-vectors (velocities, wrenches) or ``F source`` for 3-vectors."""
    for i in range(source.size):
        target[i] = -source[i] if i % 3 != 0 else source[i]


def flu_from_frd(vector: ArrayLike) -> FloatArray:
    """A 3- or 6-vector (position, velocity ``[v, omega]``, wrench) changed between FRD and FLU (either way)."""
    source = np.ascontiguousarray(vector, dtype=np.float64)
    target = np.empty_like(source)
    flip_into(source, target)
    return target


def matrix_between(matrix: ArrayLike) -> FloatArray:
    """A 3x3 or 6x6 body-frame matrix (inertia, added mass) changed between FRD and FLU (either way)."""
    M = np.asarray(matrix, dtype=np.float64)
    signs = AXIS_SIGNS if M.shape == (3, 3) else WRENCH_SIGNS
    return signs[:, None] * M * signs[None, :]


def eta_from_pose(pose: ArrayLike) -> FloatArray:
    """Fossen's ``eta`` (NED) from a product pose (see the module docstring)."""
    eta = np.empty(6)
    eta_from_pose_into(np.ascontiguousarray(pose, dtype=np.float64), eta)
    return eta


def pose_from_eta(eta: ArrayLike) -> FloatArray:
    """A product pose from Fossen's ``eta``."""
    pose = np.empty(6)
    pose_from_eta_into(np.ascontiguousarray(eta, dtype=np.float64), pose)
    return pose
