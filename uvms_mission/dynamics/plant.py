"""The compiled dynamic plant: what the step loop calls once per step, over plain arrays.

The step loop hands the plant the kinematic layer's command ``ydot = [qdot (n), v, omega]``
(body velocity in the product's vehicle frame ``<v>``, FLU), the current in the product's world
and the pose; :func:`advance` runs ``sub_steps`` sub-steps of, in order: the velocity
controller on the body velocity relative to the water, the thrust allocation with saturation,
the thrusters' lag, the vehicle's equations of motion (fourth-order Runge-Kutta in NED/FRD, the
wrench held over the sub-step, the current interpolated linearly from the previous step's
value, its world acceleration included) and the arm's joint servo. It returns the new pose,
joints and actual velocities in the product's frames and one row of log entries
(:func:`plant_columns`). Everything it needs is packed once by :func:`pack_plant`:

- ``parameters`` (float64): the packed model, then ``kp (6), ki (6), controlled (6)``, the
  configuration matrix ``B`` (6 x k), the allocation ``A`` (k x 6), ``force_min (k),
  force_max (k), time_constant (k)``, the servo's time constant and speed limits (n), and the
  divergence bounds on the linear and angular speed.
- ``integers`` (int64): ``[n joints, k thrusters, sub_steps, feed_forward]``.
- ``plant_state`` (float64, changed in place): ``nu (6, FRD), integral (6), the previous
  step's current (3, NED), whether there is one (1), thrust (k), joint rates (n)``.

A non-zero return code says what diverged (:func:`plant_failure`); the outputs are then not
to be used.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uvms_mission.base.jit import kernel
from uvms_mission.dynamics.controller import integrate_error_into, pi_command_into, servo_into
from uvms_mission.dynamics.frames import eta_from_pose, eta_from_pose_into, flip_into, pose_from_eta_into
from uvms_mission.dynamics.model import (
    MODEL_SIZE,
    derivatives_into,
    hydrodynamic_load_into,
    pack_model,
)
from uvms_mission.dynamics.profile import DynamicPlant, VehicleProfile
from uvms_mission.dynamics.thrusters import allocate_into, allocation_matrix, lag_into
from uvms_mission.math.geometry import rotation_from_rpy_into
from uvms_mission.models.disturbances import total_disturbance

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

# Return codes of advance().
OK = 0
VELOCITY_NOT_FINITE = 1
POSE_NOT_FINITE = 2
LINEAR_SPEED_BEYOND_BOUND = 3
ANGULAR_SPEED_BEYOND_BOUND = 4
PITCH_AT_SINGULARITY = 5
JOINTS_NOT_FINITE = 6
COMMAND_NOT_FINITE = 7

# A vehicle this fast has diverged (the model is not meant for it): [m/s], [rad/s].
DIVERGED_LINEAR_SPEED = 100.0
DIVERGED_ANGULAR_SPEED = 100.0
# plant_state: nu (6), integral (6), previous current (3), has a previous current (1), then thrust and joint rates.
STATE_HEAD = 16
# |cos(pitch)| below this: the Euler-angle rates are singular.
PITCH_SINGULARITY_COS = 1e-6

VELOCITY_AXES = ("vx", "vy", "vz", "wx", "wy", "wz")
WRENCH_AXES = ("fx", "fy", "fz", "mx", "my", "mz")

_FAILURES = {
    VELOCITY_NOT_FINITE: "the vehicle velocity is not finite",
    POSE_NOT_FINITE: "the vehicle pose is not finite",
    LINEAR_SPEED_BEYOND_BOUND: f"the vehicle speed exceeds {DIVERGED_LINEAR_SPEED:g} m/s",
    ANGULAR_SPEED_BEYOND_BOUND: f"the vehicle angular rate exceeds {DIVERGED_ANGULAR_SPEED:g} rad/s",
    PITCH_AT_SINGULARITY: "the vehicle pitch reached +-90 degrees (the roll-pitch-yaw rates are singular)",
    JOINTS_NOT_FINITE: "the arm joints or their rates are not finite",
    COMMAND_NOT_FINITE: "the commanded velocity or the current is not finite",
}


def plant_failure(code: int) -> str:
    """What a non-zero return code of :func:`advance` means: the quantity that diverged."""
    return _FAILURES.get(code, f"unknown plant failure code {code}")


@kernel
def _runge_kutta_into(
    model: FloatArray,
    eta: FloatArray,
    nu: FloatArray,
    current_ned: FloatArray,
    current_rate_ned: FloatArray,
    wrench: FloatArray,
    h: float,
) -> None:
    """One classical Runge-Kutta step of ``(eta, nu)`` over ``h``; wrench and current rate held, the current linear."""
    k_nu = np.empty((4, 6))
    k_eta = np.empty((4, 6))
    eta_stage = eta.copy()
    nu_stage = nu.copy()
    current_stage = current_ned.copy()
    for stage in range(4):
        if stage > 0:
            fraction = h if stage == 3 else 0.5 * h
            for i in range(6):
                eta_stage[i] = eta[i] + fraction * k_eta[stage - 1, i]
                nu_stage[i] = nu[i] + fraction * k_nu[stage - 1, i]
            for i in range(3):
                current_stage[i] = current_ned[i] + fraction * current_rate_ned[i]
        derivatives_into(model, eta_stage, nu_stage, current_stage, current_rate_ned, wrench, k_nu[stage], k_eta[stage])
    for i in range(6):
        eta[i] += h / 6.0 * (k_eta[0, i] + 2.0 * k_eta[1, i] + 2.0 * k_eta[2, i] + k_eta[3, i])
        nu[i] += h / 6.0 * (k_nu[0, i] + 2.0 * k_nu[1, i] + 2.0 * k_nu[2, i] + k_nu[3, i])


def advance_signature() -> Any:
    """The numba signature of :func:`advance` (a unit: the step loop calls it through a pointer)."""
    from numba import types

    vector = types.float64[::1]
    return types.int64(
        vector, types.int64[::1], vector, vector, vector, vector, vector, types.float64, vector, vector, vector, vector
    )


@kernel(inline=True)
def _parameter_views(parameters: FloatArray, n: int, k: int) -> tuple[Any, ...]:
    """The sections of ``parameters`` (the layout :func:`_packed_parameters` writes), as views."""
    model = parameters[:MODEL_SIZE]
    offset = MODEL_SIZE
    kp = parameters[offset : offset + 6]
    ki = parameters[offset + 6 : offset + 12]
    controlled = parameters[offset + 12 : offset + 18]
    offset += 18
    B = parameters[offset : offset + 6 * k].reshape((6, k))
    offset += 6 * k
    A = parameters[offset : offset + 6 * k].reshape((k, 6))
    offset += 6 * k
    force_min = parameters[offset : offset + k]
    force_max = parameters[offset + k : offset + 2 * k]
    time_constants = parameters[offset + 2 * k : offset + 3 * k]
    offset += 3 * k
    servo_time_constant = parameters[offset]
    speed_limits = parameters[offset + 1 : offset + 1 + n]
    offset += 1 + n
    bounds = parameters[offset : offset + 2]  # the divergence bounds on the linear and angular speed
    return (
        model,
        kp,
        ki,
        controlled,
        B,
        A,
        force_min,
        force_max,
        time_constants,
        servo_time_constant,
        speed_limits,
        bounds,
    )


@kernel(inline=True)
def _inputs_finite(command: FloatArray, current_world: FloatArray) -> bool:
    """Whether the commanded velocity and the current are finite."""
    finite = True
    for i in range(command.size):
        finite = finite and math.isfinite(command[i])
    for i in range(3):
        finite = finite and math.isfinite(current_world[i])
    return finite


@kernel(inline=True)
def _current_over_step_into(
    plant_state: FloatArray, current_world: FloatArray, dt: float, current_ned: FloatArray, current_rate: FloatArray
) -> None:
    """The current at the start of the step and its rate over it (NED), from the previous step's value.

    The current is interpolated linearly from the previous step's value to this one's; the
    first step has no earlier current to change from. ``plant_state`` keeps this step's value.
    """
    previous_current = plant_state[12:15]
    current_end = np.empty(3)
    flip_into(current_world, current_end)
    if plant_state[15] == 0.0:
        for i in range(3):
            previous_current[i] = current_end[i]
        plant_state[15] = 1.0
    for i in range(3):
        current_ned[i] = previous_current[i]
        current_rate[i] = (current_end[i] - previous_current[i]) / dt
        previous_current[i] = current_end[i]


@kernel
def _wrench_into(B: FloatArray, forces: FloatArray, wrench: FloatArray) -> None:
    """The thrusters' wrench ``B f`` (FRD) [N, N m]."""
    for i in range(6):
        total = 0.0
        for j in range(forces.size):
            total += B[i, j] * forces[j]
        wrench[i] = total


@kernel(inline=True)
def _divergence(eta: FloatArray, nu: FloatArray, q: FloatArray, rates: FloatArray, bounds: FloatArray) -> int:
    """0, or the code of the first quantity that diverged over a sub-step (:func:`plant_failure`)."""
    linear = math.sqrt(nu[0] ** 2 + nu[1] ** 2 + nu[2] ** 2)
    angular = math.sqrt(nu[3] ** 2 + nu[4] ** 2 + nu[5] ** 2)
    if not (math.isfinite(linear) and math.isfinite(angular)):
        return VELOCITY_NOT_FINITE
    for i in range(6):
        if not math.isfinite(eta[i]):
            return POSE_NOT_FINITE
    if linear > bounds[0]:
        return LINEAR_SPEED_BEYOND_BOUND
    if angular > bounds[1]:
        return ANGULAR_SPEED_BEYOND_BOUND
    if abs(math.cos(eta[4])) < PITCH_SINGULARITY_COS:
        return PITCH_AT_SINGULARITY
    for i in range(q.size):
        if not (math.isfinite(q[i]) and math.isfinite(rates[i])):
            return JOINTS_NOT_FINITE
    return OK


@kernel(inline=True)
def _controller_wrench_into(
    views: tuple[Any, ...],
    integers: IntArray,
    plant_state: FloatArray,
    eta: FloatArray,
    reference: FloatArray,
    current_ned: FloatArray,
    h: float,
    saturated: FloatArray,
    wrench: FloatArray,
) -> None:
    """One sub-step of the velocity controller and the thrusters: the mean wrench (FRD) over it.

    The PI controller acts on the error of the body velocity; its feed-forward takes the
    hydrodynamic load at the velocity relative to the water. The allocation saturates (a thruster
    that did is flagged in ``saturated``); the integral stops while it does; the thrusters lag.
    """
    k = integers[1]
    model, kp, ki, controlled, B, A, force_min, force_max, time_constants, _, _, _ = views
    nu = plant_state[0:6]
    integral = plant_state[6:12]
    forces = plant_state[STATE_HEAD : STATE_HEAD + k]
    roll, pitch = eta[3], eta[4]
    R = np.empty((3, 3))
    rotation_from_rpy_into(R, roll, pitch, eta[5])
    error = np.empty(6)
    relative_reference = np.empty(6)
    for i in range(6):
        error[i] = reference[i] - nu[i]
        relative_reference[i] = reference[i]
    # The current in the body frame is R^T current.
    for i in range(3):
        relative_reference[i] -= R[0, i] * current_ned[0] + R[1, i] * current_ned[1] + R[2, i] * current_ned[2]
    load = np.zeros(6)
    if integers[3] != 0:  # feed-forward
        hydrodynamic_load_into(model, relative_reference, roll, pitch, load)
    tau = np.empty(6)
    pi_command_into(kp, ki, integral, error, load, controlled, tau)
    thrust_commands = np.empty(k)
    flags = np.empty(k)
    scale = allocate_into(A, tau, force_min, force_max, thrust_commands, flags)
    for i in range(k):
        saturated[i] = max(saturated[i], flags[i])
    if scale >= 1.0:
        integrate_error_into(integral, error, controlled, h)
    mean = np.empty(k)
    lag_into(forces, thrust_commands, time_constants, h, mean)
    _wrench_into(B, mean, wrench)


@kernel(inline=True)
def _sub_steps(
    views: tuple[Any, ...],
    integers: IntArray,
    plant_state: FloatArray,
    eta: FloatArray,
    reference: FloatArray,
    joint_commands: FloatArray,
    current_ned: FloatArray,
    current_rate: FloatArray,
    dt: float,
    q_out: FloatArray,
    saturated: FloatArray,
) -> int:
    """The step's sub-steps: controller and thrusters, the vehicle's motion, the arm's servo.

    Returns:
        0, or the failure code of the first divergence (the state is then not to be used).
    """
    n, k, sub_steps = integers[0], integers[1], integers[2]
    model, _, _, _, _, _, _, _, _, servo_time_constant, speed_limits, bounds = views
    nu = plant_state[0:6]
    rates = plant_state[STATE_HEAD + k : STATE_HEAD + k + n]
    h = dt / sub_steps
    wrench = np.empty(6)
    for _ in range(sub_steps):
        _controller_wrench_into(views, integers, plant_state, eta, reference, current_ned, h, saturated, wrench)
        if abs(math.cos(eta[4])) < PITCH_SINGULARITY_COS:
            return PITCH_AT_SINGULARITY
        _runge_kutta_into(model, eta, nu, current_ned, current_rate, wrench, h)
        servo_into(rates, joint_commands, speed_limits, servo_time_constant, h, q_out)
        for i in range(3):
            current_ned[i] += h * current_rate[i]
        code = _divergence(eta, nu, q_out, rates, bounds)
        if code != OK:
            return code
    return OK


@kernel(inline=True)
def _outputs_into(
    views: tuple[Any, ...],
    integers: IntArray,
    plant_state: FloatArray,
    eta: FloatArray,
    command: FloatArray,
    saturated: FloatArray,
    pose_out: FloatArray,
    velocity_out: FloatArray,
    log_out: FloatArray,
) -> None:
    """The step's results in the product's frames: pose, actual velocities and the log row."""
    n, k = integers[0], integers[1]
    B = views[4]
    forces = plant_state[STATE_HEAD : STATE_HEAD + k]
    rates = plant_state[STATE_HEAD + k : STATE_HEAD + k + n]
    pose_from_eta_into(eta, pose_out)
    actual = np.empty(6)
    flip_into(plant_state[0:6], actual)
    for i in range(n):
        velocity_out[i] = rates[i]
    for i in range(6):
        velocity_out[n + i] = actual[i]
        log_out[i] = actual[i]
        log_out[6 + i] = command[n + i] - actual[i]
    for j in range(k):
        log_out[12 + j] = forces[j]
        log_out[18 + k + j] = saturated[j]
    wrench = np.empty(6)
    _wrench_into(B, forces, wrench)
    final_wrench = np.empty(6)
    flip_into(wrench, final_wrench)
    for i in range(6):
        log_out[12 + k + i] = final_wrench[i]


@kernel(signature=advance_signature)
def advance(
    parameters: FloatArray,
    integers: IntArray,
    plant_state: FloatArray,
    pose: FloatArray,
    q: FloatArray,
    command: FloatArray,
    current_world: FloatArray,
    dt: float,
    pose_out: FloatArray,
    q_out: FloatArray,
    velocity_out: FloatArray,
    log_out: FloatArray,
) -> int:
    """One simulation step of the dynamic plant (see the module docstring).

    Args:
        parameters: from :func:`pack_plant`.
        integers: from :func:`pack_plant`.
        plant_state: from :func:`pack_plant`, advanced in place.
        pose: ``[x, y, z, roll, pitch, yaw]`` in the product's world (z up) [m, rad].
        q: arm joints (n) [rad].
        command: ``[qdot (n), v (3), omega (3)]``, the body velocity in ``<v>`` (FLU) [rad/s, m/s, rad/s].
        current_world: water velocity in the product's world (3) [m/s].
        dt: the simulation step [s].
        pose_out: the new pose (6).
        q_out: the new joints (n).
        velocity_out: the actual ``[qdot (n), v, omega]`` after the step, in ``<v>``.
        log_out: the log entries of :func:`plant_columns`.

    Returns:
        0, or a failure code (:func:`plant_failure`).
    """
    n = integers[0]
    views = _parameter_views(parameters, n, integers[1])
    if not _inputs_finite(command, current_world):
        return COMMAND_NOT_FINITE
    eta = np.empty(6)
    eta_from_pose_into(pose, eta)
    current_ned = np.empty(3)
    current_rate = np.empty(3)
    _current_over_step_into(plant_state, current_world, dt, current_ned, current_rate)
    reference = np.empty(6)
    flip_into(command[n : n + 6], reference)
    for i in range(n):
        q_out[i] = q[i]
    saturated = np.zeros(integers[1])
    code = _sub_steps(
        views, integers, plant_state, eta, reference, command[:n], current_ned, current_rate, dt, q_out, saturated
    )
    if code != OK:
        return code
    _outputs_into(views, integers, plant_state, eta, command, saturated, pose_out, velocity_out, log_out)
    return OK


@kernel
def current_in_world_into(
    packed_disturbances: FloatArray, t: float, wRv: FloatArray, current_world: FloatArray
) -> None:
    """The water velocity [m/s] in the product's world at time ``t`` [s], from the packed disturbances.

    With the dynamic plant a disturbance is a current: its linear part, in the world or in
    ``<v>`` (rotated to the world here); the compiler refuses angular parts for that plant.
    """
    body = total_disturbance(packed_disturbances, t, np.ascontiguousarray(wRv.T))
    for i in range(3):
        current_world[i] = wRv[i, 0] * body[0] + wRv[i, 1] * body[1] + wRv[i, 2] * body[2]


def advance_in_run_signature() -> Any:
    """The numba signature of :func:`advance_in_run` (the unit the step loop calls)."""
    from numba import types

    vector, matrix, integers = types.float64[::1], types.float64[:, ::1], types.int64[::1]
    number = types.float64
    # parameters, integers, plant_state, disturbances, t, wRv, dt, the run's state and figures, advance
    run = (vector,) * 6 + (integers, vector)
    plant_step = types.FunctionType(advance_signature())
    return types.int64(vector, integers, vector, matrix, number, matrix, number, *run, plant_step)


@kernel(inline=True)
def _record_step(
    thrusters: int, log: FloatArray, error_squares: FloatArray, counts: IntArray, peak: FloatArray
) -> None:
    """The summary's running figures of a step: squared velocity errors, steps saturated, peak thrust."""
    for i in range(6):
        error_squares[i] += log[6 + i] ** 2
    saturated = False
    for j in range(thrusters):
        force = abs(log[12 + j])
        if force > peak[0]:
            peak[0] = force
            peak[1] = j
        if log[18 + thrusters + j] > 0.5:
            saturated = True
    counts[0] += 1
    if saturated:
        counts[1] += 1


@kernel(signature=advance_in_run_signature)
def advance_in_run(
    parameters: FloatArray,
    integers: IntArray,
    plant_state: FloatArray,
    packed_disturbances: FloatArray,
    t: float,
    wRv: FloatArray,
    dt: float,
    pose: FloatArray,
    q: FloatArray,
    measured_velocity: FloatArray,
    command: FloatArray,
    log: FloatArray,
    error_squares: FloatArray,
    counts: IntArray,
    peak: FloatArray,
    plant_step: Any,
) -> int:
    """A run's step of the dynamic plant: the current at ``t``, :func:`advance`, the run's state updated.

    The step loop's whole plant step, behind one pointer (compiled only for the dynamic plant).

    Args:
        parameters: from :func:`pack_plant`.
        integers: from :func:`pack_plant`.
        plant_state: from :func:`pack_plant`, advanced in place.
        packed_disturbances: the run's disturbances (:mod:`uvms_mission.models.disturbances`), as currents.
        t: the step's time [s].
        wRv: the vehicle's rotation in the product's world at ``t``.
        dt: the simulation step [s].
        pose: the pose (6) [m, rad], replaced by the new one.
        q: the arm joints (n) [rad], replaced by the new ones.
        measured_velocity: replaced by the actual body velocity in ``<v>`` (6) [m/s, rad/s].
        command: ``[qdot (n), v (3), omega (3)]``, the reference (see :func:`advance`).
        log: the log entries of :func:`plant_columns`.
        error_squares: (6,) the sum over steps of the squared velocity errors, added to.
        counts: (2,) steps advanced, steps with a saturated thruster, added to.
        peak: (2,) the largest ``|thrust|`` [N] so far and its thruster's index.
        plant_step: :func:`advance`, as a pointer (its code is compiled once, as a unit of its own).

    Returns:
        0, or a failure code (:func:`plant_failure`): then nothing of the run's state is changed
        but ``plant_state`` and ``log``.
    """
    n = q.size
    current = np.zeros(3)
    current_in_world_into(packed_disturbances, t, wRv, current)
    pose_next, q_next, velocity = np.empty(6), np.empty(n), np.empty(n + 6)
    code = plant_step(
        parameters, integers, plant_state, pose, q, command, current, dt, pose_next, q_next, velocity, log
    )
    if code != OK:
        return code
    for i in range(6):
        pose[i] = pose_next[i]
        measured_velocity[i] = velocity[n + i]
    for i in range(n):
        q[i] = q_next[i]
    _record_step(integers[1], log, error_squares, counts, peak)
    return OK


def pack_plant(
    plant: DynamicPlant, joint_count: int, pose: ArrayLike | None = None
) -> tuple[FloatArray, IntArray, FloatArray]:
    """``(parameters, integers, plant_state)`` for :func:`advance`.

    The initial state is at rest and trimmed: the thrusters already hold the restoring load at
    ``pose`` (the product's pose; default level), as far as their limits allow, so that a
    vehicle that is not neutrally buoyant does not start by sinking or rising; without
    feed-forward the integral holds it instead.

    Args:
        plant: the dynamic plant (profile, servo, sub-steps).
        joint_count: the arm's joints (n).
        pose: initial product pose ``[x, y, z, roll, pitch, yaw]``.
    """
    profile = plant.profile
    model = pack_model(
        profile.rigid_body_mass_matrix,
        profile.added_mass,
        profile.linear_damping,
        profile.quadratic_damping,
        profile.weight,
        profile.buoyancy,
        profile.center_of_gravity,
        profile.center_of_buoyancy,
    )
    controller = profile.controller
    A = allocation_matrix(
        profile.configuration_matrix, [thruster.weight for thruster in profile.thrusters], controller.controlled_axes
    )
    integers = np.array(
        [joint_count, len(profile.thrusters), plant.sub_steps, int(controller.feed_forward)], dtype=np.int64
    )
    state = _trimmed_state(profile, joint_count, model, A, np.zeros(6) if pose is None else pose)
    return _packed_parameters(plant, joint_count, model, A), integers, state


def _controlled_mask(profile: VehicleProfile) -> FloatArray:
    """1 on the axes the velocity controller controls, else 0."""
    controlled = np.zeros(6)
    controlled[list(profile.controller.controlled_axes)] = 1.0
    return controlled


def _packed_parameters(plant: DynamicPlant, joint_count: int, model: FloatArray, A: FloatArray) -> FloatArray:
    """The ``parameters`` of :func:`advance`, in the order :func:`_parameter_views` reads them."""
    profile = plant.profile
    thrusters = profile.thrusters
    limits = plant.arm_servo.speed_limits
    speed_limits = np.full(joint_count, np.inf) if limits is None else np.broadcast_to(limits, (joint_count,))
    return np.concatenate(
        (
            model,
            profile.controller.kp,
            profile.controller.ki,
            _controlled_mask(profile),
            profile.configuration_matrix.ravel(),
            A.ravel(),
            [thruster.force_min for thruster in thrusters],
            [thruster.force_max for thruster in thrusters],
            [thruster.time_constant for thruster in thrusters],
            [plant.arm_servo.time_constant],
            speed_limits,
            [DIVERGED_LINEAR_SPEED, DIVERGED_ANGULAR_SPEED],
        )
    ).astype(np.float64)


def _trimmed_state(
    profile: VehicleProfile, joint_count: int, model: FloatArray, A: FloatArray, pose: ArrayLike
) -> FloatArray:
    """The initial ``plant_state``: at rest, the restoring load at ``pose`` held (see :func:`pack_plant`)."""
    thrusters = profile.thrusters
    k = len(thrusters)
    state = np.zeros(STATE_HEAD + k + joint_count)
    eta = eta_from_pose(pose)
    restoring = np.empty(6)
    hydrodynamic_load_into(model, np.zeros(6), float(eta[3]), float(eta[4]), restoring)
    restoring *= _controlled_mask(profile)
    forces = np.empty(k)
    allocate_into(
        A,
        restoring,
        np.array([t.force_min for t in thrusters]),
        np.array([t.force_max for t in thrusters]),
        forces,
        np.empty(k),
    )
    state[STATE_HEAD : STATE_HEAD + k] = forces
    controller = profile.controller
    if not controller.feed_forward:
        with np.errstate(divide="ignore", invalid="ignore"):
            state[6:12] = np.where(controller.ki > 0, restoring / controller.ki, 0.0)
    return state


def plant_columns(plant: DynamicPlant) -> list[str]:
    """Names of the ``log_out`` entries of :func:`advance`, in order (product frames, SI).

    ``actual_vx ... actual_wz`` the actual body velocity in ``<v>``; ``velocity_error_*`` the
    command minus the actual; ``thrust.NAME`` each thruster's force [N]; ``wrench_fx ...
    wrench_mz`` the thrusters' wrench in ``<v>`` [N, N m]; ``saturated.NAME`` 1 when the
    thruster's demand exceeded its limit in any sub-step of the step, else 0.
    """
    names = [thruster.name for thruster in plant.profile.thrusters]
    return (
        [f"actual_{axis}" for axis in VELOCITY_AXES]
        + [f"velocity_error_{axis}" for axis in VELOCITY_AXES]
        + [f"thrust.{name}" for name in names]
        + [f"wrench_{axis}" for axis in WRENCH_AXES]
        + [f"saturated.{name}" for name in names]
    )
