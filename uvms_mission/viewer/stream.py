"""Streaming a recorded run to a live link (``uvms replay RUN_DIR --viewer``).

A run directory logs every ``log_every``-th step; the viewer draws frames at its own rate. The
stream sends :data:`FRAME_RATE` frames per second of wall time at the replay's speed (a frame every
``factor / FRAME_RATE`` of simulated time, see :func:`frame_step`), each interpolated between the
two logged rows around it: joints and position linearly, the attitude along the shortest rotation
between the two rows (interpolating roll, pitch and yaw would spin the vehicle round when the
yaw crosses +-pi). A frame's phase is the phase of the row before it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uvms_mission.base.arrays import FloatArray
from uvms_mission.errors import InputError, Problem
from uvms_mission.math.geometry import rotation_from_rpy, rotation_from_vector, rpy_from_rotation, versor_lemma
from uvms_mission.runs.reading import RunData
from uvms_mission.simulation.live import LiveLink

FRAME_RATE = 60.0  # [Hz] of wall time, about one frame of the viewer each
POSE_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw")


@dataclass(frozen=True)
class RecordedStates:
    """The logged states of a run.

    Attributes:
        t: time of every logged row [s], increasing.
        poses: vehicle poses ``[x, y, z, roll, pitch, yaw]`` [m, rad], one row each.
        joints: joint angles [rad], one row each.
        phases: the phase of every row.
    """

    t: FloatArray
    poses: FloatArray
    joints: FloatArray
    phases: list[str]

    @classmethod
    def from_run(cls, run: RunData) -> RecordedStates:
        """The states a run directory logged.

        Raises:
            InputError: ``results.csv`` lacks the pose or joint columns.
        """
        joint_names = run.joint_names()
        missing = [name for name in ("t", *POSE_COLUMNS) if not run.has(name)] + ([] if joint_names else ["q1"])
        if missing:
            raise InputError(
                [Problem(str(run.path / "results.csv"), 0, 0, "", f"no column {', '.join(missing)}: not a run table")]
            )
        return cls(
            t=np.asarray(run.t, dtype=float),
            poses=np.column_stack([run.columns[name] for name in POSE_COLUMNS]),
            joints=np.column_stack([run.columns[name] for name in joint_names]),
            phases=list(run.phases),
        )

    def at(self, t: float) -> tuple[FloatArray, FloatArray, str]:
        """The interpolated state at time ``t`` [s]: joints [rad], pose [m, rad] and phase.

        Times outside the logged span take the first or the last row.
        """
        last = len(self.t) - 1
        index = int(np.searchsorted(self.t, t, side="right")) - 1
        if index < 0:
            return self.joints[0], self.poses[0], self.phases[0]
        if index >= last:
            return self.joints[last], self.poses[last], self.phases[last]
        span = self.t[index + 1] - self.t[index]
        s = 0.0 if span <= 0.0 else (t - self.t[index]) / span
        before, after = self.poses[index], self.poses[index + 1]
        rotation_before = rotation_from_rpy(*before[3:])
        # versor_lemma(R0, R1) = rho with R1 = exp([rho]x) R0, so exp([s rho]x) R0 goes from R0 to R1.
        rho = versor_lemma(rotation_before, rotation_from_rpy(*after[3:]))
        rotation = rotation_from_vector(s * rho) @ rotation_before
        position = before[:3] + s * (after[:3] - before[:3])
        joints = self.joints[index] + s * (self.joints[index + 1] - self.joints[index])
        return joints, np.concatenate([position, rpy_from_rotation(rotation)]), self.phases[index]


def frame_step(factor: float) -> float:
    """Simulated time between frames [s] for a replay at ``factor`` times real time (0: unpaced)."""
    return (factor if factor > 0.0 else 1.0) / FRAME_RATE


def frame_times(end_time: float, step: float) -> FloatArray:
    """Times of the frames of a run ending at ``end_time`` [s]: every ``step`` [s], and the end."""
    count = math.floor(end_time / step + 1e-9)
    times = np.arange(count + 1, dtype=np.float64) * step
    return times if math.isclose(times[-1], end_time, abs_tol=1e-9) else np.append(times, end_time)


def stream_run(states: RecordedStates, link: LiveLink, step: float = 1.0 / FRAME_RATE) -> int:
    """Publish a recorded run to a link frame by frame (the link paces and sends).

    Args:
        states: the run's logged states.
        link: where the frames go (a :class:`~uvms_mission.viewer.link.ViewerLink`).
        step: simulated time between frames [s] (see :func:`frame_step`).

    Returns:
        The number of frames published.
    """
    times = frame_times(float(states.t[-1]), step)
    for t in times:
        joints, pose, phase = states.at(float(t))
        link.publish(float(t), joints, pose, phase)
    return len(times)
