"""The step loop: kinematics, tasks, phases, the iCAT chain(s), limits, disturbances, integration.

One step at time ``t = k dt``:

1. the kinematics snapshot of the state;
2. every task's Jacobian, reference, internal activation and value (values feed the conditions);
3. the running phase's exit condition; a switch starts its transition at ``t``; the last phase's
   condition ends the mission;
4. total activation = internal x phase; the iCAT chain gives ``ydot``. With
   ``coordination: parallel`` a second chain puts ``vehicle_velocity = measured`` on top and the
   command is ``[qdot of chain 2, nu of chain 1]``;
5. uniform scaling into the robot's velocity limits, if it declares any;
6. the disturbance is added to the vehicle velocity; the state is integrated; the applied vehicle
   velocity is the next step's measured velocity.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uvms_mission.disturbances import total_disturbance
from uvms_mission.errors import SimulationError
from uvms_mission.geometry import rpy_from_rotation
from uvms_mission.icat import DEFAULT_LAMBDA, DEFAULT_THRESHOLD, DEFAULT_WEIGHT, solve_stacked
from uvms_mission.integrators import get_integrator
from uvms_mission.kinematics import Kinematics, State
from uvms_mission.live import LiveLink
from uvms_mission.phases import PhaseSchedule
from uvms_mission.plan import Plan
from uvms_mission.robot import Robot
from uvms_mission.run_result import RunResult, result_columns

FloatArray = NDArray[np.float64]
ProgressCallback = Callable[[float, str], None]


def _velocity_scale(robot: Robot, command: FloatArray) -> float:
    """Largest factor <= 1 that brings the command into the robot's velocity limits."""
    limits = robot.velocity_limits
    scale = 1.0
    joints = robot.joint_count
    if limits.joint is not None:
        peaks = np.abs(command[:joints])
        over = peaks > limits.joint
        if np.any(over):
            scale = min(scale, float(np.min(limits.joint[over] / peaks[over])))
    for limit, block in ((limits.linear, command[joints : joints + 3]), (limits.angular, command[joints + 3 :])):
        if limit is not None:
            peak = float(np.max(np.abs(block)))
            if peak > limit:
                scale = min(scale, limit / peak)
    return scale


def simulate(
    plan: Plan, progress: ProgressCallback | None = None, progress_every: int = 200, link: LiveLink | None = None
) -> RunResult:
    """Run a compiled mission.

    Args:
        plan: the compiled mission.
        progress: called as ``progress(t, phase_name)`` every ``progress_every`` steps.
        progress_every: steps between progress calls.
        link: a live companion that sees every step and may supply the altitude (see
            :class:`~uvms_mission.live.LiveLink`).

    Returns:
        The logged table and the summary.

    Raises:
        SimulationError: the state stopped being finite.
    """
    # A diverging run is detected and reported (SimulationError); numpy's overflow warnings on the
    # way there would only be noise.
    with np.errstate(over="ignore", invalid="ignore"):
        return _simulate(plan, progress, progress_every, link)


def _simulate(plan: Plan, progress: ProgressCallback | None, progress_every: int, link: LiveLink | None) -> RunResult:
    started = time.perf_counter()
    robot, environment = plan.robot, plan.environment
    joints, n = robot.joint_count, robot.control_size
    integrate = get_integrator(plan.integrator)
    schedule = PhaseSchedule(plan.phases, plan.transition_time)

    task_rows = [task.rows for task in plan.tasks]
    row_offsets = np.concatenate([[0], np.cumsum(task_rows)]).astype(np.int64)
    total_rows = int(row_offsets[-1])
    row_task = np.repeat(np.arange(len(plan.tasks)), task_rows)
    level_starts = np.array(
        [row_offsets[level.task_indices[0]] for level in plan.levels] + [total_rows], dtype=np.int64
    )
    lambdas = np.array([level.lambda_ for level in plan.levels])
    thresholds = np.array([level.threshold for level in plan.levels])
    weights = np.array([level.weight for level in plan.levels])

    # Rows 0..5 hold the measured-velocity task of the second (parallel) chain; the first chain
    # reads the rows below, a contiguous view.
    parallel = plan.coordination == "parallel"
    J_stack = np.zeros((total_rows + 6, n))
    J_stack[:6, joints:] = np.eye(6)
    activation_stack = np.ones(total_rows + 6)
    reference_stack = np.zeros(total_rows + 6)
    J_all, activation_all, reference_all = J_stack[6:], activation_stack[6:], reference_stack[6:]
    internal = np.zeros(total_rows)
    level_starts_2 = np.concatenate([[0], level_starts + 6]).astype(np.int64)
    lambdas_2 = np.concatenate([[DEFAULT_LAMBDA], lambdas])
    thresholds_2 = np.concatenate([[DEFAULT_THRESHOLD], thresholds])
    weights_2 = np.concatenate([[DEFAULT_WEIGHT], weights])

    columns = result_columns(plan)
    with_disturbance_columns = bool(plan.disturbances) or parallel
    steps_max = max(1, round(plan.duration / plan.dt))
    logged: list[FloatArray] = []
    values = np.zeros(len(plan.tasks))
    q = plan.initial_joints.astype(np.float64).copy()
    pose = plan.initial_pose.astype(np.float64).copy()
    state = State(q, pose, np.zeros(6))
    min_altitude = math.inf
    min_margin = math.inf
    altitude_lost = 0
    limited_steps = 0
    completed = False
    step = 0
    t = 0.0
    for step in range(steps_max + 1):
        t = step * plan.dt
        reading = None
        if link is not None and link.altitude_source is not None:
            reading = functools.partial(link.altitude, t)
        kinematics = Kinematics(robot, environment, state, reading)
        for index, task in enumerate(plan.tasks):
            task_state = task.evaluate(kinematics)
            start, stop = row_offsets[index], row_offsets[index + 1]
            J_all[start:stop] = task_state.jacobian
            internal[start:stop] = task_state.activation
            reference_all[start:stop] = task_state.reference
            values[index] = task_state.value
        altitude = kinematics.altitude
        if robot.has_altitude_sensor:
            if altitude is None:
                altitude_lost += 1
            else:
                min_altitude = min(min_altitude, altitude)
        min_margin = min(min_margin, float(np.min(np.minimum(state.q - robot.joint_min, robot.joint_max - state.q))))

        phase = schedule.current
        finished = step == steps_max
        switched = False
        if phase.until is not None and phase.until.holds(values, altitude, schedule.time_in_phase(t)):
            if schedule.is_last:
                completed = True
                finished = True
            else:
                schedule.advance(t)
                switched = True
        phase_activation = schedule.activations(t)
        np.multiply(internal, phase_activation[row_task], out=activation_all)

        command = np.zeros(n)
        scale = 1.0
        disturbance = np.zeros(6)
        if not finished:
            command = solve_stacked(J_all, activation_all, reference_all, level_starts, lambdas, thresholds, weights)
            if parallel:
                reference_stack[:6] = state.measured_velocity
                arm_command = solve_stacked(
                    J_stack, activation_stack, reference_stack, level_starts_2, lambdas_2, thresholds_2, weights_2
                )
                command[:joints] = arm_command[:joints]
            if not np.all(np.isfinite(command)):
                raise SimulationError(
                    f"the commanded velocity is no longer finite at t = {t:.4f} s (phase {schedule.current.name})"
                )
            scale = _velocity_scale(robot, command)
            if scale < 1.0:
                command *= scale
                limited_steps += 1
            disturbance = total_disturbance(plan.disturbances, t, kinematics.vRw)

        if link is not None:
            link.publish(t, state.q, state.pose, schedule.current.name)
        if step % plan.log_every == 0 or finished or switched:
            row = [t, float(schedule.index), *state.pose, *state.q, *command]
            row.append(math.nan if altitude is None else altitude)
            row += [*kinematics.wTt[:3, 3], *rpy_from_rotation(kinematics.wTt[:3, :3]), scale]
            if with_disturbance_columns:
                row += [*disturbance, *state.measured_velocity]
            row += [*np.maximum.reduceat(activation_all, row_offsets[:-1])]
            if parallel:
                row.append(float(np.max(activation_stack[:6])))
            row += [*values]
            logged.append(np.array(row, dtype=np.float64))
        if progress is not None and step % progress_every == 0:
            progress(t, schedule.current.name)
        if finished:
            break

        applied = command[joints:] + disturbance
        q_next = state.q + plan.dt * command[:joints]
        pose_next = integrate(state.pose, applied, plan.dt)
        if not (np.all(np.isfinite(q_next)) and np.all(np.isfinite(pose_next))):
            raise SimulationError(
                f"the state is no longer finite at t = {t + plan.dt:.4f} s (phase {schedule.current.name})"
            )
        state = State(q_next, pose_next, applied)

    if progress is not None:
        progress(t, schedule.current.name)
    data = np.vstack(logged)
    summary: dict[str, Any] = {
        "mission": plan.name,
        "completed": completed or plan.phases[-1].until is None,
        "end_reason": "condition" if completed else "duration",
        "end_time": t,
        "phases": [
            {"name": phase.name, "action": phase.action, "entered_at": None if math.isnan(entered) else entered}
            for phase, entered in zip(plan.phases, schedule.entered_at, strict=True)
        ],
        "final": {
            task_id: (float(value) if math.isfinite(value) else None)
            for task_id, value in zip(plan.task_ids, values, strict=True)
        },
        "min_altitude": None if math.isinf(min_altitude) else min_altitude,
        "altitude_source": None
        if not robot.has_altitude_sensor
        else (link.altitude_source if link is not None and link.altitude_source is not None else "site"),
        "altitude_lost_steps": altitude_lost,
        "joint_limit_margin": min_margin,
        "velocity_limited_steps": limited_steps,
        "steps": step,
        "wall_time_s": time.perf_counter() - started,
    }
    return RunResult(columns, data, [phase.name for phase in plan.phases], summary)
