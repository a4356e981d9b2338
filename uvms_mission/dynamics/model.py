"""The vehicle's equations of motion (Fossen 2021), in Fossen's own frames.

World: NED (x north, y east, z down); body: FRD (x forward, y starboard, z down). The state is
``eta = [x, y, z, phi, theta, psi]`` (position in NED, zyx Euler angles) and the body velocity
``nu = [u, v, w, p, q, r]``. With an irrotational current ``v_c`` (NED, constant in the world)::

    nu_r   = nu - [R^T v_c; 0]                                  relative to the water
    M      = M_RB + M_A
    C      = m2c(M_RB, nu_r) + m2c(M_A, nu_r)                   Coriolis-centripetal, both from M
    D      = diag(linear_damping) + diag(quadratic_damping * |nu_r|)
    g      = restoring forces of weight W at r_g and buoyancy B at r_b
    nu_dot = [(R^T v_c) x omega + R^T v_c'; 0] + M^-1 (tau - C nu_r - D nu_r - g)
    eta_dot = [R nu_1; T(phi, theta) nu_2]

``M_RB = [[m I, -m S(r_g)], [m S(r_g), I_g - m S(r_g)^2]]`` is the rigid body about the body
origin with its centre of gravity at ``r_g`` (Fossen eq. 3.44). ``m2c(M, nu)`` is Fossen's
parametrisation of C from a mass matrix: with ``a = M11 nu_1 + M12 nu_2`` and
``b = M21 nu_1 + M22 nu_2`` (of the symmetric part of M), ``C = [[0, -S(a)], [-S(a), -S(b)]]``,
skew-symmetric, so ``nu^T C(nu) nu = 0``. The first term of ``nu_dot`` is the rate of the
current seen in the rotating body frame: the relative velocity, not the ground velocity, obeys
the hydrodynamic equations. For a current that changes in the world (``v_c' != 0``, the
sinusoidal disturbances) its world acceleration joins it: the water's pressure gradient carries
a neutrally buoyant body with it (Froude-Krylov), and the added mass follows the relative
acceleration; for a constant current the term vanishes and this is Fossen's model exactly.
``M`` is constant: its inverse is computed once, and the acceleration is always solved with
``M`` on the left (never added mass as a force).

A model is packed into one float array (:func:`pack_model`, offsets ``MODEL_*``) for the kernels.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import rotation_from_rpy_into

FloatArray = NDArray[np.float64]

# Offsets of a packed model (pack_model).
MODEL_MASS_MATRIX = 0  # M = M_RB + M_A, 6x6 row-major
MODEL_INVERSE_MASS = 36  # M^-1, 6x6 row-major
MODEL_LINEAR_DAMPING = 72  # 6 [N s/m, N m s/rad]
MODEL_QUADRATIC_DAMPING = 78  # 6 [N s^2/m^2, N m s^2/rad^2]
MODEL_WEIGHT = 84  # W [N]
MODEL_BUOYANCY = 85  # B [N]
MODEL_CENTER_OF_GRAVITY = 86  # r_g, 3 [m] in FRD
MODEL_CENTER_OF_BUOYANCY = 89  # r_b, 3 [m] in FRD
MODEL_SIZE = 92


def skew_matrix(a: ArrayLike) -> FloatArray:
    """``S(a)``, the 3x3 matrix with ``S(a) b = a x b``."""
    x, y, z = np.asarray(a, dtype=np.float64)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rigid_body_mass(mass: float, center_of_gravity: ArrayLike, inertia_at_cg: ArrayLike) -> FloatArray:
    """``M_RB`` about the body origin for a CG at ``r_g`` (Fossen eq. 3.44).

    Args:
        mass: [kg].
        center_of_gravity: ``r_g`` [m], body frame.
        inertia_at_cg: 3x3 inertia about the CG, body axes [kg m^2].

    Returns:
        The 6x6 rigid-body mass matrix.
    """
    S = skew_matrix(center_of_gravity)
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[:3, 3:] = -mass * S
    M[3:, :3] = mass * S
    M[3:, 3:] = np.asarray(inertia_at_cg, dtype=np.float64) - mass * S @ S
    return M


def pack_model(
    rigid_body_mass_matrix: ArrayLike,
    added_mass: ArrayLike,
    linear_damping: ArrayLike,
    quadratic_damping: ArrayLike,
    weight: float,
    buoyancy: float,
    center_of_gravity: ArrayLike,
    center_of_buoyancy: ArrayLike,
) -> FloatArray:
    """One float array holding a model, for :func:`derivatives_into` (offsets ``MODEL_*``).

    Args:
        rigid_body_mass_matrix: ``M_RB`` (6x6), FRD.
        added_mass: ``M_A`` (6x6), FRD, positive definite.
        linear_damping: the 6 linear damping coefficients, positive (a force opposing motion).
        quadratic_damping: the 6 quadratic ones, positive.
        weight: ``W = m g`` [N].
        buoyancy: ``B = rho g V`` [N].
        center_of_gravity: ``r_g`` [m], FRD.
        center_of_buoyancy: ``r_b`` [m], FRD.
    """
    mass_matrix = np.asarray(rigid_body_mass_matrix, dtype=np.float64) + np.asarray(added_mass, dtype=np.float64)
    packed = np.zeros(MODEL_SIZE)
    packed[MODEL_MASS_MATRIX : MODEL_MASS_MATRIX + 36] = mass_matrix.ravel()
    packed[MODEL_INVERSE_MASS : MODEL_INVERSE_MASS + 36] = np.linalg.inv(mass_matrix).ravel()
    packed[MODEL_LINEAR_DAMPING : MODEL_LINEAR_DAMPING + 6] = linear_damping
    packed[MODEL_QUADRATIC_DAMPING : MODEL_QUADRATIC_DAMPING + 6] = quadratic_damping
    packed[MODEL_WEIGHT] = weight
    packed[MODEL_BUOYANCY] = buoyancy
    packed[MODEL_CENTER_OF_GRAVITY : MODEL_CENTER_OF_GRAVITY + 3] = center_of_gravity
    packed[MODEL_CENTER_OF_BUOYANCY : MODEL_CENTER_OF_BUOYANCY + 3] = center_of_buoyancy
    return packed


@kernel
def coriolis_into(mass_matrix: FloatArray, nu: FloatArray, C: FloatArray) -> None:
    """Fossen's ``m2c(M, nu)`` written into ``C`` (6x6); ``mass_matrix`` is 6x6 (its symmetric part is used)."""
    a = np.zeros(3)
    b = np.zeros(3)
    for i in range(3):
        for j in range(3):
            m11 = 0.5 * (mass_matrix[i, j] + mass_matrix[j, i])
            m12 = 0.5 * (mass_matrix[i, 3 + j] + mass_matrix[3 + j, i])
            m21 = 0.5 * (mass_matrix[3 + i, j] + mass_matrix[j, 3 + i])
            m22 = 0.5 * (mass_matrix[3 + i, 3 + j] + mass_matrix[3 + j, 3 + i])
            a[i] += m11 * nu[j] + m12 * nu[3 + j]
            b[i] += m21 * nu[j] + m22 * nu[3 + j]
    for i in range(6):
        for j in range(6):
            C[i, j] = 0.0
    # -S(x) as rows: [[0, x2, -x1], [-x2, 0, x0], [x1, -x0, 0]]
    for block_row, block_col, x in ((0, 3, a), (3, 0, a), (3, 3, b)):
        C[block_row + 0, block_col + 1] = x[2]
        C[block_row + 0, block_col + 2] = -x[1]
        C[block_row + 1, block_col + 0] = -x[2]
        C[block_row + 1, block_col + 2] = x[0]
        C[block_row + 2, block_col + 0] = x[1]
        C[block_row + 2, block_col + 1] = -x[0]


@kernel
def restoring_into(
    weight: float,
    buoyancy: float,
    center_of_gravity: FloatArray,
    center_of_buoyancy: FloatArray,
    roll: float,
    pitch: float,
    g: FloatArray,
) -> None:
    """Fossen's ``gvect``: the restoring forces and moments (body frame) into ``g`` (6)."""
    sth, cth = math.sin(pitch), math.cos(pitch)
    sphi, cphi = math.sin(roll), math.cos(roll)
    xg, yg, zg = center_of_gravity[0], center_of_gravity[1], center_of_gravity[2]
    xb, yb, zb = center_of_buoyancy[0], center_of_buoyancy[1], center_of_buoyancy[2]
    net = weight - buoyancy
    g[0] = net * sth
    g[1] = -net * cth * sphi
    g[2] = -net * cth * cphi
    g[3] = -(yg * weight - yb * buoyancy) * cth * cphi + (zg * weight - zb * buoyancy) * cth * sphi
    g[4] = (zg * weight - zb * buoyancy) * sth + (xg * weight - xb * buoyancy) * cth * cphi
    g[5] = -(xg * weight - xb * buoyancy) * cth * sphi - (yg * weight - yb * buoyancy) * sth


@kernel
def hydrodynamic_load_into(model: FloatArray, nu_r: FloatArray, roll: float, pitch: float, load: FloatArray) -> None:
    """``C(nu_r) nu_r + D(nu_r) nu_r + g(eta)`` into ``load`` (6): what the thrusters must balance."""
    mass_matrix = model[MODEL_MASS_MATRIX : MODEL_MASS_MATRIX + 36].reshape((6, 6))
    C = np.empty((6, 6))
    coriolis_into(mass_matrix, nu_r, C)
    restoring_into(
        model[MODEL_WEIGHT],
        model[MODEL_BUOYANCY],
        model[MODEL_CENTER_OF_GRAVITY : MODEL_CENTER_OF_GRAVITY + 3],
        model[MODEL_CENTER_OF_BUOYANCY : MODEL_CENTER_OF_BUOYANCY + 3],
        roll,
        pitch,
        load,
    )
    for i in range(6):
        damping = model[MODEL_LINEAR_DAMPING + i] + model[MODEL_QUADRATIC_DAMPING + i] * abs(nu_r[i])
        total = damping * nu_r[i]
        for j in range(6):
            total += C[i, j] * nu_r[j]
        load[i] += total


@kernel
def derivatives_into(
    model: FloatArray,
    eta: FloatArray,
    nu: FloatArray,
    current_ned: FloatArray,
    current_rate_ned: FloatArray,
    tau: FloatArray,
    nu_dot: FloatArray,
    eta_dot: FloatArray,
) -> None:
    """``nu_dot`` and ``eta_dot`` (6 each) of a packed model (see the module docstring).

    Args:
        model: a packed model (:func:`pack_model`).
        eta: ``[x, y, z, phi, theta, psi]`` in NED [m, rad].
        nu: body velocity ``[u, v, w, p, q, r]`` in FRD [m/s, rad/s].
        current_ned: water velocity in NED [m/s].
        current_rate_ned: its rate of change in the world [m/s^2] (0 for a constant current).
        tau: thrust and external wrench in FRD [N, N m].
        nu_dot: out, [m/s^2, rad/s^2].
        eta_dot: out.
    """
    roll, pitch, yaw = eta[3], eta[4], eta[5]
    R = np.empty((3, 3))
    rotation_from_rpy_into(R, roll, pitch, yaw)  # Fossen's Rzyx(phi, theta, psi): FRD to NED
    current_body = np.zeros(3)
    for i in range(3):
        for j in range(3):
            current_body[i] += R[j, i] * current_ned[j]
    nu_r = nu.copy()
    for i in range(3):
        nu_r[i] -= current_body[i]
    load = np.empty(6)
    hydrodynamic_load_into(model, nu_r, roll, pitch, load)
    for i in range(6):
        acceleration = 0.0
        for j in range(6):
            acceleration += model[MODEL_INVERSE_MASS + 6 * i + j] * (tau[j] - load[j])
        nu_dot[i] = acceleration
    p, q, r = nu[3], nu[4], nu[5]
    nu_dot[0] += current_body[1] * r - current_body[2] * q
    nu_dot[1] += current_body[2] * p - current_body[0] * r
    nu_dot[2] += current_body[0] * q - current_body[1] * p
    for i in range(3):
        nu_dot[i] += R[0, i] * current_rate_ned[0] + R[1, i] * current_rate_ned[1] + R[2, i] * current_rate_ned[2]
    for i in range(3):
        eta_dot[i] = R[i, 0] * nu[0] + R[i, 1] * nu[1] + R[i, 2] * nu[2]
    sphi, cphi = math.sin(roll), math.cos(roll)
    cth, tth = math.cos(pitch), math.tan(pitch)
    eta_dot[3] = p + sphi * tth * q + cphi * tth * r
    eta_dot[4] = cphi * q - sphi * r
    eta_dot[5] = (sphi * q + cphi * r) / cth


def model_from_mapping(model: Mapping[str, Any]) -> FloatArray:
    """A packed model from a mapping with the keys of Fossen-frame parameter sets.

    Keys: ``mass`` [kg], ``r_g`` and ``r_b`` [m], ``inertia_cg`` (3x3) [kg m^2], ``added_mass``
    (6x6), ``linear_damping`` and ``quadratic_damping`` (6, positive), ``weight`` and
    ``buoyancy`` [N]; all in FRD.
    """
    return pack_model(
        rigid_body_mass(float(model["mass"]), model["r_g"], model["inertia_cg"]),
        model["added_mass"],
        model["linear_damping"],
        model["quadratic_damping"],
        float(model["weight"]),
        float(model["buoyancy"]),
        model["r_g"],
        model["r_b"],
    )


def vehicle_acceleration(
    model: Mapping[str, Any], eta: ArrayLike, nu: ArrayLike, current: ArrayLike, tau: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """The vehicle's accelerations and pose rates, in Fossen's frames (NED world, FRD body).

    Args:
        model: ``mass``, ``r_g``, ``inertia_cg``, ``added_mass``, ``linear_damping``,
            ``quadratic_damping``, ``weight``, ``buoyancy``, ``r_b`` (see :func:`model_from_mapping`).
        eta: ``[x, y, z, phi, theta, psi]`` in NED [m, rad].
        nu: ``[u, v, w, p, q, r]`` in FRD [m/s, rad/s].
        current: water velocity in NED [m/s] (irrotational, constant in the world).
        tau: applied wrench in FRD [N, N m].

    Returns:
        ``(nu_dot, eta_dot)``.
    """
    nu_dot = np.empty(6)
    eta_dot = np.empty(6)
    derivatives_into(
        model_from_mapping(model),
        np.ascontiguousarray(eta, dtype=np.float64),
        np.ascontiguousarray(nu, dtype=np.float64),
        np.ascontiguousarray(current, dtype=np.float64),
        np.zeros(3),
        np.ascontiguousarray(tau, dtype=np.float64),
        nu_dot,
        eta_dot,
    )
    return nu_dot, eta_dot


def coriolis_matrix(mass_matrix: ArrayLike, nu: ArrayLike) -> FloatArray:
    """Fossen's ``m2c(M, nu)`` (6x6) as a new array (see :func:`coriolis_into`)."""
    C = np.empty((6, 6))
    coriolis_into(np.ascontiguousarray(mass_matrix, dtype=np.float64), np.ascontiguousarray(nu, dtype=np.float64), C)
    return C
