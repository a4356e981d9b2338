"""Rotations, skew matrices, versor lemmas, frame errors and saturation.

Conventions (see ``docs/conventions.md``):

- ``rotation_from_rpy(roll, pitch, yaw) = Rz(yaw) Ry(pitch) Rx(roll)``, all angles in [rad].
- A homogeneous transform ``aTb`` (4x4) maps coordinates in ``<b>`` to coordinates in ``<a>``.
- A *rotation vector* ``rho = theta * n`` holds the unit axis ``n`` scaled by the angle ``theta``
  [rad], so that ``exp([rho]x)`` is the rotation it describes.

Every function here is a kernel (:mod:`uvms_mission.base.jit`): it takes float64 numpy arrays (not
lists), runs as plain Python until the compiled core is active and compiled afterwards, with the
same arithmetic in the same order.
"""

from __future__ import annotations

import math

import numpy as np

from uvms_mission.base.arrays import FloatArray
from uvms_mission.base.jit import kernel

# The course code treats sin(theta) below these as degenerate (parallel or anti-parallel).
_REDUCED_VERSOR_SIN_EPS = 1e-11
_VERSOR_SIN_EPS = 1e-6


@kernel
def rotation_from_rpy(roll: float, pitch: float, yaw: float) -> FloatArray:
    """Rotation matrix ``Rz(yaw) Ry(pitch) Rx(roll)``.

    Args:
        roll: rotation about x [rad].
        pitch: rotation about y [rad].
        yaw: rotation about z [rad].

    Returns:
        The 3x3 rotation matrix.
    """
    R = np.empty((3, 3))
    rotation_from_rpy_into(R, roll, pitch, yaw)
    return R


@kernel
def rotation_from_rpy_into(R: FloatArray, roll: float, pitch: float, yaw: float) -> None:
    """:func:`rotation_from_rpy` written into ``R`` (3x3), without allocating."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr


@kernel
def rpy_from_rotation(R: FloatArray) -> FloatArray:
    """Roll, pitch and yaw of a rotation matrix, inverse of :func:`rotation_from_rpy`.

    At the singularity (``|R[0,0]|`` and ``|R[1,0]|`` both below 1e-12, pitch = +-pi/2) yaw is set
    to 0 and roll carries the whole rotation about the vertical, as the course code does.

    Args:
        R: 3x3 rotation matrix (or the rotation block of a 4x4 transform).

    Returns:
        ``[roll, pitch, yaw]`` [rad].
    """
    out = np.empty(3)
    if abs(R[0, 0]) < 1e-12 and abs(R[1, 0]) < 1e-12:
        out[0] = math.atan2(-R[0, 1], R[1, 1])
        out[1] = -math.pi / 2 * R[2, 0]
        out[2] = 0.0
        return out
    yaw = math.atan2(R[1, 0], R[0, 0])
    cy, sy = math.cos(yaw), math.sin(yaw)
    out[1] = math.atan2(-R[2, 0], R[0, 0] * cy + R[1, 0] * sy)
    out[0] = math.atan2(R[0, 2] * sy - R[1, 2] * cy, -R[0, 1] * sy + R[1, 1] * cy)
    out[2] = yaw
    return out


@kernel
def skew(w: FloatArray) -> FloatArray:
    """Skew-symmetric matrix ``[w]x`` such that ``[w]x v = w x v``.

    Args:
        w: 3-vector.

    Returns:
        The 3x3 skew-symmetric matrix.
    """
    S = np.zeros((3, 3))
    S[0, 1], S[0, 2] = -w[2], w[1]
    S[1, 0], S[1, 2] = w[2], -w[0]
    S[2, 0], S[2, 1] = -w[1], w[0]
    return S


@kernel
def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product of two 3-vectors (``np.cross`` costs ~40 us a call in its axis handling)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@kernel
def norm3(a: FloatArray) -> float:
    """Euclidean norm of a vector, as ``sqrt(a . a)`` (numpy's ``norm`` of a vector computes the same)."""
    total = 0.0
    for i in range(a.size):
        total += a[i] * a[i]
    return math.sqrt(total)


@kernel
def rotation_from_vector(rho: FloatArray) -> FloatArray:
    """Rotation matrix ``exp([rho]x)`` of a rotation vector (Rodrigues' formula).

    Args:
        rho: rotation vector [rad].

    Returns:
        The 3x3 rotation matrix.
    """
    theta = norm3(rho)
    K = skew(rho)
    if theta < 1e-8:
        # Second-order series: exact to machine precision for such small angles.
        first, second = 1.0, 0.5
    else:
        first, second = math.sin(theta) / theta, (1.0 - math.cos(theta)) / theta**2
    # I + first K + second K^2, entry by entry: numba's matrix product and array expressions
    # cost seconds of compiling for nine sums.
    R = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            K2 = K[i, 0] * K[0, j] + K[i, 1] * K[1, j] + K[i, 2] * K[2, j]
            R[i, j] = (1.0 if i == j else 0.0) + first * K[i, j] + second * K2
    return R


@kernel
def transform(R: FloatArray, origin: FloatArray) -> FloatArray:
    """Homogeneous 4x4 transform from a rotation and an origin.

    Args:
        R: 3x3 rotation matrix.
        origin: 3-vector, the frame origin [m].

    Returns:
        The 4x4 transform.
    """
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = origin
    return T


@kernel
def invert_transform(T: FloatArray) -> FloatArray:
    """Inverse of a rigid homogeneous transform (transpose the rotation, no general inverse).

    Args:
        T: 4x4 rigid transform ``aTb``.

    Returns:
        ``bTa``.
    """
    inverse = np.eye(4)
    for i in range(3):
        for j in range(3):
            inverse[i, j] = T[j, i]
    for i in range(3):
        inverse[i, 3] = -(T[0, i] * T[0, 3] + T[1, i] * T[1, 3] + T[2, i] * T[2, 3])
    return inverse


@kernel
def _any_perpendicular(a: FloatArray) -> FloatArray:
    """Unit vector perpendicular to ``a``, built from the world axis least aligned with it."""
    axis = np.zeros(3)
    axis[np.argmin(np.abs(a))] = 1.0
    n = cross3(a, axis)
    return n / norm3(n)


@kernel
def reduced_versor_lemma(a: FloatArray, b: FloatArray) -> FloatArray:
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
    v = cross3(a, b)
    sin_theta = norm3(v)
    cos_theta = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    if sin_theta > _REDUCED_VERSOR_SIN_EPS:
        return v * (math.atan2(sin_theta, cos_theta) / sin_theta)
    if cos_theta > 0.0:
        return np.zeros(3)
    return math.pi * _any_perpendicular(a)


@kernel
def versor_lemma(R1: FloatArray, R2: FloatArray) -> FloatArray:
    """Rotation vector ``rho`` with ``R2 = exp([rho]x) R1``, both rotations in a common frame.

    Args:
        R1: 3x3 rotation of frame 1.
        R2: 3x3 rotation of frame 2.

    Returns:
        The rotation vector taking frame 1 onto frame 2, in the common frame [rad].
    """
    # sum_i R1[:, i] x R2[:, i] = vee(R2 R1^T - R1 R2^T)
    M = np.ascontiguousarray(R2) @ np.ascontiguousarray(R1).T
    half_sigma = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    sin_theta = norm3(half_sigma)
    cos_theta = 0.5 * (np.sum(R1 * R2) - 1.0)
    if sin_theta > _VERSOR_SIN_EPS:
        return half_sigma * (math.atan2(sin_theta, cos_theta) / sin_theta)
    if cos_theta > 0.0:
        return np.zeros(3)
    # 180 degrees: the axis is the direction of any non-zero column of R1 + R2.
    H = R1 + R2
    norms = np.array([norm3(np.ascontiguousarray(H[:, j])) for j in range(3)])
    column = (1 if norms[1] > norms[2] else 2) if norms[1] > norms[0] else (2 if norms[2] > norms[0] else 0)
    if norms[column] == 0.0:
        return np.zeros(3)
    return H[:, column] * (math.pi / norms[column])


@kernel
def cartesian_error(T1: FloatArray, T2: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Error that takes frame ``<2>`` onto frame ``<1>``, both given in a common frame.

    Args:
        T1: 4x4 transform of the goal frame ``<1>``.
        T2: 4x4 transform of the moving frame ``<2>``.

    Returns:
        ``(angular, linear)``: the rotation vector taking ``<2>`` onto ``<1>`` [rad]
        (``R1 = exp([angular]x) R2``) and ``o1 - o2`` [m], both in the common frame.
    """
    angular = -versor_lemma(np.ascontiguousarray(T1[:3, :3]), np.ascontiguousarray(T2[:3, :3]))
    linear = np.empty(3)
    for i in range(3):
        linear[i] = T1[i, 3] - T2[i, 3]
    return angular, linear


@kernel
def saturate(x: FloatArray, max_abs: float) -> FloatArray:
    """Rescale ``x`` uniformly so that ``max |x_i| <= max_abs``; the direction is kept.

    Args:
        x: vector.
        max_abs: the largest allowed absolute component (> 0).

    Returns:
        ``x`` itself or the rescaled copy.
    """
    peak = 0.0
    for i in range(x.size):
        peak = max(peak, abs(x[i]))
    if peak > max_abs:
        return x * (max_abs / peak)
    return x
