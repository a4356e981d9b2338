"""The step loop, compiled: one step of a mission, and stretches of steps, on a laid-out plan.

One step at time ``t = k dt`` (:func:`begin_step`, then the tasks measured in Python if any, then
:func:`end_step`):

1. the kinematics snapshot of the state (:mod:`uvms_mission.models.kinematics`);
2. the phase activations at ``t``; every task that something reads this step is measured: the
   tasks of the running (or fading) action, those the exit condition reads, and all of them on a
   logged step. A task whose phase activation is zero and whose value nobody reads is skipped:
   its activation is exactly zero, so the chain would not use it;
3. the running phase's exit condition; a switch starts its transition at ``t``; the last phase's
   condition ends the mission;
4. total activation = internal x phase; the iCAT chain gives ``ydot``. With parallel coordination
   a second chain puts ``vehicle_velocity = measured`` on top and the command is
   ``[qdot of chain 2, nu of chain 1]`` (:func:`~uvms_mission.math.icat.second_chain`);
5. uniform scaling into the robot's velocity limits;
6. the logged row (on every ``log_every``-th step, a phase switch and the last step);
7. the kinematic plant: the disturbance is added to the vehicle velocity, the state is
   integrated and the applied vehicle velocity is the next step's measured velocity; the dynamic
   plant (:mod:`uvms_mission.dynamics.plant`): the command is the velocity controller's
   reference, the disturbances are the water's velocity, and the plant's actual velocity is the
   next step's measured one.

Numeric trouble stops the loop with an error code in ``state.error`` ``(code, step, index)``:
a task whose rows stopped being finite (index: the task), a command or a state that stopped being
finite, or an infinite logged value (index: the column). The driver (:mod:`uvms_mission.simulation.simulate`)
turns it into a :class:`~uvms_mission.errors.SimulationError`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from uvms_mission.base import jit
from uvms_mission.base.arrays import FloatArray, IntArray
from uvms_mission.base.jit import kernel
from uvms_mission.math.geometry import rpy_from_rotation
from uvms_mission.math.icat import chain_signature, level_signature, second_chain_signature
from uvms_mission.models.disturbances import disturbance_signature
from uvms_mission.models.environment import packed_ray_altitude
from uvms_mission.models.kinematics import Snapshot, manipulability_part, snapshot_complete, snapshot_type
from uvms_mission.simulation.layout import Layout, RunState, layout_type, run_state_type
from uvms_mission.simulation.phases import condition_holds, phase_activations_into
from uvms_mission.simulation.plan import MAX_TASK_TYPES
from uvms_mission.simulation.run_result import ColumnSource
from uvms_mission.tasks.joint_limits import joint_margin
from uvms_mission.tasks.task import finish_rows, measure_signature

OK, TASK_NOT_FINITE, COMMAND_NOT_FINITE, STATE_NOT_FINITE, LOG_NOT_FINITE, PLANT_FAILED = 0, 1, 2, 3, 4, 5


@kernel(inline=True)
def finish_task(layout: Layout, state: RunState, index: int, active: bool) -> None:
    """Apply gain, saturation and the activation rule to task ``index``'s measured rows."""
    start, stop = layout.row_start[index], layout.row_stop[index]
    finish_rows(
        layout.kind[index],
        layout.gain[index],
        layout.max_speed[index],
        layout.uses_gain[index],
        active,
        state.out[start:stop],
        state.bounded[start:stop],
        layout.upper_start[start:stop],
        layout.upper[start:stop],
        layout.lower[start:stop],
        layout.lower_end[start:stop],
        state.reference[start:stop],
        state.internal[start:stop],
    )
    state.measured[index] = 1
    for row in range(start, stop):
        if not (math.isfinite(state.reference[row]) and math.isfinite(state.internal[row])):
            _fail(state.error, state.step[0], TASK_NOT_FINITE, index)
        for column in range(state.J.shape[1]):
            if not math.isfinite(state.J[row, column]):
                _fail(state.error, state.step[0], TASK_NOT_FINITE, index)


@kernel(inline=True)
def _copy(target: np.ndarray, source: np.ndarray) -> None:
    """``target[:] = source`` for vectors of the same size (a plain loop: no broadcasting code)."""
    for i in range(target.size):
        target[i] = source[i]


@kernel(inline=True)
def _fill(target: np.ndarray, value: float) -> None:
    """``target[:] = value``."""
    for i in range(target.size):
        target[i] = value


@kernel(inline=True)
def _fail(error: np.ndarray, step: int, code: int, index: int) -> None:
    """Record the first error of the run: ``(code, step, index)``."""
    if error[0] == OK:
        error[0] = code
        error[1] = step
        error[2] = index


@kernel(inline=True)
def _measure(
    layout: Layout, state: RunState, snapshot: Snapshot, measures: Any, manipulability: Any, altitude: Any, index: int
) -> None:
    """Measure a task with a compiled measurement (one of type code -1 is left to Python)."""
    code = layout.task_code[index]
    if code < 0 or state.measured[index]:
        return
    # A measurement writes only what it sets: its rows start from zero.
    for row in range(layout.row_start[index], layout.row_stop[index]):
        for column in range(state.J.shape[1]):
            state.J[row, column] = 0.0
        state.out[row] = 0.0
        state.bounded[row] = 0.0
    _complete(layout, state, snapshot, manipulability, altitude, layout.needs[index])
    start, stop = layout.row_start[index], layout.row_stop[index]
    value, active = measures[code](
        snapshot,
        layout.parameters[layout.parameter_start[index] : layout.parameter_start[index + 1]],
        layout.integers[layout.integer_start[index] : layout.integer_start[index + 1]],
        state.J[start:stop],
        state.out[start:stop],
        state.bounded[start:stop],
    )
    state.values[index] = value
    finish_task(layout, state, index, active)


@kernel(inline=True)
def _complete(
    layout: Layout, state: RunState, snapshot: Snapshot, manipulability: Any, altitude: Any, needs: int
) -> None:
    """The snapshot's parts in ``needs`` (the altitude: the live link's reading, if it gives one)."""
    snapshot_complete(
        layout.robot,
        layout.seafloor,
        snapshot,
        needs,
        state.reading_given[0] != 0,
        state.reading[0],
        manipulability,
        altitude,
    )


def measures_type() -> Any:
    """The numba type of the measurements' slots (:data:`~uvms_mission.simulation.plan.MAX_TASK_TYPES` pointers)."""
    from numba import types

    return types.UniTuple(types.FunctionType(measure_signature()), MAX_TASK_TYPES)


def measure_tasks_signature() -> Any:
    """The numba signature of :func:`measure_tasks` (a unit: the step loop calls it through a pointer)."""
    from numba import types

    return types.none(
        layout_type(),
        run_state_type(),
        snapshot_type(),
        measures_type(),
        types.FunctionType(jit.signature_of(manipulability_part)),
        types.FunctionType(jit.signature_of(packed_ray_altitude)),
        types.boolean,
        types.boolean,
    )


@kernel(signature=measure_tasks_signature, from_python=False)
def measure_tasks(
    layout: Layout,
    state: RunState,
    snapshot: Snapshot,
    measures: Any,
    manipulability: Any,
    altitude: Any,
    logged: bool,
    at_start: bool,
) -> None:
    """Measure the tasks something reads now, each not measured yet this step (compiled measurements only).

    A unit over the layout and the state (its code is compiled on its own, not as the step loop's).

    Args:
        layout: the run's layout.
        state: the run's state; the measured rows land in it.
        snapshot: this step's kinematics (its frames computed; the parts tasks need are added).
        measures: the compiled measurement of each slot (``layout.task_code``).
        manipulability: the snapshot's manipulability part.
        altitude: the altitude ray.
        logged: the step is logged: every task is measured.
        at_start: the start of the step (step 2 of the module docstring): first the parts every
            step needs; the tasks the running phase's exit condition reads and TPIK 2's top task
            are measured too. Else the end (steps 3-4): the tasks of the running or fading action.
    """
    if at_start:
        _complete(layout, state, snapshot, manipulability, altitude, layout.always_needs)
    phase, hierarchy = state.phase[0], layout.hierarchy_tasks
    # One call site: the measurement's code is inlined once.
    for index in range(hierarchy + 1 if at_start and layout.parallel else hierarchy):
        if (
            index == hierarchy
            or logged
            or state.phase_activation[index] != 0.0
            or (at_start and layout.condition_reads[phase, index] != 0)
        ):
            _measure(layout, state, snapshot, measures, manipulability, altitude, index)


@kernel(inline=True)
def begin_step(layout: Layout, state: RunState, snapshot: Snapshot, parts: Any) -> None:
    """Steps 1-2 of the module docstring for the step ``state.step``."""
    step = state.step[0]
    t = step * layout.dt
    robot = layout.robot
    parts.frames(
        robot.dh_d,
        robot.dh_a,
        robot.dh_alpha,
        robot.vTb,
        robot.eTt,
        snapshot,
        state.q,
        state.pose,
        state.measured_velocity,
    )
    for index in range(state.measured.size):
        state.measured[index] = 0
    phase_activations_into(
        state.phase_activation,
        state.start_activation,
        state.target_activation,
        state.switched_at[0],
        layout.transition_time,
        t,
    )
    logged = step % layout.log_every == 0 or step == layout.steps
    parts.measure(layout, state, snapshot, parts.measures, parts.manipulability, parts.altitude, logged, True)


@kernel(inline=True)
def _velocity_scale(joint_limit: np.ndarray, linear_limit: float, angular_limit: float, command: np.ndarray) -> float:
    """Largest factor <= 1 that brings the command into the robot's velocity limits (inf: no limit)."""
    n = joint_limit.size
    scale = 1.0
    for i in range(n):
        peak = abs(command[i])
        if peak > joint_limit[i]:
            scale = min(scale, joint_limit[i] / peak)
    linear = max(abs(command[n]), abs(command[n + 1]), abs(command[n + 2]))
    if linear > linear_limit:
        scale = min(scale, linear_limit / linear)
    angular = max(abs(command[n + 3]), abs(command[n + 4]), abs(command[n + 5]))
    if angular > angular_limit:
        scale = min(scale, angular_limit / angular)
    return scale


@kernel(inline=True)
def _largest(values: np.ndarray, start: int, stop: int) -> float:
    largest = -np.inf
    for row in range(start, stop):
        largest = max(largest, values[row])
    return largest


@kernel(inline=True)
def _array_value(
    snapshot: Snapshot,
    rpy: FloatArray,
    command: FloatArray,
    disturbance: FloatArray,
    values: FloatArray,
    plant_log: FloatArray,
    source: int,
    index: int,
) -> float:
    """A logged value that is an entry of an array (``rpy``: the tool's roll-pitch-yaw); NaN for another source."""
    if source == ColumnSource.POSE:
        return snapshot.pose[index]
    if source == ColumnSource.JOINT:
        return snapshot.q[index]
    if source == ColumnSource.JOINT_RATE:
        return command[index]
    if source == ColumnSource.VEHICLE_RATE:
        return command[snapshot.q.size + index]
    if source == ColumnSource.TOOL_POSITION:
        return snapshot.wTt[index, 3]
    if source == ColumnSource.TOOL_RPY:
        return rpy[index]
    if source == ColumnSource.DISTURBANCE:
        return disturbance[index]
    if source == ColumnSource.MEASURED:
        return snapshot.measured_velocity[index]
    if source == ColumnSource.VALUE:
        return values[index]
    if source == ColumnSource.PLANT:
        return plant_log[index]
    return math.nan


@kernel(inline=True)
def _loggable(value: float, source: int) -> bool:
    """A missing altitude or task value (no reading) is NaN by design; nothing else may be, nothing infinite."""
    return not (
        math.isinf(value) or (math.isnan(value) and source != ColumnSource.ALTITUDE and source != ColumnSource.VALUE)
    )


def log_row_signature() -> Any:
    """The numba signature of :func:`log_row` (a unit: the step loop calls it through a pointer)."""
    from numba import types

    vector, indices, number = types.float64[::1], types.int64[::1], types.float64
    # columns and task rows, top, snapshot, t, altitude, phase, command, scale, then five vectors
    head = (indices,) * 4 + (types.int64, snapshot_type(), number, number, types.int64, vector, number)
    return types.int64(*head, *(vector,) * 5)


@kernel(signature=log_row_signature)
def log_row(
    column_source: IntArray,
    column_index: IntArray,
    row_start: IntArray,
    row_stop: IntArray,
    top: int,
    snapshot: Snapshot,
    t: float,
    altitude: float,
    phase: int,
    command: FloatArray,
    scale: float,
    disturbance: FloatArray,
    activation: FloatArray,
    values: FloatArray,
    plant_log: FloatArray,
    row: FloatArray,
) -> int:
    """Write this step's logged row; -1, or the first column whose value is infinite, or NaN where NaN is no value.

    A unit over the arrays it reads (its code is compiled on its own, not as the step loop's);
    the column sources are :mod:`uvms_mission.simulation.run_result`'s.

    Args:
        column_source: the layout's ``column_source``.
        column_index: the layout's ``column_index``.
        row_start: the layout's ``row_start`` (task ``i``'s rows: ``row_start[i]:row_stop[i]``).
        row_stop: the layout's ``row_stop``.
        top: TPIK 2's top task (the layout's ``hierarchy_tasks``).
        snapshot: this step's kinematics.
        t: the step's time [s].
        altitude: this step's altitude [m] (NaN: none).
        phase: the running phase.
        command: the step's command ``[qdot (n), v, omega]``.
        scale: the step's velocity-limit factor.
        disturbance: the step's disturbance (6).
        activation: the rows' total activations.
        values: every task's value.
        plant_log: the dynamic plant's log of its last step.
        row: the logged row, written.
    """
    rpy = rpy_from_rotation(snapshot.wTt)
    failed = -1
    for column in range(column_source.size):
        source, index = column_source[column], column_index[column]
        if source == ColumnSource.TIME:
            value = t
        elif source == ColumnSource.PHASE:
            value = float(phase)
        elif source == ColumnSource.ALTITUDE or source == ColumnSource.VELOCITY_SCALE:
            value = altitude if source == ColumnSource.ALTITUDE else scale
        elif source == ColumnSource.ACTIVATION or source == ColumnSource.TPIK2_ACTIVATION:
            task = index if source == ColumnSource.ACTIVATION else top
            value = _largest(activation, row_start[task], row_stop[task])
        else:
            value = _array_value(snapshot, rpy, command, disturbance, values, plant_log, source, index)
        row[column] = value
        if failed < 0 and not _loggable(value, source):
            failed = column
    return failed


@kernel(inline=True)
def _log_row(layout: Layout, state: RunState, snapshot: Snapshot, parts: Any, t: float, altitude: float) -> None:
    """Step 6: the logged row, by the unit :func:`log_row`."""
    failed = parts.log_row(
        layout.column_source,
        layout.column_index,
        layout.row_start,
        layout.row_stop,
        layout.hierarchy_tasks,
        snapshot,
        t,
        altitude,
        state.phase[0],
        state.command,
        state.scale[0],
        state.disturbance,
        state.activation,
        state.values,
        state.plant_log,
        state.log[state.log_count[0]],
    )
    if failed >= 0:
        _fail(state.error, state.step[0], LOG_NOT_FINITE, failed)
    state.log_count[0] += 1


@kernel(inline=True)
def _statistics(layout: Layout, state: RunState, q: np.ndarray, altitude: float, has_sensor: bool) -> None:
    """The summary's running figures: the lowest altitude, steps without a reading, the joint margin."""
    if has_sensor:
        if math.isnan(altitude):
            state.altitude_lost[0] += 1
        else:
            state.min_altitude[0] = min(state.min_altitude[0], altitude)
    robot = layout.robot
    state.min_margin[0] = min(state.min_margin[0], joint_margin(q, robot.joint_min, robot.joint_max))


@kernel(inline=True)
def _switch_phase(layout: Layout, state: RunState, t: float, altitude: float) -> tuple[bool, bool]:
    """Step 3: the running phase's exit condition; ``(mission completed, phase switched)``."""
    phase = state.phase[0]
    if not condition_holds(layout.conditions, phase, state.values, altitude, t - state.switched_at[0]):
        return False, False
    if phase == layout.members.shape[0] - 1:
        state.completed[0] = 1
        return True, False
    _copy(state.start_activation, state.phase_activation)
    phase += 1
    state.phase[0] = phase
    state.switched_at[0] = t
    state.entered_at[phase] = t
    _copy(state.target_activation, layout.members[phase])
    phase_activations_into(
        state.phase_activation, state.start_activation, state.target_activation, t, layout.transition_time, t
    )
    return False, True


@kernel(inline=True)
def _total_activations(layout: Layout, state: RunState) -> None:
    """Internal x phase activation, row by row (TPIK 2's top task is always on; skipped tasks are off)."""
    for row in range(state.activation.size):
        task = layout.row_task[row]
        if task >= layout.hierarchy_tasks:
            state.activation[row] = state.internal[row]
        elif state.measured[task]:
            state.activation[row] = state.internal[row] * state.phase_activation[task]
        else:
            state.activation[row] = 0.0


@kernel(inline=True)
def _second_chain(layout: Layout, state: RunState, chain: Any, level: Any, second: Any) -> None:
    """Parallel coordination: the arm's joint rates of the command are TPIK 2's."""
    top = layout.hierarchy_tasks
    arm = second(
        state.J,
        state.activation,
        state.reference,
        layout.row_start[top],
        layout.row_stop[top],
        layout.second_chain.level_starts,
        layout.second_chain.lambdas,
        layout.second_chain.thresholds,
        layout.second_chain.weights,
        state.top_level.ready,
        state.top_level.Q,
        state.top_level.QP2,
        state.top_level.W,
        level,
        chain,
    )
    for i in range(layout.robot.dh_d.size):
        state.command[i] = arm[i]


def command_signature() -> Any:
    """The numba signature of :func:`command` (a unit: the step loop calls it through a pointer)."""
    from numba import types

    return types.none(
        layout_type(),
        run_state_type(),
        snapshot_type(),
        types.FunctionType(chain_signature()),
        types.FunctionType(level_signature()),
        types.FunctionType(second_chain_signature()),
        types.FunctionType(disturbance_signature()),
        types.float64,
    )


@kernel(signature=command_signature, from_python=False)
def command(
    layout: Layout,
    state: RunState,
    snapshot: Snapshot,
    chain: Any,
    level: Any,
    second: Any,
    disturbance: Any,
    t: float,
) -> None:
    """Steps 4-5 of the module docstring: the chain(s), the velocity limits; and the disturbance.

    A unit over the layout and the state (its code is compiled on its own, not as the step loop's).

    Args:
        layout: the run's layout.
        state: the run's state: this step's stacked rows and activations in, the command, its
            velocity-limit factor and the disturbance out.
        snapshot: this step's kinematics.
        chain: the iCAT chain (:func:`~uvms_mission.math.icat.chain`).
        level: one iCAT level, which the chain is given.
        second: TPIK 2 (:func:`~uvms_mission.math.icat.second_chain`; never called without
            parallel coordination).
        disturbance: the step's disturbance (:func:`~uvms_mission.models.disturbances.disturbance_into`).
        t: the step's time [s].
    """
    robot = layout.robot
    first = layout.first_row
    size = state.command.size
    result = chain(
        state.J[first:],
        state.activation[first:],
        state.reference[first:],
        layout.chain.level_starts,
        layout.chain.lambdas,
        layout.chain.thresholds,
        layout.chain.weights,
        np.eye(size),
        np.zeros(size),
        0,
        level,
    )
    _copy(state.command, result)
    if layout.parallel:
        _second_chain(layout, state, chain, level, second)
    for i in range(state.command.size):
        if not math.isfinite(state.command[i]):
            _fail(state.error, state.step[0], COMMAND_NOT_FINITE, -1)
            return
    scale = _velocity_scale(robot.joint_speed_limit, robot.linear_speed_limit, robot.angular_speed_limit, state.command)
    if scale < 1.0:
        for i in range(size):
            state.command[i] = state.command[i] * scale
        state.limited_steps[0] += 1
    state.scale[0] = scale
    disturbance(layout.disturbances, t, snapshot.vRw, state.disturbance)


@kernel(inline=True)
def _advance_plant(layout: Layout, state: RunState, parts: Any, t: float, wRv: np.ndarray) -> None:
    """Step 7 with the dynamic plant: the command is its reference, the disturbances its current.

    The plant's actual velocity is the next measured one; its log feeds the summary's figures
    (every step, not only the logged ones). All of it is the plant unit's
    (:func:`uvms_mission.dynamics.plant.advance_in_run`): its code is not the step loop's.
    """
    code = parts.plant(
        layout.plant_parameters,
        layout.plant_integers,
        state.plant_state,
        layout.disturbances,
        t,
        wRv,
        layout.dt,
        state.pose,
        state.q,
        state.measured_velocity,
        state.command,
        state.plant_log,
        state.plant_error_squares,
        state.plant_counts,
        state.plant_peak,
        parts.plant_step,
    )
    if code != 0:
        _fail(state.error, state.step[0], PLANT_FAILED, code)
        return
    state.step[0] += 1


@kernel(inline=True)
def _integrate(layout: Layout, state: RunState, parts: Any) -> None:
    """Step 7: add the disturbance, integrate, and keep the applied velocity as the next measured one."""
    n = state.q.size
    applied = np.empty(6)
    for i in range(6):
        applied[i] = state.command[n + i] + state.disturbance[i]
    pose_next = parts.integrate(state.pose, applied, layout.dt)
    for i in range(6):
        if not math.isfinite(pose_next[i]):
            _fail(state.error, state.step[0], STATE_NOT_FINITE, -1)
            return
    for i in range(n):
        if not math.isfinite(state.q[i] + layout.dt * state.command[i]):
            _fail(state.error, state.step[0], STATE_NOT_FINITE, -1)
            return
    for i in range(n):
        state.q[i] = state.q[i] + layout.dt * state.command[i]
    _copy(state.pose, pose_next)
    _copy(state.measured_velocity, applied)
    state.step[0] += 1


@kernel(inline=True)
def end_step(layout: Layout, state: RunState, snapshot: Snapshot, parts: Any) -> None:
    """Steps 3-7 of the module docstring; the measurements of the step are in ``state``."""
    step = state.step[0]
    t = step * layout.dt
    has_sensor = not math.isnan(layout.robot.altitude_range)
    altitude = snapshot.altitude[0] if has_sensor else math.nan
    _statistics(layout, state, snapshot.q, altitude, has_sensor)
    completed, switched = _switch_phase(layout, state, t, altitude)
    finished = completed or step == layout.steps
    logged = step % layout.log_every == 0 or finished or switched
    parts.measure(layout, state, snapshot, parts.measures, parts.manipulability, parts.altitude, logged, False)
    _total_activations(layout, state)
    if state.error[0] != OK:
        return
    _fill(state.command, 0.0)
    _fill(state.disturbance, 0.0)
    state.scale[0] = 1.0
    if not finished:
        parts.command(layout, state, snapshot, parts.chain, parts.level, parts.second, parts.disturbance, t)
        if state.error[0] != OK:
            return
    if logged:
        _log_row(layout, state, snapshot, parts, t, altitude)
    if finished:
        state.finished[0] = 1
    elif state.error[0] == OK:
        if layout.dynamic:
            _advance_plant(layout, state, parts, t, snapshot.wRv)
        else:
            _integrate(layout, state, parts)


@kernel
def run_steps(layout: Layout, state: RunState, snapshot: Snapshot, parts: Any, last_step: int) -> None:
    """Run steps up to ``last_step`` (included), or until the mission ends or an error stops it."""
    while state.step[0] <= last_step:
        begin_step(layout, state, snapshot, parts)
        end_step(layout, state, snapshot, parts)
        if state.error[0] != OK or state.finished[0]:
            return
