"""The site and the robot's body as Foxglove scene entities, from a run's scene (``scene.json``).

World entities: the seafloor as a triangle mesh over the sampled grid, the site's objects (rock
spheres, pipe cylinders) and named points with their labels. Robot entities are *frame-locked*:
each is drawn once in its own frame and follows it as the transforms move (a nominal box for the
vehicle, the mounting, one polyline per arm link from its frame back to the previous one along
the DH offsets, the tool offset). The altitude ray is per row (:class:`AltitudeRay`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from uvms_mission.export.frame_tree import ARM_BASE, TOOL, VEHICLE, WORLD, link_frame, quaternions_from_rotations
from uvms_mission.export.sdk import foxglove_sdk
from uvms_mission.viz.replay import VEHICLE_BOX

SEAFLOOR_COLOUR = (0.62, 0.55, 0.40, 1.0)
OBJECT_COLOUR = (0.45, 0.42, 0.40, 1.0)
POINT_COLOUR = (1.0, 0.85, 0.2, 1.0)
VEHICLE_COLOUR = (0.95, 0.75, 0.1, 0.8)
ARM_COLOUR = (0.85, 0.85, 0.9, 1.0)
RAY_COLOUR = (0.2, 0.9, 1.0, 1.0)
ARM_THICKNESS = 0.06  # [m]
POINT_SIZE = 0.12  # [m]
LABEL_SIZE = 0.25  # [m]
ALTITUDE_RAY_ID = "altitude_ray"


def _colour(m: Any, rgba: tuple[float, float, float, float]) -> Any:
    return m.Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _pose(m: Any, position: Any = (0.0, 0.0, 0.0), rotation: Any = None) -> Any:
    x, y, z, w = (0.0, 0.0, 0.0, 1.0) if rotation is None else quaternions_from_rotations(rotation).tolist()
    p = [float(v) for v in position]
    return m.Pose(position=m.Vector3(x=p[0], y=p[1], z=p[2]), orientation=m.Quaternion(x=x, y=y, z=z, w=w))


def _z_to(axis: Any) -> np.ndarray:
    """A rotation taking the z axis to the unit vector ``axis`` (cylinders are drawn along z)."""
    z = np.asarray(axis, dtype=np.float64)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _seafloor(m: Any, seafloor: dict[str, Any]) -> Any:
    xs, ys, heights = seafloor["x"], seafloor["y"], seafloor["z"]
    points = [
        m.Point3(x=float(x), y=float(y), z=float(heights[j][i])) for j, y in enumerate(ys) for i, x in enumerate(xs)
    ]
    columns = len(xs)
    indices: list[int] = []
    for j in range(len(ys) - 1):
        for i in range(columns - 1):
            corner = j * columns + i
            indices += [corner, corner + 1, corner + columns + 1, corner, corner + columns + 1, corner + columns]
    return m.TriangleListPrimitive(pose=_pose(m), points=points, color=_colour(m, SEAFLOOR_COLOUR), indices=indices)


def _object_entity(m: Any, obj: dict[str, Any]) -> Any:
    diameter = 2.0 * float(obj["radius"])
    if obj["shape"] == "cylinder" and obj.get("axis") is not None:
        length = max(float(obj.get("length") or 0.0), diameter)
        cylinder = m.CylinderPrimitive(
            pose=_pose(m, obj["centre"], _z_to(obj["axis"])),
            size=m.Vector3(x=diameter, y=diameter, z=length),
            bottom_scale=1.0,
            top_scale=1.0,
            color=_colour(m, OBJECT_COLOUR),
        )
        return m.SceneEntity(frame_id=WORLD, id=f"object/{obj['name']}", cylinders=[cylinder])
    sphere = m.SpherePrimitive(
        pose=_pose(m, obj["centre"]),
        size=m.Vector3(x=diameter, y=diameter, z=diameter),
        color=_colour(m, OBJECT_COLOUR),
    )
    return m.SceneEntity(frame_id=WORLD, id=f"object/{obj['name']}", spheres=[sphere])


def _point_entity(m: Any, name: str, position: list[float]) -> Any:
    size = m.Vector3(x=POINT_SIZE, y=POINT_SIZE, z=POINT_SIZE)
    label = [position[0], position[1], position[2] + 2 * POINT_SIZE]
    return m.SceneEntity(
        frame_id=WORLD,
        id=f"point/{name}",
        spheres=[m.SpherePrimitive(pose=_pose(m, position), size=size, color=_colour(m, POINT_COLOUR))],
        texts=[
            m.TextPrimitive(
                pose=_pose(m, label), billboard=True, font_size=LABEL_SIZE, color=_colour(m, POINT_COLOUR), text=name
            )
        ],
    )


def _polyline(m: Any, frame: str, entity_id: str, points: list[Any], colour: tuple[float, float, float, float]) -> Any:
    line = m.LinePrimitive(
        type=m.LinePrimitiveLineType.LineStrip,
        pose=_pose(m),
        thickness=ARM_THICKNESS,
        points=[m.Point3(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points],
        color=_colour(m, colour),
    )
    return m.SceneEntity(frame_id=frame, id=entity_id, frame_locked=True, lines=[line])


def _parent_origin(matrix: np.ndarray) -> np.ndarray:
    """The origin of a parent frame in its child's, for the child's pose ``matrix`` in the parent."""
    return -matrix[:3, :3].T @ matrix[:3, 3]


def _robot_entities(m: Any, robot: dict[str, Any]) -> list[Any]:
    length, width, height = VEHICLE_BOX
    body = m.CubePrimitive(pose=_pose(m), size=m.Vector3(x=length, y=width, z=height), color=_colour(m, VEHICLE_COLOUR))
    entities = [m.SceneEntity(frame_id=VEHICLE, id="robot/vehicle", frame_locked=True, cubes=[body])]
    entities.append(
        _polyline(m, ARM_BASE, "robot/mounting", [(0, 0, 0), _parent_origin(np.array(robot["vTb"]))], ARM_COLOUR)
    )
    for index, (d, a, alpha) in enumerate(zip(robot["dh_d"], robot["dh_a"], robot["dh_alpha"], strict=True)):
        # In link i's frame, whatever q_i: the DH offsets a (along x_i) then d (along z_{i-1}) lead back.
        corner = (-a, 0.0, 0.0)
        previous = (-a, -d * math.sin(alpha), -d * math.cos(alpha))
        entities.append(
            _polyline(m, link_frame(index + 1), f"robot/link_{index + 1}", [(0, 0, 0), corner, previous], ARM_COLOUR)
        )
    entities.append(_polyline(m, TOOL, "robot/tool", [(0, 0, 0), _parent_origin(np.array(robot["eTt"]))], ARM_COLOUR))
    return entities


def site_scene(scene: Mapping[str, Any], goal_names: list[str]) -> Any:
    """The ``foxglove.SceneUpdate`` of the site and the robot's body (sent once, and again to late clients).

    Args:
        scene: a run's scene (``scene.json``).
        goal_names: the goal and target frames to label (see :func:`~uvms_mission.export.frame_tree.goal_frames`).
    """
    m = foxglove_sdk().messages
    environment = scene.get("environment", {})
    entities = []
    if "seafloor" in environment:
        entities.append(m.SceneEntity(frame_id=WORLD, id="seafloor", triangles=[_seafloor(m, environment["seafloor"])]))
    entities += [_object_entity(m, obj) for obj in environment.get("objects", [])]
    entities += [_point_entity(m, name, position) for name, position in environment.get("points", {}).items()]
    for name in goal_names:
        label = m.TextPrimitive(
            pose=_pose(m, (0.0, 0.0, LABEL_SIZE)),
            billboard=True,
            font_size=LABEL_SIZE,
            color=_colour(m, POINT_COLOUR),
            text=name,
        )
        entities.append(m.SceneEntity(frame_id=name, id=f"label/{name}", frame_locked=True, texts=[label]))
    if "robot" in scene:
        entities += _robot_entities(m, scene["robot"])
    return m.SceneUpdate(entities=entities)


class AltitudeRay:
    """The altitude ray along ``-z_v`` from the vehicle origin, one ``foxglove.SceneUpdate`` per row.

    Its fixed parts are made once (a message copies what it is given).
    """

    def __init__(self) -> None:
        self._m = foxglove_sdk().messages
        self._pose = _pose(self._m)
        self._colour = _colour(self._m, RAY_COLOUR)
        self._origin = self._m.Point3(x=0.0, y=0.0, z=0.0)

    def message(self, distance: float, timestamp: Any) -> Any:
        """The ray ``distance`` [m] long at ``timestamp`` (NaN: no reading, no ray)."""
        m = self._m
        lines = []
        if math.isfinite(distance):
            end = m.Point3(x=0.0, y=0.0, z=-distance)
            line_type = m.LinePrimitiveLineType.LineList
            lines.append(
                m.LinePrimitive(
                    type=line_type, pose=self._pose, thickness=0.03, points=[self._origin, end], color=self._colour
                )
            )
        entity = m.SceneEntity(
            timestamp=timestamp, frame_id=VEHICLE, id=ALTITUDE_RAY_ID, frame_locked=True, lines=lines
        )
        return m.SceneUpdate(entities=[entity])
