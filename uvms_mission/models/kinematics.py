"""The per-step kinematics snapshot: everything the tasks read, computed once from the state.

Tasks never call the robot model themselves. At the top of each step the step loop fills one
:class:`Snapshot` (preallocated arrays, written in place by compiled kernels) and every task reads
from it. The parts only some tasks need are filled on demand, at most once per step: the tool
Jacobian (tool tasks), ``dJ/dq`` with the manipulability and its gradient (the manipulability task),
the altitude (altitude tasks, conditions and the logs of a robot with an altitude sensor).

:class:`Kinematics` is the same snapshot with names, for task types written in Python (plug-ins)
and for tests: ``kinematics.wRv``, ``kinematics.tool_jacobian``, ``kinematics.altitude``...
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from uvms_mission.base import jit
from uvms_mission.base.arrays import FloatArray, FloatMatrix
from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import rotation_from_rpy_into
from uvms_mission.models.environment import Environment, packed_ray_altitude
from uvms_mission.models.robot import (
    Robot,
    RobotArrays,
    dh_arm_derivatives_into,
    dh_arm_kinematics_into,
    manipulability_into,
    tool_jacobian_into,
)

# Which parts of a snapshot hold this step's values (Snapshot.ready).
FRAMES, TOOL_JACOBIAN, MANIPULABILITY, ALTITUDE = 0, 1, 2, 3
# What a task may need beyond the frames (a bit each; see Task.needs).
NEEDS_TOOL_JACOBIAN, NEEDS_MANIPULABILITY, NEEDS_ALTITUDE = 1, 2, 4


@dataclass(frozen=True)
class State:
    """The simulated state.

    Attributes:
        q: arm joint positions [rad].
        pose: vehicle pose ``[x, y, z, roll, pitch, yaw]`` in the world [m, rad].
        measured_velocity: body velocity ``[v, omega]`` actually applied in the previous step
            (command + disturbance) [m/s, rad/s]: a perfect velocity sensor with one step of delay.
    """

    q: FloatArray
    pose: FloatArray
    measured_velocity: FloatArray


class SeafloorArrays(NamedTuple):
    """A packed seafloor (:meth:`uvms_mission.models.environment.Seafloor.pack`)."""

    kind: int
    parameters: FloatArray
    grid: FloatMatrix


class Snapshot(NamedTuple):
    """One step's kinematics, in preallocated arrays (n joints); see :func:`new_snapshot`."""

    q: FloatArray  # (n,) arm joints [rad]
    pose: FloatArray  # (6,) vehicle [x, y, z, roll, pitch, yaw] in <w> [m, rad]
    measured_velocity: FloatArray  # (6,) applied body velocity of the previous step [m/s, rad/s]
    position_vehicle_in_world: FloatArray  # (3,) o_v [m]
    wRv: FloatArray  # (3, 3)
    vRw: FloatArray  # (3, 3)
    wTv: FloatArray  # (4, 4)
    bTe: FloatArray  # (4, 4) end-effector in the arm base
    bJe: FloatArray  # (6, n) rows [omega; v] in <b>
    dJdq: FloatArray  # (n, 6, n) d bJe / d q_k
    vTe: FloatArray  # (4, 4)
    vTt: FloatArray  # (4, 4)
    wTt: FloatArray  # (4, 4)
    tool_jacobian: FloatArray  # (6, n + 6) rows [omega_t; v_t] in <v>
    manipulability: FloatArray  # (1,) mu
    manipulability_gradient: FloatArray  # (n,) dmu/dq
    altitude: FloatArray  # (1,) [m]; NaN: no reading
    axes: FloatArray  # (n, 3) work: joint axes in <b>
    origins: FloatArray  # (n, 3) work: joint origins in <b>
    ready: NDArray[np.int64]  # (4,) 1 where FRAMES, TOOL_JACOBIAN, MANIPULABILITY, ALTITUDE hold this step


def new_snapshot(joints: int) -> Snapshot:
    """A snapshot's arrays for an arm of ``joints`` joints (nothing computed yet)."""
    n = joints
    return Snapshot(
        np.zeros(n),
        np.zeros(6),
        np.zeros(6),
        np.zeros(3),
        np.eye(3),
        np.eye(3),
        np.eye(4),
        np.eye(4),
        np.zeros((6, n)),
        np.zeros((n, 6, n)),
        np.eye(4),
        np.eye(4),
        np.eye(4),
        np.zeros((6, n + 6)),
        np.zeros(1),
        np.zeros(n),
        np.full(1, np.nan),
        np.zeros((n, 3)),
        np.zeros((n, 3)),
        np.zeros(4, dtype=np.int64),
    )


@kernel
def _multiply4_into(A: FloatArray, B: FloatArray, out: FloatArray) -> None:
    """``out = A B`` for rigid 4x4 transforms (last row ``[0, 0, 0, 1]``), without BLAS."""
    for r in range(3):
        for c in range(4):
            out[r, c] = A[r, 0] * B[0, c] + A[r, 1] * B[1, c] + A[r, 2] * B[2, c]
        out[r, 3] += A[r, 3]
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


def _frames_signature() -> Any:
    from numba import types

    vector = types.float64[::1]
    matrix = types.float64[:, ::1]
    return types.none(vector, vector, vector, matrix, matrix, snapshot_type(), vector, vector, vector)


@kernel(signature=_frames_signature)
def frames_part(
    dh_d: FloatArray,
    dh_a: FloatArray,
    dh_alpha: FloatArray,
    vTb: FloatArray,
    eTt: FloatArray,
    snapshot: Snapshot,
    q: FloatArray,
    pose: FloatArray,
    measured_velocity: FloatArray,
) -> None:
    """:func:`snapshot_frames` over the robot arrays it reads (a unit: the step loop calls it through a pointer)."""
    s = snapshot
    for i in range(q.size):
        s.q[i] = q[i]
    for i in range(6):
        s.pose[i] = pose[i]
        s.measured_velocity[i] = measured_velocity[i]
    for i in range(3):
        s.position_vehicle_in_world[i] = pose[i]
    for i in range(4):
        s.ready[i] = 0
    rotation_from_rpy_into(s.wRv, pose[3], pose[4], pose[5])
    for i in range(3):
        for j in range(3):
            s.vRw[i, j] = s.wRv[j, i]
            s.wTv[i, j] = s.wRv[i, j]
        s.wTv[i, 3] = pose[i]
    dh_arm_kinematics_into(s.q, dh_d, dh_a, dh_alpha, s.bTe, s.bJe, s.dJdq, s.axes, s.origins, False)
    _multiply4_into(vTb, s.bTe, s.vTe)
    _multiply4_into(s.vTe, eTt, s.vTt)
    _multiply4_into(s.wTv, s.vTt, s.wTt)
    s.ready[FRAMES] = 1


@kernel
def snapshot_frames(
    robot: RobotArrays, snapshot: Snapshot, q: FloatArray, pose: FloatArray, measured_velocity: FloatArray
) -> None:
    """Start a step: copy the state, compute the vehicle and arm frames and ``bJe``."""
    frames_part(robot.dh_d, robot.dh_a, robot.dh_alpha, robot.vTb, robot.eTt, snapshot, q, pose, measured_velocity)


def snapshot_type() -> Any:
    """The numba type of a :class:`Snapshot` (the same for every arm: only array sizes differ)."""
    import numba

    return numba.typeof(new_snapshot(1))


def _manipulability_signature() -> Any:
    import numba

    return numba.types.none(snapshot_type())


@kernel(signature=_manipulability_signature)
def manipulability_part(snapshot: Snapshot) -> None:
    """The manipulability and its gradient, from the frames of this step already in the snapshot."""
    s = snapshot
    dh_arm_derivatives_into(s.bTe, s.axes, s.origins, s.dJdq)
    s.manipulability[0] = manipulability_into(s.bJe, s.dJdq, s.manipulability_gradient)


@kernel
def snapshot_complete(
    robot: RobotArrays,
    seafloor: SeafloorArrays,
    snapshot: Snapshot,
    needs: int,
    reading_given: bool,
    altitude_reading: float,
    manipulability: Any,
    altitude: Any,
) -> None:
    """Fill the parts in ``needs`` (bits ``NEEDS_*``) not yet computed this step.

    ``manipulability`` and ``altitude`` compute those parts (:func:`manipulability_part`,
    :func:`~uvms_mission.models.environment.packed_ray_altitude`; compiled code passes them as function
    pointers, so that it does not carry their code). With ``reading_given``, ``altitude_reading``
    (NaN: no reading) comes from outside (a live link) and replaces the ray, for a robot with an
    altitude sensor.
    """
    s = snapshot
    if needs & NEEDS_TOOL_JACOBIAN and not s.ready[TOOL_JACOBIAN]:
        tool_jacobian_into(robot.vRb, s.vTe, s.vTt, s.bJe, s.tool_jacobian)
        s.ready[TOOL_JACOBIAN] = 1
    if needs & NEEDS_MANIPULABILITY and not s.ready[MANIPULABILITY]:
        manipulability(s)
        s.ready[MANIPULABILITY] = 1
    if needs & NEEDS_ALTITUDE and not s.ready[ALTITUDE]:
        if math.isnan(robot.altitude_range):
            s.altitude[0] = math.nan
        elif reading_given:
            s.altitude[0] = altitude_reading
        else:
            direction = np.empty(3)
            for i in range(3):
                direction[i] = -s.wRv[i, 2]
            s.altitude[0] = altitude(
                seafloor.kind,
                seafloor.parameters,
                seafloor.grid,
                s.position_vehicle_in_world,
                direction,
                robot.altitude_range,
            )
        s.ready[ALTITUDE] = 1


ALL_NEEDS = NEEDS_TOOL_JACOBIAN | NEEDS_MANIPULABILITY | NEEDS_ALTITUDE
# The snapshot (and Kinematics) attributes filled on demand, and the part each belongs to.
NEEDS_OF_ATTRIBUTE = {
    "tool_jacobian": NEEDS_TOOL_JACOBIAN,
    "manipulability": NEEDS_MANIPULABILITY,
    "manipulability_gradient": NEEDS_MANIPULABILITY,
    "dJdq": NEEDS_MANIPULABILITY,
    "altitude": NEEDS_ALTITUDE,
}


def needs_read_by(*functions: Any, owner: type | None = None) -> int:
    """The snapshot parts functions read (``NEEDS_*`` bits), found in their code and their callees'.

    Every attribute name the code uses counts (``snapshot.tool_jacobian``, ``kinematics.altitude``),
    in the functions and, recursively, in the functions and kernels they reach through their
    globals (and, with ``owner``, that class's methods): reading a part cannot go unnoticed, at
    the price of computing one that a name only resembles.
    """
    needs = 0
    seen: set[int] = set()
    pending = list(functions)
    while pending:
        current = pending.pop()
        current = getattr(current, "py_func", current)
        code = getattr(current, "__code__", None)
        if code is None or id(current) in seen:
            continue
        seen.add(id(current))
        namespace = getattr(current, "__globals__", {})
        codes = [code]
        while codes:
            code = codes.pop()
            for name in code.co_names:
                needs |= NEEDS_OF_ATTRIBUTE.get(name, 0)
                for value in (namespace.get(name), getattr(owner, name, None) if owner is not None else None):
                    if callable(value) and hasattr(getattr(value, "py_func", value), "__code__"):
                        pending.append(value)
            codes.extend(constant for constant in code.co_consts if hasattr(constant, "co_names"))
    return needs


def pack_seafloor(environment: Environment) -> SeafloorArrays:
    """The environment's seafloor as the compiled core reads it."""
    kind, parameters, grid = environment.seafloor.pack()
    return SeafloorArrays(kind, parameters, grid)


class Kinematics:
    """A snapshot with names, for task types written in Python and for tests.

    Attributes:
        robot: the robot model.
        environment: the scene (seafloor, named points).
        state: the state the snapshot was computed from.
        snapshot: the arrays (shared, not copied: valid for the step it was made in).
        wTv: vehicle pose in the world; ``wRv``, ``vRw`` its rotation and the inverse.
        bTe: end-effector in the arm base; ``bJe`` its Jacobian, ``dJdq`` the derivatives.
        vTe: end-effector in the vehicle frame; ``vTt``: the tool; ``wTt``: the tool in the world.
    """

    def __init__(self, robot: Robot, environment: Environment, state: State, snapshot: Snapshot) -> None:
        self.robot = robot
        self.environment = environment
        self.state = state
        self.snapshot = snapshot
        self.wRv, self.vRw, self.wTv = snapshot.wRv, snapshot.vRw, snapshot.wTv
        self.bTe, self.bJe, self.dJdq = snapshot.bTe, snapshot.bJe, snapshot.dJdq
        self.vTe, self.vTt, self.wTt = snapshot.vTe, snapshot.vTt, snapshot.wTt

    @classmethod
    def of(
        cls, robot: Robot, environment: Environment, state: State, altitude_reading: float | None = None
    ) -> Kinematics:
        """Compute every part of the snapshot of ``state`` (an ``altitude_reading`` replaces the ray)."""
        jit.activate()
        snapshot = new_snapshot(robot.joint_count)
        arrays = robot.pack()
        as_array = [np.ascontiguousarray(a, dtype=np.float64) for a in (state.q, state.pose, state.measured_velocity)]
        snapshot_frames(arrays, snapshot, *as_array)
        given = altitude_reading is not None
        reading = float(altitude_reading) if altitude_reading is not None else math.nan
        snapshot_complete(
            arrays,
            pack_seafloor(environment),
            snapshot,
            ALL_NEEDS,
            given,
            reading,
            manipulability_part,
            packed_ray_altitude,
        )
        return cls(robot, environment, State(*as_array), snapshot)

    @property
    def position_vehicle_in_world(self) -> FloatArray:
        """Vehicle origin ``o_v`` in ``<w>`` [m]."""
        return self.snapshot.position_vehicle_in_world

    @property
    def tool_jacobian(self) -> FloatArray:
        """``Jt`` (6 x 13): tool ``[omega; v]`` w.r.t. the world, in ``<v>``."""
        return self.snapshot.tool_jacobian

    @property
    def manipulability(self) -> tuple[float, FloatArray]:
        """``(mu, dmu_dq)`` of the arm."""
        return float(self.snapshot.manipulability[0]), self.snapshot.manipulability_gradient

    @property
    def altitude(self) -> float | None:
        """Altitude [m]: vertical component of the ray along ``-z_v`` to the seafloor.

        ``None`` when the robot has no altitude sensor or the ray hits nothing within its range.
        """
        value = float(self.snapshot.altitude[0])
        return None if math.isnan(value) else value
