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

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.dynamics.plant import WRENCH_AXES
from uvms_mission.export.frame_tree import TOOL, Edge, FrameTree, compose, goal_frames, quaternions_from_rotations
from uvms_mission.export.scene_update import AltitudeRay, site_scene
from uvms_mission.export.sdk import foxglove_sdk
from uvms_mission.math.geometry import rpy_from_rotation
from uvms_mission.runs.scene import robot_from_description
from uvms_mission.simulation.run_result import POSE_NAMES, VELOCITY_NAMES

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
        "the velocity TPIK 2 reads: the command plus the current, or the dynamic plant's [m/s, rad/s], in <v>",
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
    NumericTopic(
        "/vehicle/actual_velocity",
        "VehicleVelocity",
        "actual_",
        VELOCITY_NAMES,
        "the dynamic plant's body velocity of <v> [m/s, rad/s], in <v>",
    ),
    NumericTopic(
        "/vehicle/velocity_error",
        "VehicleVelocity",
        "velocity_error_",
        VELOCITY_NAMES,
        "the velocity controller's error, commanded minus actual [m/s, rad/s], in <v>",
    ),
    NumericTopic("/thrusters/force", "ThrusterForces", "thrust.", (), "each thruster's force [N]"),
    NumericTopic(
        "/thrusters/wrench",
        "Wrench",
        "wrench_",
        WRENCH_AXES,
        "the thrusters' force [N] and moment [N m] on <v>, in <v>",
    ),
    NumericTopic(
        "/thrusters/saturated", "ThrusterSaturation", "saturated.", (), "1 where a thruster's demand passed its limit"
    ),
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


def json_payloads(fields: Sequence[str], columns: Sequence[np.ndarray]) -> list[bytes]:
    """One JSON object ``{field: value}`` per row of the columns, encoded (many rows at once).

    A number is written as its shortest text that reads back as the same float (``repr``); a value
    that is not finite (an empty CSV cell) as ``null``.
    """
    keys = [json.dumps(name).replace("%", "%%") for name in fields]
    template = "{" + ",".join(f"{key}:%r" for key in keys) + "}"
    table = np.column_stack([np.asarray(column, dtype=np.float64) for column in columns])
    finite = np.logical_and.reduce(np.isfinite(table), axis=1)
    payloads = []
    for row, ok in zip(table.tolist(), finite.tolist(), strict=True):
        values = tuple(row) if ok else tuple(_JsonNumber(value) for value in row)
        payloads.append((template % values).encode())
    return payloads


class _JsonNumber(float):
    """A float whose ``repr`` is JSON: ``null`` when it is not finite."""

    def __repr__(self) -> str:
        return float.__repr__(self) if math.isfinite(self) else "null"


@dataclass(frozen=True)
class _Batch:
    """Rows made ready to log at once (the costly parts vectorised over the rows).

    Attributes:
        times: simulated time of each row [s].
        matrices: each row's transforms, ``(rows, edges, 4, 4)``, and ``quaternions`` their rotations.
        angles: each row's joint angles [rad]; ``rates`` the commanded joint rates [rad/s] (or None).
        payloads: each numeric channel with its encoded JSON object per row.
        ray_lengths: the altitude ray's length of each row [m] (None without a ray channel).
    """

    times: list[float]
    matrices: np.ndarray
    quaternions: np.ndarray
    angles: list[list[float]]
    rates: list[list[float]] | None
    payloads: list[tuple[Any, list[bytes]]]
    ray_lengths: list[float] | None


class RunChannels:
    """The channels of one run on a Foxglove context, and the logging of its messages.

    Attributes:
        tree: the frame tree of the run's robot and goals.
        joint_names: the joint columns, ``q1``...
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
            self._ray_message = AltitudeRay()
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

    def _log_transforms(self, log_time: int, stamp: Any, matrices: np.ndarray, quaternions: np.ndarray) -> None:
        m = self._m
        translations = matrices[:, :3, 3].tolist()
        transforms = [
            m.FrameTransform(
                timestamp=stamp,
                parent_frame_id=parent,
                child_frame_id=child,
                translation=m.Vector3(x=p[0], y=p[1], z=p[2]),
                rotation=m.Quaternion(x=r[0], y=r[1], z=r[2], w=r[3]),
            )
            for (parent, child), p, r in zip(self.tree.names, translations, quaternions.tolist(), strict=True)
        ]
        self._tf.log(m.FrameTransforms(transforms=transforms), log_time=log_time)

    def _log_joints(self, log_time: int, stamp: Any, q: list[float], qdot: list[float] | None) -> None:
        m = self._m
        joints = [
            m.JointState(name=name, position=q[i], velocity=None if qdot is None else _number(qdot[i]))
            for i, name in enumerate(self.joint_names)
        ]
        self._joints.log(m.JointStates(timestamp=stamp, joints=joints), log_time=log_time)

    def log_state(self, t: float, q: ArrayLike, pose: ArrayLike) -> None:
        """One live step at simulated time ``t`` [s]: transforms, joint angles, vehicle and tool poses.

        Args:
            t: simulated time [s].
            q: joint angles [rad].
            pose: vehicle pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
        """
        log_time = nanoseconds(t)
        stamp = self._timestamp(log_time)
        pose = np.asarray(pose, dtype=np.float64)
        matrices = self.tree.matrices(q, pose)[0]
        self._log_transforms(log_time, stamp, matrices, quaternions_from_rotations(matrices[:, :3, :3]))
        self._log_joints(log_time, stamp, np.asarray(q, dtype=np.float64).tolist(), None)
        wTt = compose([Edge(p, c, matrix) for (p, c), matrix in zip(self.tree.names, matrices, strict=True)], TOOL)
        tool = np.concatenate([wTt[:3, 3], rpy_from_rotation(np.ascontiguousarray(wTt[:3, :3]))])
        for topic, values in zip(LIVE_TOPICS, (pose, tool), strict=True):
            channel = self._by_topic.get(topic)
            if channel is not None:
                channel.log(dict(zip(POSE_NAMES, values.tolist(), strict=True)), log_time=log_time)

    def log_row(self, row: Mapping[str, float]) -> None:
        """One row a live run logged (``results.csv`` column -> value): every channel a file's row has.

        The row holds the columns the channels were created with; its time is ``row["t"]`` [s].
        """
        batch = self._batch({name: np.array([value], dtype=np.float64) for name, value in row.items()})
        self._log_batch_row(batch, 0)

    def log_rows(
        self,
        columns: Mapping[str, np.ndarray],
        phases: Sequence[tuple[float, str]] = (),
        before: Callable[[float], None] | None = None,
    ) -> int:
        """Every message of a recorded run, in time order: the scene, then the rows with the phase entries.

        Args:
            columns: ``results.csv`` column -> values, one per row (``t``, the pose and the joints at least).
            phases: ``(entry time [s], phase)`` of every phase entered, in order.
            before: called with each message's simulated time [s] before it is logged (real-time pacing).

        Returns:
            The number of rows logged.
        """
        batch = self._batch(columns)
        pending = list(phases)

        def entries_until(t: float) -> None:
            while pending and pending[0][0] <= t:
                entered_at, name = pending.pop(0)
                if before is not None:
                    before(entered_at)
                self.log_phase(entered_at, name)

        if before is not None:
            before(batch.times[0])
        self.log_scene(batch.times[0])
        for row, t in enumerate(batch.times):
            entries_until(t)
            if before is not None:
                before(t)
            self._log_batch_row(batch, row)
        entries_until(math.inf)  # entered after the last logged row
        return len(batch.times)

    def _batch(self, columns: Mapping[str, np.ndarray]) -> _Batch:
        # Many rows at once: the transforms and their quaternions, the JSON objects of the numbers.
        q = np.column_stack([columns[name] for name in self.joint_names])
        poses = np.column_stack([columns[name] for name in POSE_NAMES])
        matrices = self.tree.matrices(q, poses)
        return _Batch(
            times=np.asarray(columns["t"], dtype=np.float64).tolist(),
            matrices=matrices,
            quaternions=quaternions_from_rotations(matrices[..., :3, :3]),
            angles=q.tolist(),
            rates=self._joint_rates(columns),
            payloads=[
                (channel, json_payloads([name for _, name in pairs], [columns[column] for column, _ in pairs]))
                for channel, pairs in self._numeric
            ],
            ray_lengths=self._ray_lengths(columns) if self._ray is not None else None,
        )

    def _log_batch_row(self, batch: _Batch, row: int) -> None:
        log_time = nanoseconds(batch.times[row])
        stamp = self._timestamp(log_time)
        self._log_transforms(log_time, stamp, batch.matrices[row], batch.quaternions[row])
        self._log_joints(log_time, stamp, batch.angles[row], None if batch.rates is None else batch.rates[row])
        for channel, texts in batch.payloads:
            channel.log(texts[row], log_time=log_time)
        if self._ray is not None and batch.ray_lengths is not None:
            self._ray.log(self._ray_message.message(batch.ray_lengths[row], stamp), log_time=log_time)

    def _joint_rates(self, columns: Mapping[str, np.ndarray]) -> list[list[float]] | None:
        """The commanded joint rates of every row [rad/s], or None for a run that did not log them."""
        qdot_names = [f"qdot{i + 1}" for i in range(self.tree.joint_count)]
        if not all(name in columns for name in qdot_names):
            return None
        return np.column_stack([columns[name] for name in qdot_names]).tolist()

    @staticmethod
    def _ray_lengths(columns: Mapping[str, np.ndarray]) -> list[float]:
        # The altitude is the vertical component of the ray along -z_v: d = h / (cos(roll) cos(pitch)).
        down = np.cos(columns["roll"]) * np.cos(columns["pitch"])
        with np.errstate(divide="ignore", invalid="ignore"):
            lengths = np.where(down > 1e-9, np.asarray(columns["altitude"], dtype=np.float64) / down, np.nan)
        return lengths.tolist()

    def close(self) -> None:
        """Close every channel (a server's clients see them go)."""
        for channel in self._channels:
            channel.close()
