"""Rotations, skew matrices, versor lemmas, frame errors and saturation.

Conventions (DESIGN.md section 1):

- ``rotation_from_rpy(roll, pitch, yaw) = Rz(yaw) Ry(pitch) Rx(roll)``, all angles in [rad].
- A homogeneous transform ``aTb`` (4x4) maps coordinates in ``<b>`` to coordinates in ``<a>``.
- A *rotation vector* ``rho = theta * n`` holds the unit axis ``n`` scaled by the angle ``theta``
  [rad], so that ``exp([rho]x)`` is the rotation it describes.

Every function here is pure numpy and allocates small arrays only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

# The course code treats sin(theta) below these as degenerate (parallel or anti-parallel).
_REDUCED_VERSOR_SIN_EPS = 1e-11
_VERSOR_SIN_EPS = 1e-6


def rotation_from_rpy(roll: float, pitch: float, yaw: float) -> FloatArray:
    """Rotation matrix ``Rz(yaw) Ry(pitch) Rx(roll)``.

    Args:
        roll: rotation about x [rad].
        pitch: rotation about y [rad].
        yaw: rotation about z [rad].

    Returns:
        The 3x3 rotation matrix.
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def rpy_from_rotation(R: ArrayLike) -> FloatArray:
    """Roll, pitch and yaw of a rotation matrix, inverse of :func:`rotation_from_rpy`.

    At the singularity (``|R[0,0]|`` and ``|R[1,0]|`` both below 1e-12, pitch = +-pi/2) yaw is set
    to 0 and roll carries the whole rotation about the vertical, as the course code does.

    Args:
        R: 3x3 rotation matrix.

    Returns:
        ``[roll, pitch, yaw]`` [rad].
    """
    R = np.asarray(R, dtype=float)
    if abs(R[0, 0]) < 1e-12 and abs(R[1, 0]) < 1e-12:
        return np.array([math.atan2(-R[0, 1], R[1, 1]), -math.pi / 2 * R[2, 0], 0.0])
    yaw = math.atan2(R[1, 0], R[0, 0])
    cy, sy = math.cos(yaw), math.sin(yaw)
    pitch = math.atan2(-R[2, 0], R[0, 0] * cy + R[1, 0] * sy)
    roll = math.atan2(R[0, 2] * sy - R[1, 2] * cy, -R[0, 1] * sy + R[1, 1] * cy)
    return np.array([roll, pitch, yaw])


def skew(w: ArrayLike) -> FloatArray:
    """Skew-symmetric matrix ``[w]x`` such that ``[w]x v = w x v``.

    Args:
        w: 3-vector.

    Returns:
        The 3x3 skew-symmetric matrix.
    """
    x, y, z = np.asarray(w, dtype=float).reshape(3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@njit(cache=True)
def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product of two 3-vectors, compiled: callable from the numba kernels and from Python.

    ``np.cross`` costs ~40 us per call in its axis handling; this is the per-step hot path.
    """
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def rotation_from_vector(rho: ArrayLike) -> FloatArray:
    """Rotation matrix ``exp([rho]x)`` of a rotation vector (Rodrigues' formula).

    Args:
        rho: rotation vector [rad].

    Returns:
        The 3x3 rotation matrix.
    """
    rho = np.asarray(rho, dtype=float).reshape(3)
    theta = float(np.linalg.norm(rho))
    K = skew(rho)
    if theta < 1e-8:
        # Second-order series: exact to machine precision for such small angles.
        return np.eye(3) + K + 0.5 * (K @ K)
    return np.eye(3) + (math.sin(theta) / theta) * K + ((1.0 - math.cos(theta)) / theta**2) * (K @ K)


def transform(R: ArrayLike, origin: ArrayLike) -> FloatArray:
    """Homogeneous 4x4 transform from a rotation and an origin.

    Args:
        R: 3x3 rotation matrix.
        origin: 3-vector, the frame origin [m].

    Returns:
        The 4x4 transform.
    """
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(origin, dtype=float).reshape(3)
    return T


def invert_transform(T: ArrayLike) -> FloatArray:
    """Inverse of a rigid homogeneous transform (transpose the rotation, no general inverse).

    Args:
        T: 4x4 rigid transform ``aTb``.

    Returns:
        ``bTa``.
    """
    T = np.asarray(T, dtype=float)
    R_t = T[:3, :3].T
    return transform(R_t, -R_t @ T[:3, 3])


def _any_perpendicular(a: FloatArray) -> FloatArray:
    """Unit vector perpendicular to ``a``, built from the world axis least aligned with it."""
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(a)))] = 1.0
    n = cross3(a, axis)
    return n / np.linalg.norm(n)


def reduced_versor_lemma(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Rotation vector that takes unit vector ``a`` onto unit vector ``b``.

    ``rho = (a x b) / |a x b| * atan2(|a x b|, a . b)``, expressed in the frame of ``a`` and ``b``.

    Parallel vectors give ``0``. Anti-parallel vectors (angle pi) give ``pi * n`` with ``n`` a unit
    vector perpendicular to ``a``; the course code returns 0 there, which hides a 180 degree error
    from any task built on it. ``n`` is ``a x e_i`` normalised, with ``e_i`` the axis of smallest
    ``|a_i|``, so the result is deterministic.

    Args:
        a: unit 3-vector.
        b: unit 3-vector.

    Returns:
        The rotation vector [rad].
    """
    a = np.asarray(a, dtype=float).reshape(3)
    b = np.asarray(b, dtype=float).reshape(3)
    v = cross3(a, b)
    sin_theta = float(np.linalg.norm(v))
    cos_theta = float(a @ b)
    if sin_theta > _REDUCED_VERSOR_SIN_EPS:
        return v * (math.atan2(sin_theta, cos_theta) / sin_theta)
    if cos_theta > 0.0:
        return np.zeros(3)
    return math.pi * _any_perpendicular(a)


def versor_lemma(R1: ArrayLike, R2: ArrayLike) -> FloatArray:
    """Rotation vector ``rho`` with ``R2 = exp([rho]x) R1``, both rotations in a common frame.

    Args:
        R1: 3x3 rotation of frame 1.
        R2: 3x3 rotation of frame 2.

    Returns:
        The rotation vector taking frame 1 onto frame 2, in the common frame [rad].
    """
    R1 = np.asarray(R1, dtype=float)
    R2 = np.asarray(R2, dtype=float)
    # sum_i R1[:, i] x R2[:, i] = vee(R2 R1^T - R1 R2^T)
    M = R2 @ R1.T
    half_sigma = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    sin_theta = float(np.linalg.norm(half_sigma))
    cos_theta = 0.5 * (float(np.sum(R1 * R2)) - 1.0)
    if sin_theta > _VERSOR_SIN_EPS:
        return half_sigma * (math.atan2(sin_theta, cos_theta) / sin_theta)
    if cos_theta > 0.0:
        return np.zeros(3)
    # 180 degrees: the axis is the direction of any non-zero column of R1 + R2.
    H = R1 + R2
    norms = np.linalg.norm(H, axis=0)
    column = (1 if norms[1] > norms[2] else 2) if norms[1] > norms[0] else 2 if norms[2] > norms[0] else 0
    if norms[column] == 0.0:
        return np.zeros(3)
    return H[:, column] * (math.pi / norms[column])


def cartesian_error(T1: ArrayLike, T2: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Error that takes frame ``<2>`` onto frame ``<1>``, both given in a common frame.

    Args:
        T1: 4x4 transform of the goal frame ``<1>``.
        T2: 4x4 transform of the moving frame ``<2>``.

    Returns:
        ``(angular, linear)``: the rotation vector taking ``<2>`` onto ``<1>`` [rad]
        (``R1 = exp([angular]x) R2``) and ``o1 - o2`` [m], both in the common frame.
    """
    T1 = np.asarray(T1, dtype=float)
    T2 = np.asarray(T2, dtype=float)
    return -versor_lemma(T1[:3, :3], T2[:3, :3]), T1[:3, 3] - T2[:3, 3]


def saturate(x: ArrayLike, max_abs: float) -> FloatArray:
    """Rescale ``x`` uniformly so that ``max |x_i| <= max_abs``; the direction is kept.

    Args:
        x: vector.
        max_abs: the largest allowed absolute component (> 0).

    Returns:
        ``x`` itself (as float array) or the rescaled copy.
    """
    x = np.asarray(x, dtype=float)
    peak = float(np.max(np.abs(x))) if x.size else 0.0
    if peak > max_abs:
        return x * (max_abs / peak)
    return x
