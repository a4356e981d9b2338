"""The channels of a run in Foxglove: topics, schemas, and the messages of a row, a step or a phase.

One definition serves the MCAP file and the live server: both log onto these channels through a
Foxglove ``Context``, the file and the WebSocket server being its sinks. Time stamps are simulated
time in nanoseconds from the start of the run.

| topic | schema | per | what |
|---|---|---|---|
| ``/tf`` | ``foxglove.FrameTransforms`` | row | the frame tree (:mod:`~uvms_mission.export.frame_tree`) |
| ``/scene`` | ``foxglove.SceneUpdate`` | once | the site and the robot's body |
| ``/altitude_ray`` | ``foxglove.SceneUpdate`` | row | the altitude ray (robots with a sensor) |
| ``/phases`` | ``foxglove.Log`` | phase | each phase at its entry time |
| ``/arm/joint_states`` | ``foxglove.JointStates`` | row | ``q`` [rad] and commanded ``qdot`` [rad/s] |
| ``/vehicle/pose`` ... ``/tasks/activation`` | ``uvms_mission.*`` (JSON) | row | see :data:`NUMERIC_TOPICS` |
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.export.frame_tree import TOOL, FrameTree, compose, goal_frames, quaternion_from_rotation
from uvms_mission.export.scene_update import altitude_ray, site_scene
from uvms_mission.export.sdk import foxglove_sdk
from uvms_mission.geometry import rpy_from_rotation
from uvms_mission.run_result import POSE_NAMES, VELOCITY_NAMES
from uvms_mission.scene import robot_from_description

TF_TOPIC = "/tf"
SCENE_TOPIC = "/scene"
ALTITUDE_RAY_TOPIC = "/altitude_ray"
PHASES_TOPIC = "/phases"
JOINT_STATES_TOPIC = "/arm/joint_states"
SCHEMA_PREFIX = "uvms_mission."
LOG_NAME = "uvms_mission"


@dataclass(frozen=True)
class NumericTopic:
    """A topic of numbers from ``results.csv`` columns, one JSON object per row (Plot panels take them).

    Attributes:
        topic: the topic.
        schema: the JSON schema's title (prefixed with ``uvms_mission.``).
        prefix: the columns' common prefix, dropped in the field names.
        names: the columns after the prefix, in order; empty: every column with the prefix (``qdot``:
            those followed by a joint number).
        unit: what the numbers are, in which frame and unit (the schema's description).
    """

    topic: str
    schema: str
    prefix: str
    names: tuple[str, ...]
    unit: str

    def columns(self, available: Sequence[str]) -> list[tuple[str, str]]:
        """``(column, field)`` pairs of the columns present (dots in a field become ``_``: Plot paths split on dots)."""
        if self.names:
            wanted = [self.prefix + name for name in self.names]
            return [(c, c[len(self.prefix) :]) for c in wanted if c in available]
        chosen = [c for c in available if c.startswith(self.prefix) and len(c) > len(self.prefix)]
        if self.prefix == "qdot":
            chosen = [c for c in chosen if c[len(self.prefix) :].isdigit()]
        return [(c, c[len(self.prefix) :].replace(".", "_")) for c in chosen]


NUMERIC_TOPICS = (
    NumericTopic(
        "/vehicle/pose", "VehiclePose", "", POSE_NAMES, "x, y, z [m] and roll, pitch, yaw [rad] of <v> in <w>"
    ),
    NumericTopic("/tool/pose", "ToolPose", "tool_", POSE_NAMES, "x, y, z [m] and roll, pitch, yaw [rad] of <t> in <w>"),
    NumericTopic(
        "/vehicle/velocity_command",
        "VehicleVelocity",
        "",
        VELOCITY_NAMES,
        "commanded linear [m/s] and angular [rad/s] velocity of <v>, in <v>",
    ),
    NumericTopic(
        "/vehicle/measured_velocity",
        "VehicleVelocity",
        "measured_",
        VELOCITY_NAMES,
        "actual velocity of <v> (command plus current) [m/s, rad/s], in <v>",
    ),
    NumericTopic(
        "/vehicle/disturbance",
        "VehicleVelocity",
        "disturbance_",
        VELOCITY_NAMES,
        "the current's velocity [m/s, rad/s], in <v>",
    ),
    NumericTopic("/arm/joint_rate_command", "JointRates", "qdot", (), "commanded joint rates [rad/s]"),
    NumericTopic("/vehicle/altitude", "Altitude", "", ("altitude",), "altitude [m], null without a reading"),
    NumericTopic(
        "/control/velocity_scale", "VelocityScale", "", ("velocity_scale",), "command scaling into the limits (1: none)"
    ),
    NumericTopic("/tasks/value", "TaskValues", "x.", (), "each task's value, in its type's unit (uvms tasks)"),
    NumericTopic("/tasks/activation", "TaskActivations", "A.", (), "each task's total activation, 0 to 1"),
)
LIVE_TOPICS = ("/vehicle/pose", "/tool/pose")  # the numeric topics a live run has: what the step's state gives


def nanoseconds(t: float) -> int:
    """Simulated time ``t`` [s] as the integer nanoseconds of a log time."""
    return round(t * 1e9)


def _json_schema(topic: NumericTopic, fields: list[str]) -> dict[str, Any]:
    return {
        "title": SCHEMA_PREFIX + topic.schema,
        "description": topic.unit,
        "type": "object",
        "properties": {name: {"type": ["number", "null"]} for name in fields},
    }


def _number(value: float) -> float | None:
    return value if math.isfinite(value) else None


class RunChannels:
    """The channels of one run on a Foxglove context, and the logging of its messages.

    Attributes:
        tree: the frame tree of the run's robot and goals.
        topics: every topic logged onto, with its schema name.
    """

    def __init__(
        self,
        context: Any,
        scene: Mapping[str, Any],
        columns: Sequence[str],
        phase_actions: Mapping[str, str] | None = None,
    ) -> None:
        """Create the channels.

        Args:
            context: the ``foxglove.Context`` the sinks (file, server) are bound to.
            scene: the run's scene (``scene.json``): robot, site, tasks.
            columns: the ``results.csv`` columns the run has (a live run: the pose and joints only).
            phase_actions: each phase's action, for the phase log messages.
        """
        fox = foxglove_sdk()
        self._m = fox.messages
        self.scene = scene
        goals = goal_frames(list(scene.get("tasks", [])))
        self.tree = FrameTree(robot_from_description(dict(scene["robot"])), goals)
        self._goal_names = list(goals)
        self._phase_actions = dict(phase_actions or {})
        self.joint_names = [f"q{i + 1}" for i in range(self.tree.joint_count)]
        self._tf = fox.channels.FrameTransformsChannel(TF_TOPIC, context=context)
        self._scene = fox.channels.SceneUpdateChannel(SCENE_TOPIC, context=context)
        self._phases = fox.channels.LogChannel(PHASES_TOPIC, context=context)
        self._joints = fox.channels.JointStatesChannel(JOINT_STATES_TOPIC, context=context)
        self._ray = None
        if "altitude" in columns and scene["robot"].get("altitude_range") is not None:
            self._ray = fox.channels.SceneUpdateChannel(ALTITUDE_RAY_TOPIC, context=context)
        self._numeric: list[tuple[Any, list[tuple[str, str]]]] = []
        for topic in NUMERIC_TOPICS:
            pairs = topic.columns(columns)
            if pairs:
                schema = _json_schema(topic, [name for _, name in pairs])
                self._numeric.append((fox.Channel(topic.topic, schema=schema, context=context), pairs))
        self._by_topic = {channel.topic(): channel for channel, _ in self._numeric}
        self._channels = [self._tf, self._scene, self._phases, self._joints, *(c for c, _ in self._numeric)]
        if self._ray is not None:
            self._channels.append(self._ray)

    @property
    def topics(self) -> dict[str, str]:
        """Topic -> schema name of every channel."""
        return {channel.topic(): str(channel.schema_name()) for channel in self._channels}

    def has_subscribers(self) -> bool:
        """Whether a sink (a connected client, a file) takes the transforms."""
        return bool(self._tf.has_sinks())

    def _timestamp(self, log_time: int) -> Any:
        seconds, nanos = divmod(log_time, 1_000_000_000)
        return self._m.Timestamp(seconds, nanos)

    def log_scene(self, t: float) -> None:
        """The site and the robot's body at simulated time ``t`` [s]."""
        self._scene.log(site_scene(self.scene, self._goal_names), log_time=nanoseconds(t))

    def log_phase(self, t: float, name: str) -> None:
        """The entry into phase ``name`` at simulated time ``t`` [s]."""
        log_time = nanoseconds(t)
        action = self._phase_actions.get(name)
        text = f"phase {name}" + (f" (action {action})" if action else "") + f" entered at t = {t:.3f} s"
        message = self._m.Log(
            timestamp=self._timestamp(log_time), level=self._m.LogLevel.Info, message=text, name=LOG_NAME
        )
        self._phases.log(message, log_time=log_time)

    def log_state(self, t: float, q: ArrayLike, pose: ArrayLike, qdot: ArrayLike | None = None) -> None:
        """The transforms and joint states of a state at simulated time ``t`` [s] (and, live, the poses).

        Args:
            t: simulated time [s].
            q: joint angles [rad].
            pose: vehicle pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
            qdot: commanded joint rates [rad/s], when known.
        """
        m = self._m
        log_time = nanoseconds(t)
        stamp = self._timestamp(log_time)
        edges = self.tree.edges(q, pose)
        transforms = []
        for edge in edges:
            x, y, z, w = quaternion_from_rotation(edge.matrix[:3, :3])
            translation = edge.matrix[:3, 3]
            transforms.append(
                m.FrameTransform(
                    timestamp=stamp,
                    parent_frame_id=edge.parent,
                    child_frame_id=edge.child,
                    translation=m.Vector3(x=float(translation[0]), y=float(translation[1]), z=float(translation[2])),
                    rotation=m.Quaternion(x=x, y=y, z=z, w=w),
                )
            )
        self._tf.log(m.FrameTransforms(transforms=transforms), log_time=log_time)
        angles = np.asarray(q, dtype=np.float64)
        rates = None if qdot is None else np.asarray(qdot, dtype=np.float64)
        joints = [
            m.JointState(
                name=name,
                position=float(angles[i]),
                velocity=None if rates is None else _number(float(rates[i])),
            )
            for i, name in enumerate(self.joint_names)
        ]
        self._joints.log(m.JointStates(timestamp=stamp, joints=joints), log_time=log_time)
        if qdot is None:
            self._log_live_poses(log_time, np.asarray(pose, dtype=np.float64), compose(edges, TOOL))

    def _log_live_poses(self, log_time: int, pose: np.ndarray, wTt: np.ndarray) -> None:
        tool = np.concatenate([wTt[:3, 3], rpy_from_rotation(np.ascontiguousarray(wTt[:3, :3]))])
        for topic, values in (("/vehicle/pose", pose), ("/tool/pose", tool)):
            channel = self._by_topic.get(topic)
            if channel is not None:
                channel.log(dict(zip(POSE_NAMES, (float(v) for v in values), strict=True)), log_time=log_time)

    def log_row(self, t: float, row: Mapping[str, float]) -> None:
        """Every message of one logged row (``results.csv`` column -> value) at simulated time ``t`` [s]."""
        q = [row[name] for name in self.joint_names]
        pose = [row[name] for name in POSE_NAMES]
        rates = [row.get(f"qdot{i + 1}", math.nan) for i in range(self.tree.joint_count)]
        self.log_state(t, q, pose, rates)
        log_time = nanoseconds(t)
        for channel, pairs in self._numeric:
            channel.log({name: _number(float(row[column])) for column, name in pairs}, log_time=log_time)
        if self._ray is not None:
            altitude, roll, pitch = row["altitude"], row["roll"], row["pitch"]
            # The altitude is the vertical component of the ray along -z_v: d = h / (cos(roll) cos(pitch)).
            down = math.cos(roll) * math.cos(pitch)
            distance = altitude / down if down > 1e-9 else math.nan
            self._ray.log(altitude_ray(distance, self._timestamp(log_time)), log_time=log_time)

    def close(self) -> None:
        """Close every channel (a server's clients see them go)."""
        for channel in self._channels:
            channel.close()
