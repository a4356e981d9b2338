"""Robot models: the arm's kinematics, the vehicle-arm transforms and the tool Jacobian.

Frames: world ``<w>`` (z up), vehicle ``<v>``, arm base ``<b>``, end-effector ``<e>``, tool ``<t>``.
``aTb`` is the pose of ``<b>`` in ``<a>``. The vehicle pose is ``p = [x, y, z, roll, pitch, yaw]``
[m, rad] with ``wRv = Rz(yaw) Ry(pitch) Rx(roll)``. The control vector is
``ydot = [qdot (7), v (3), omega (3)]``, the vehicle velocities in ``<v>``.

The arm is a standard-DH chain ``bTe = prod_i Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``. Its geometric
Jacobian ``bJe`` (6 x 7) has rows ``[omega; v]`` in ``<b>``: column i is ``[z_i; z_i x (o_e - o_i)]``,
with ``z_i, o_i`` the axis and origin of joint i. Its derivative by ``q_k`` is analytic: for
``k < i``, ``dz_i = z_k x z_i`` and ``d(o_e - o_i) = z_k x (o_e - o_i)``; for ``k >= i``,
``dz_i = 0`` and ``d(o_e - o_i) = z_k x (o_e - o_k)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from uvms_mission.geometry import cross3, rotation_from_rpy, skew, transform
from uvms_mission.icat import _reg_pinv

FloatArray = NDArray[np.float64]

# Manipulability gradient uses the course's regularized pseudo-inverse of bJe at these values.
_MANIPULABILITY_PINV_LAMBDA = 1e-4
_MANIPULABILITY_PINV_THRESHOLD = 1e-4


@njit(cache=True)
def _dh_link(theta: float, d: float, a: float, alpha: float) -> FloatArray:
    """One standard-DH link: ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


@njit(cache=True)
def _dh_arm_kinematics(
    q: FloatArray, d: FloatArray, a: FloatArray, alpha: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n = q.size
    T = np.eye(4)
    axes = np.empty((n, 3))
    origins = np.empty((n, 3))
    for i in range(n):
        axes[i] = T[:3, 2]
        origins[i] = T[:3, 3]
        T = T @ _dh_link(q[i], d[i], a[i], alpha[i])
    tip = T[:3, 3].copy()
    J = np.zeros((6, n))
    for i in range(n):
        J[0:3, i] = axes[i]
        J[3:6, i] = cross3(axes[i], tip - origins[i])
    dJdq = np.zeros((n, 6, n))
    for k in range(n):
        for i in range(n):
            if k < i:
                d_axis = cross3(axes[k], axes[i])
                d_lever = cross3(axes[k], tip - origins[i])
            else:
                d_axis = np.zeros(3)
                d_lever = cross3(axes[k], tip - origins[k])
            dJdq[k, 0:3, i] = d_axis
            dJdq[k, 3:6, i] = cross3(d_axis, tip - origins[i]) + cross3(axes[i], d_lever)
    return T, J, dJdq


@njit(cache=True)
def _manipulability(J: FloatArray, dJdq: FloatArray) -> tuple[float, FloatArray]:
    mu = math.sqrt(max(np.linalg.det(J @ J.T), 0.0))
    J_pinv, _ = _reg_pinv(J, _MANIPULABILITY_PINV_LAMBDA, _MANIPULABILITY_PINV_THRESHOLD)
    gradient = np.empty(dJdq.shape[0])
    for k in range(dJdq.shape[0]):
        gradient[k] = mu * np.sum(dJdq[k] * J_pinv.T)
    return mu, gradient


@dataclass(frozen=True)
class VelocityLimits:
    """Largest commanded speeds; ``None`` where the robot declares no limit."""

    joint: FloatArray | None = None  # [rad/s] per joint
    linear: float | None = None  # [m/s] largest vehicle linear speed component
    angular: float | None = None  # [rad/s] largest vehicle angular speed component


@dataclass(frozen=True)
class Robot:
    """A vehicle carrying a standard-DH arm.

    Attributes:
        name: robot name.
        dh_d: DH offsets along z [m].
        dh_a: DH lengths along x [m].
        dh_alpha: DH twists [rad].
        joint_min: lower joint limits [rad].
        joint_max: upper joint limits [rad].
        q0: default initial joints [rad].
        vTb: arm base in the vehicle frame.
        eTt: tool in the end-effector frame.
        altitude_range: longest altitude ray [m]; ``None`` when there is no altitude sensor.
        velocity_limits: commanded-velocity limits.
        description: one line for listings.
    """

    name: str
    dh_d: FloatArray
    dh_a: FloatArray
    dh_alpha: FloatArray
    joint_min: FloatArray
    joint_max: FloatArray
    q0: FloatArray
    vTb: FloatArray
    eTt: FloatArray = field(default_factory=lambda: np.eye(4))
    altitude_range: float | None = None
    velocity_limits: VelocityLimits = field(default_factory=VelocityLimits)
    description: str = ""

    @property
    def joint_count(self) -> int:
        """Number of arm joints."""
        return int(self.dh_d.size)

    @property
    def control_size(self) -> int:
        """Size of the control vector ``[qdot, v, omega]``."""
        return self.joint_count + 6

    @property
    def has_altitude_sensor(self) -> bool:
        """Whether the robot measures its altitude."""
        return self.altitude_range is not None

    def arm_kinematics(self, q: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Forward kinematics, geometric Jacobian and its derivatives.

        Args:
            q: joint positions [rad].

        Returns:
            ``(bTe, bJe, dJdq)``: the 4x4 end-effector pose in ``<b>``, the 6 x n Jacobian (rows
            ``[omega; v]`` in ``<b>``) and ``dJdq`` (n x 6 x n), ``dJdq[k] = d bJe / d q_k``.
        """
        return _dh_arm_kinematics(np.asarray(q, dtype=np.float64), self.dh_d, self.dh_a, self.dh_alpha)

    def arm_link_origins(self, q: ArrayLike) -> FloatArray:
        """Origins of the base, every DH frame and the tool, in ``<b>`` ((n + 2) x 3) [m], for drawing."""
        q = np.asarray(q, dtype=np.float64)
        T = np.eye(4)
        origins = [T[:3, 3].copy()]
        for i in range(q.size):
            T = T @ _dh_link(q[i], self.dh_d[i], self.dh_a[i], self.dh_alpha[i])
            origins.append(T[:3, 3].copy())
        origins.append((T @ self.eTt)[:3, 3])
        return np.array(origins)

    def manipulability(self, q: ArrayLike) -> tuple[float, FloatArray]:
        """Manipulability ``mu = sqrt(det(bJe bJe^T))`` and its gradient.

        ``dmu/dq_k = mu * trace(dJ/dq_k  bJe#)`` with the course's regularized pseudo-inverse.

        Args:
            q: joint positions [rad].

        Returns:
            ``(mu, dmu_dq)``.
        """
        _, J, dJdq = self.arm_kinematics(q)
        return _manipulability(J, dJdq)

    def wTv(self, p: ArrayLike) -> FloatArray:
        """Vehicle pose in the world from ``p = [x, y, z, roll, pitch, yaw]``."""
        p = np.asarray(p, dtype=np.float64)
        return transform(rotation_from_rpy(p[3], p[4], p[5]), p[:3])

    def vTe(self, q: ArrayLike) -> FloatArray:
        """End-effector pose in the vehicle frame."""
        return self.vTb @ self.arm_kinematics(q)[0]

    def vTt(self, q: ArrayLike) -> FloatArray:
        """Tool pose in the vehicle frame."""
        return self.vTe(q) @ self.eTt

    def wTt(self, q: ArrayLike, p: ArrayLike) -> FloatArray:
        """Tool pose in the world."""
        return self.wTv(p) @ self.vTt(q)

    def tool_jacobian(self, q: ArrayLike, p: ArrayLike | None = None) -> FloatArray:
        """Jacobian of the tool velocity, 6 x 13 (see :func:`tool_jacobian_from`).

        Args:
            q: joint positions [rad].
            p: vehicle pose; the Jacobian does not depend on it (it is expressed in ``<v>``).

        Returns:
            ``Jt`` with rows ``[omega_t; v_t]`` of the tool w.r.t. the world, in ``<v>``.
        """
        bTe, bJe, _ = self.arm_kinematics(q)
        vTe = self.vTb @ bTe
        return tool_jacobian_from(self.vTb[:3, :3], vTe, vTe @ self.eTt, bJe)


def tool_jacobian_from(vRb: FloatArray, vTe: FloatArray, vTt: FloatArray, bJe: FloatArray) -> FloatArray:
    """Tool Jacobian from precomputed transforms.

    ``Jt = [S_te blkdiag(vRb, vRb) bJe,  [[0, I], [I, -[vTt_p]x]]]`` with the rigid transport
    ``S_te = [[I, 0], [-[vRe eTt_p]x, I]]`` from the end-effector to the tool.

    Args:
        vRb: arm-base rotation in ``<v>``.
        vTe: end-effector pose in ``<v>``.
        vTt: tool pose in ``<v>``.
        bJe: arm Jacobian, rows ``[omega; v]`` in ``<b>``.

    Returns:
        ``Jt`` (6 x (n + 6)): rows ``[omega_t; v_t]`` in ``<v>``; columns ``[qdot, v, omega]``.
    """
    n = bJe.shape[1]
    Jt = np.zeros((6, n + 6))
    angular = vRb @ bJe[:3]
    lever_e_to_t = vTt[:3, 3] - vTe[:3, 3]
    Jt[:3, :n] = angular
    Jt[3:, :n] = vRb @ bJe[3:] - skew(lever_e_to_t) @ angular
    Jt[:3, n + 3 :] = np.eye(3)
    Jt[3:, n : n + 3] = np.eye(3)
    Jt[3:, n + 3 :] = -skew(vTt[:3, 3])
    return Jt


def mounting_transform(rpy: ArrayLike, xyz: ArrayLike) -> FloatArray:
    """Transform from a roll-pitch-yaw triple [rad] and an origin [m]."""
    roll, pitch, yaw = np.asarray(rpy, dtype=np.float64)
    return transform(rotation_from_rpy(roll, pitch, yaw), xyz)
