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
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.base import jit
from uvms_mission.base.arrays import FloatArray, FloatMatrix
from uvms_mission.base.jit import kernel
from uvms_mission.math import icat
from uvms_mission.math.geometry import rotation_from_rpy, transform

# Manipulability gradient uses the course's regularized pseudo-inverse of bJe at these values.
_MANIPULABILITY_PINV_LAMBDA = 1e-4
_MANIPULABILITY_PINV_THRESHOLD = 1e-4


@kernel
def dh_arm_kinematics_into(
    q: FloatArray,
    d: FloatArray,
    a: FloatArray,
    alpha: FloatArray,
    bTe: FloatArray,
    bJe: FloatArray,
    dJdq: FloatArray,
    axes: FloatArray,
    origins: FloatArray,
    with_derivatives: bool,
) -> None:
    """Forward kinematics ``bTe``, Jacobian ``bJe`` and, if asked, ``dJdq``, into given arrays.

    ``axes`` and ``origins`` (n x 3) are work arrays: joint axes and origins in ``<b>``. Nothing is
    allocated: one step of a mission calls this once.
    """
    n = q.size
    for i in range(4):
        for j in range(4):
            bTe[i, j] = 1.0 if i == j else 0.0
    for i in range(n):
        for r in range(3):
            axes[i, r] = bTe[r, 2]
            origins[i, r] = bTe[r, 3]
        # bTe <- bTe Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i), the link written out (rows 0..2; row 3 stays).
        ct, st = math.cos(q[i]), math.sin(q[i])
        ca, sa = math.cos(alpha[i]), math.sin(alpha[i])
        for r in range(3):
            t0, t1, t2, t3 = bTe[r, 0], bTe[r, 1], bTe[r, 2], bTe[r, 3]
            bTe[r, 0] = t0 * ct + t1 * st
            bTe[r, 1] = -t0 * st * ca + t1 * ct * ca + t2 * sa
            bTe[r, 2] = t0 * st * sa - t1 * ct * sa + t2 * ca
            bTe[r, 3] = t0 * a[i] * ct + t1 * a[i] * st + t2 * d[i] + t3
    tip0, tip1, tip2 = bTe[0, 3], bTe[1, 3], bTe[2, 3]
    for i in range(n):
        z0, z1, z2 = axes[i, 0], axes[i, 1], axes[i, 2]
        l0, l1, l2 = tip0 - origins[i, 0], tip1 - origins[i, 1], tip2 - origins[i, 2]
        bJe[0, i], bJe[1, i], bJe[2, i] = z0, z1, z2
        bJe[3, i] = z1 * l2 - z2 * l1
        bJe[4, i] = z2 * l0 - z0 * l2
        bJe[5, i] = z0 * l1 - z1 * l0
    if with_derivatives:
        dh_arm_derivatives_into(bTe, axes, origins, dJdq)


@kernel
def dh_arm_derivatives_into(bTe: FloatArray, axes: FloatArray, origins: FloatArray, dJdq: FloatArray) -> None:
    """``dJdq[k] = d bJe / d q_k`` from what :func:`dh_arm_kinematics_into` left: ``bTe``, axes, origins."""
    n = axes.shape[0]
    tip0, tip1, tip2 = bTe[0, 3], bTe[1, 3], bTe[2, 3]
    for k in range(n):
        k0, k1, k2 = axes[k, 0], axes[k, 1], axes[k, 2]
        for i in range(n):
            z0, z1, z2 = axes[i, 0], axes[i, 1], axes[i, 2]
            l0, l1, l2 = tip0 - origins[i, 0], tip1 - origins[i, 1], tip2 - origins[i, 2]
            if k < i:
                # dz_i = z_k x z_i; d(o_e - o_i) = z_k x (o_e - o_i)
                dz0, dz1, dz2 = k1 * z2 - k2 * z1, k2 * z0 - k0 * z2, k0 * z1 - k1 * z0
                dl0, dl1, dl2 = k1 * l2 - k2 * l1, k2 * l0 - k0 * l2, k0 * l1 - k1 * l0
            else:
                # dz_i = 0; d(o_e - o_i) = z_k x (o_e - o_k)
                m0, m1, m2 = tip0 - origins[k, 0], tip1 - origins[k, 1], tip2 - origins[k, 2]
                dz0, dz1, dz2 = 0.0, 0.0, 0.0
                dl0, dl1, dl2 = k1 * m2 - k2 * m1, k2 * m0 - k0 * m2, k0 * m1 - k1 * m0
            dJdq[k, 0, i], dJdq[k, 1, i], dJdq[k, 2, i] = dz0, dz1, dz2
            # d(z_i x l_i) = dz_i x l_i + z_i x dl_i
            dJdq[k, 3, i] = (dz1 * l2 - dz2 * l1) + (z1 * dl2 - z2 * dl1)
            dJdq[k, 4, i] = (dz2 * l0 - dz0 * l2) + (z2 * dl0 - z0 * dl2)
            dJdq[k, 5, i] = (dz0 * l1 - dz1 * l0) + (z0 * dl1 - z1 * dl0)


@kernel
def arm_frame_origins(q: FloatArray, d: FloatArray, a: FloatArray, alpha: FloatArray, eTt: FloatArray) -> FloatArray:
    """Origins of the base, of every DH frame and of the tool, in ``<b>`` ((n + 2) x 3) [m]."""
    n = q.size
    bTe = np.empty((4, 4))
    origins = np.empty((n, 3))
    dh_arm_kinematics_into(q, d, a, alpha, bTe, np.empty((6, n)), np.empty((n, 6, n)), np.empty((n, 3)), origins, False)
    out = np.empty((n + 2, 3))
    out[:n] = origins
    out[n] = bTe[:3, 3]
    out[n + 1] = np.ascontiguousarray(bTe[:3, :3]) @ np.ascontiguousarray(eTt[:3, 3]) + bTe[:3, 3]
    return out


@kernel
def manipulability_into(bJe: FloatArray, dJdq: FloatArray, gradient: FloatArray) -> float:
    """Manipulability ``mu = sqrt(det(J J^T))`` of the 6 x n arm Jacobian; its gradient into ``gradient``.

    ``dmu/dq_k = mu trace(dJ/dq_k J#)`` with the course's regularized pseudo-inverse ``J#``
    (``reg_pinv(J, 1e-4, 1e-4)``). When every singular value of ``J`` is at least the threshold,
    the regularization is exactly zero and ``J# = J^T (J J^T)^-1``: a Cholesky factorisation of
    the 6 x 6 Gram matrix gives ``mu`` (the product of its diagonal) and ``J#`` without an SVD. The
    test ``lambda_min(J J^T) >= 1 / |(J J^T)^-1|_F`` guarantees that case; otherwise (close to a
    singularity) the SVD form is used.
    """
    n = bJe.shape[1]
    G = bJe @ bJe.T
    # lambda_min(G) >= threshold^2 means every singular value of J is at least the threshold.
    ok, L, G_inverse = icat.well_conditioned_inverse(G, _MANIPULABILITY_PINV_THRESHOLD * _MANIPULABILITY_PINV_THRESHOLD)
    if ok:
        mu = 1.0
        for j in range(6):
            mu *= L[j, j]
        J_pinv = bJe.T @ G_inverse
    else:
        mu = math.sqrt(max(np.linalg.det(G), 0.0))
        J_pinv, _ = icat.regularized_pinv(
            np.ascontiguousarray(bJe), _MANIPULABILITY_PINV_LAMBDA, _MANIPULABILITY_PINV_THRESHOLD
        )
    for k in range(n):
        gradient[k] = mu * np.sum(dJdq[k] * J_pinv.T)
    return mu


@kernel
def tool_jacobian_into(vRb: FloatArray, vTe: FloatArray, vTt: FloatArray, bJe: FloatArray, Jt: FloatArray) -> None:
    """Tool Jacobian from precomputed transforms, into ``Jt`` (6 x (n + 6)).

    ``Jt = [S_te blkdiag(vRb, vRb) bJe,  [[0, I], [I, -[vTt_p]x]]]`` with the rigid transport
    ``S_te = [[I, 0], [-[vRe eTt_p]x, I]]`` from the end-effector to the tool. Rows ``[omega_t; v_t]``
    in ``<v>``; columns ``[qdot, v, omega]``.
    """
    n = bJe.shape[1]
    Jt[:, :] = 0.0
    l0, l1, l2 = vTt[0, 3] - vTe[0, 3], vTt[1, 3] - vTe[1, 3], vTt[2, 3] - vTe[2, 3]
    for i in range(n):
        w0 = vRb[0, 0] * bJe[0, i] + vRb[0, 1] * bJe[1, i] + vRb[0, 2] * bJe[2, i]
        w1 = vRb[1, 0] * bJe[0, i] + vRb[1, 1] * bJe[1, i] + vRb[1, 2] * bJe[2, i]
        w2 = vRb[2, 0] * bJe[0, i] + vRb[2, 1] * bJe[1, i] + vRb[2, 2] * bJe[2, i]
        v0 = vRb[0, 0] * bJe[3, i] + vRb[0, 1] * bJe[4, i] + vRb[0, 2] * bJe[5, i]
        v1 = vRb[1, 0] * bJe[3, i] + vRb[1, 1] * bJe[4, i] + vRb[1, 2] * bJe[5, i]
        v2 = vRb[2, 0] * bJe[3, i] + vRb[2, 1] * bJe[4, i] + vRb[2, 2] * bJe[5, i]
        Jt[0, i], Jt[1, i], Jt[2, i] = w0, w1, w2
        # v_t = v_e + omega x (o_t - o_e) = v_e - [lever]x omega
        Jt[3, i] = v0 - (l1 * w2 - l2 * w1)
        Jt[4, i] = v1 - (l2 * w0 - l0 * w2)
        Jt[5, i] = v2 - (l0 * w1 - l1 * w0)
    p0, p1, p2 = vTt[0, 3], vTt[1, 3], vTt[2, 3]
    for r in range(3):
        Jt[r, n + 3 + r] = 1.0
        Jt[3 + r, n + r] = 1.0
    # -[p]x
    Jt[3, n + 4], Jt[3, n + 5] = p2, -p1
    Jt[4, n + 3], Jt[4, n + 5] = -p2, p0
    Jt[5, n + 3], Jt[5, n + 4] = p1, -p0


@dataclass(frozen=True)
class VelocityLimits:
    """Largest commanded speeds; ``None`` where the robot declares no limit."""

    joint: FloatArray | None = None  # [rad/s] per joint
    linear: float | None = None  # [m/s] largest vehicle linear speed component
    angular: float | None = None  # [rad/s] largest vehicle angular speed component


class RobotArrays(NamedTuple):
    """A robot as the compiled core reads it (see :meth:`Robot.pack`)."""

    dh_d: FloatArray  # (n,) [m]
    dh_a: FloatArray  # (n,) [m]
    dh_alpha: FloatArray  # (n,) [rad]
    joint_min: FloatArray  # (n,) [rad]
    joint_max: FloatArray  # (n,) [rad]
    vTb: FloatMatrix  # (4, 4)
    vRb: FloatMatrix  # (3, 3), contiguous
    eTt: FloatMatrix  # (4, 4)
    altitude_range: float  # [m]; NaN without an altitude sensor
    joint_speed_limit: FloatArray  # (n,) [rad/s]; inf where none
    linear_speed_limit: float  # [m/s]; inf for none
    angular_speed_limit: float  # [rad/s]; inf for none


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

    def pack(self) -> RobotArrays:
        """The robot as contiguous float64 arrays for the compiled core."""
        limits = self.velocity_limits
        n = self.joint_count
        joint_limit = np.full(n, math.inf) if limits.joint is None else np.asarray(limits.joint, dtype=np.float64)
        return RobotArrays(
            dh_d=np.ascontiguousarray(self.dh_d, dtype=np.float64),
            dh_a=np.ascontiguousarray(self.dh_a, dtype=np.float64),
            dh_alpha=np.ascontiguousarray(self.dh_alpha, dtype=np.float64),
            joint_min=np.ascontiguousarray(self.joint_min, dtype=np.float64),
            joint_max=np.ascontiguousarray(self.joint_max, dtype=np.float64),
            vTb=np.ascontiguousarray(self.vTb, dtype=np.float64),
            vRb=np.ascontiguousarray(self.vTb[:3, :3], dtype=np.float64),
            eTt=np.ascontiguousarray(self.eTt, dtype=np.float64),
            altitude_range=math.nan if self.altitude_range is None else float(self.altitude_range),
            joint_speed_limit=np.ascontiguousarray(joint_limit, dtype=np.float64),
            linear_speed_limit=math.inf if limits.linear is None else float(limits.linear),
            angular_speed_limit=math.inf if limits.angular is None else float(limits.angular),
        )

    def arm_kinematics(self, q: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Forward kinematics, geometric Jacobian and its derivatives.

        Args:
            q: joint positions [rad].

        Returns:
            ``(bTe, bJe, dJdq)``: the 4x4 end-effector pose in ``<b>``, the 6 x n Jacobian (rows
            ``[omega; v]`` in ``<b>``) and ``dJdq`` (n x 6 x n), ``dJdq[k] = d bJe / d q_k``.
        """
        jit.activate()
        n = self.joint_count
        bTe, bJe, dJdq = np.empty((4, 4)), np.empty((6, n)), np.empty((n, 6, n))
        dh_arm_kinematics_into(
            np.asarray(q, dtype=np.float64),
            self.dh_d,
            self.dh_a,
            self.dh_alpha,
            bTe,
            bJe,
            dJdq,
            np.empty((n, 3)),
            np.empty((n, 3)),
            True,
        )
        return bTe, bJe, dJdq

    def arm_link_origins(self, q: ArrayLike) -> FloatArray:
        """Origins of the base, every DH frame and the tool, in ``<b>`` ((n + 2) x 3) [m], for drawing."""
        jit.activate()
        return arm_frame_origins(np.asarray(q, dtype=np.float64), self.dh_d, self.dh_a, self.dh_alpha, self.eTt)

    def manipulability(self, q: ArrayLike) -> tuple[float, FloatArray]:
        """Manipulability ``mu = sqrt(det(bJe bJe^T))`` and its gradient (see :func:`manipulability_into`).

        Args:
            q: joint positions [rad].

        Returns:
            ``(mu, dmu_dq)``.
        """
        _, J, dJdq = self.arm_kinematics(q)
        gradient = np.empty(self.joint_count)
        return manipulability_into(J, dJdq, gradient), gradient

    def wTv(self, p: ArrayLike) -> FloatArray:
        """Vehicle pose in the world from ``p = [x, y, z, roll, pitch, yaw]``."""
        p = np.asarray(p, dtype=np.float64)
        return transform(rotation_from_rpy(p[3], p[4], p[5]), np.ascontiguousarray(p[:3]))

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
        """Jacobian of the tool velocity, 6 x (n + 6) (see :func:`tool_jacobian_into`).

        Args:
            q: joint positions [rad].
            p: vehicle pose; the Jacobian does not depend on it (it is expressed in ``<v>``).

        Returns:
            ``Jt`` with rows ``[omega_t; v_t]`` of the tool w.r.t. the world, in ``<v>``.
        """
        bTe, bJe, _ = self.arm_kinematics(q)
        vTe = self.vTb @ bTe
        Jt = np.empty((6, self.joint_count + 6))
        tool_jacobian_into(np.ascontiguousarray(self.vTb[:3, :3]), vTe, vTe @ self.eTt, bJe, Jt)
        return Jt


def mounting_transform(rpy: ArrayLike, xyz: ArrayLike) -> FloatArray:
    """Transform from a roll-pitch-yaw triple [rad] and an origin [m]."""
    roll, pitch, yaw = np.asarray(rpy, dtype=np.float64)
    return transform(rotation_from_rpy(roll, pitch, yaw), np.asarray(xyz, dtype=np.float64))
