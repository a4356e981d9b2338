"""Decoding Foxglove messages in tests without the SDK that wrote them.

A protobuf channel carries its schema as a ``FileDescriptorSet`` (in the MCAP schema record, or
base64 in the WebSocket advertisement); ``google.protobuf`` builds the message class from it.
Poses are composed here with plain numpy from quaternions, independently of the export code.
"""

from __future__ import annotations

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory


def message_class(schema_name: str, schema_data: bytes):
    files = descriptor_pb2.FileDescriptorSet.FromString(schema_data)
    pool = descriptor_pool.DescriptorPool()
    for file in files.file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))


def rotation_from_quaternion(q) -> np.ndarray:
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def transform_matrix(transform) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3] = rotation_from_quaternion(transform.rotation)
    matrix[:3, 3] = [transform.translation.x, transform.translation.y, transform.translation.z]
    return matrix


def pose_in_root(transforms, frame: str) -> tuple[np.ndarray, str]:
    """The pose of ``frame`` in the root of a FrameTransforms message, and that root's name."""
    by_child = {t.child_frame_id: t for t in transforms.transforms}
    matrix = np.eye(4)
    while frame in by_child:
        edge = by_child[frame]
        matrix = transform_matrix(edge) @ matrix
        frame = edge.parent_frame_id
    return matrix, frame


def rpy_matrix(position, rpy) -> np.ndarray:
    """``aTb`` from a position and roll-pitch-yaw, ``R = Rz(yaw) Ry(pitch) Rx(roll)``, written out."""
    roll, pitch, yaw = rpy
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    matrix = np.eye(4)
    matrix[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    matrix[:3, 3] = position
    return matrix


def stamp_ns(timestamp) -> int:
    """A protobuf ``google.protobuf.Timestamp`` in nanoseconds."""
    return timestamp.seconds * 10**9 + timestamp.nanos
