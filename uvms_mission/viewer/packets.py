"""The datagrams of the course's Unity viewer: arm joints, vehicle pose in Unity's frame, altitude.

The viewer listens for two packets per control step and may answer with one:

- the **arm packet**: the seven joint angles ``q1..q7`` [rad] in order, as seven little-endian
  float32 (28 bytes); no conversion;
- the **vehicle packet**: the vehicle pose in Unity's coordinates, six little-endian float32
  (24 bytes), computed from the world pose ``[x, y, z, roll, pitch, yaw]`` as the course does:

  1. ``R_unity = wuRw @ wRv @ vRvu`` with ``wuRw = rotation(0, -pi/2, pi/2)`` (our world to
     Unity's world axes) and ``vRvu = rotation(-pi/2, 0, -pi/2)`` (Unity's vehicle axes to our
     vehicle frame), ``rotation(r, p, y) = Rz(y) Ry(p) Rx(r)``;
  2. its roll, pitch and yaw ``(r_u, p_u, y_u)`` by the course's decomposition
     (:func:`~uvms_mission.math.geometry.rpy_from_rotation`, the same formulas and the same
     pitch = +-pi/2 branch);
  3. ``t_unity = wuRw @ o_v``, the vehicle origin in Unity's world axes;
  4. the packet ``[t_unity[0], -t_unity[1], t_unity[2], -r_u, p_u, -y_u]``: the sign flips turn
     the right-handed result into Unity's left-handed frame;

- the **altitude packet** (viewer to us): one little-endian float32, the distance [m] the viewer's
  downward range sensor measures on its own terrain, ``100`` meaning no hit.

Every function here is pure: bytes in, numbers out, no sockets.
"""

from __future__ import annotations

import math
import struct

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.base.arrays import FloatArray
from uvms_mission.math.geometry import rotation_from_rpy, rpy_from_rotation

ARM_JOINTS = 7
ARM_FORMAT = "<7f"  # q1..q7 [rad]
VEHICLE_FORMAT = "<6f"  # Unity position [m] and angles [rad], see the module docstring
ALTITUDE_FORMAT = "<f"  # [m]
ALTITUDE_NO_HIT = 100.0  # what the viewer sends when its range sensor hits nothing [m]

UNITY_WORLD_FROM_WORLD = rotation_from_rpy(0.0, -math.pi / 2, math.pi / 2)  # wuRw
VEHICLE_FROM_UNITY_VEHICLE = rotation_from_rpy(-math.pi / 2, 0.0, -math.pi / 2)  # vRvu
# Unity is left-handed: the packet flips the sign of its y coordinate, its roll and its yaw.
_UNITY_SIGNS = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


def arm_packet(q: ArrayLike) -> bytes:
    """The arm packet of joint angles ``q`` [rad] (7 values)."""
    return struct.pack(ARM_FORMAT, *np.asarray(q, dtype=float).reshape(ARM_JOINTS))


def joints_from_arm_packet(data: bytes) -> FloatArray:
    """The joint angles [rad] an arm packet carries (float32 values, widened)."""
    return np.array(struct.unpack(ARM_FORMAT, data))


def vehicle_packet_values(pose: ArrayLike) -> FloatArray:
    """The six values of the vehicle packet of a world pose, in float64 before the float32 cast.

    Args:
        pose: ``[x, y, z, roll, pitch, yaw]`` of the vehicle in the world [m, rad].

    Returns:
        ``[t_unity[0], -t_unity[1], t_unity[2], -r_u, p_u, -y_u]`` (see the module docstring).
    """
    pose = np.asarray(pose, dtype=float).reshape(6)
    rotation_in_unity = UNITY_WORLD_FROM_WORLD @ rotation_from_rpy(*pose[3:]) @ VEHICLE_FROM_UNITY_VEHICLE
    position_in_unity = UNITY_WORLD_FROM_WORLD @ pose[:3]
    return _UNITY_SIGNS * np.concatenate([position_in_unity, rpy_from_rotation(rotation_in_unity)])


def vehicle_packet(pose: ArrayLike) -> bytes:
    """The vehicle packet (24 bytes) of a world pose ``[x, y, z, roll, pitch, yaw]`` [m, rad]."""
    return struct.pack(VEHICLE_FORMAT, *vehicle_packet_values(pose))


def pose_from_vehicle_packet(data: bytes | ArrayLike) -> FloatArray:
    """The world pose a vehicle packet describes: the inverse of :func:`vehicle_packet_values`.

    Args:
        data: the 24-byte datagram, or its six values.

    Returns:
        ``[x, y, z, roll, pitch, yaw]`` [m, rad], angles by :func:`~uvms_mission.math.geometry.rpy_from_rotation`
        (at pitch = +-pi/2 only their combination is defined, as for any roll-pitch-yaw triple).
    """
    values = np.array(struct.unpack(VEHICLE_FORMAT, data)) if isinstance(data, bytes) else np.asarray(data, float)
    unity = _UNITY_SIGNS * values.reshape(6)
    rotation_in_unity = rotation_from_rpy(*unity[3:])
    rotation_in_world = UNITY_WORLD_FROM_WORLD.T @ rotation_in_unity @ VEHICLE_FROM_UNITY_VEHICLE.T
    return np.concatenate([UNITY_WORLD_FROM_WORLD.T @ unity[:3], rpy_from_rotation(rotation_in_world)])


def altitude_packet(distance: float) -> bytes:
    """An altitude packet, as the viewer sends it (``100`` = no hit) [m]."""
    return struct.pack(ALTITUDE_FORMAT, distance)


def altitude_from_packet(data: bytes) -> float | None:
    """The distance an altitude packet carries [m]; ``None`` for a datagram of the wrong size."""
    if len(data) != struct.calcsize(ALTITUDE_FORMAT):
        return None
    return float(struct.unpack(ALTITUDE_FORMAT, data)[0])
