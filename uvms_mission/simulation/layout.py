"""A plan laid out for the compiled step: the chain(s) and the tasks as arrays, and the run's state.

The step loop (:mod:`uvms_mission.simulation.step`) reads two tuples of arrays: a :class:`Layout`, fixed for
the run (robot, seafloor, every task's measurement parameters, bounds and gain, the priority
levels of one or two chains, the phases and their conditions, the logged columns), and a
:class:`RunState`, which it updates in place (the state, the phase schedule, the stacked rows of
the current step, the statistics of the summary, the logged table).

Rows are stacked task after task in hierarchy order, a level's tasks together. With parallel
coordination the stack starts with the 6 rows of TPIK 2's top task (``vehicle_velocity`` pinned to
the measured velocity): TPIK 1 runs the hierarchy's levels on the rows after it, TPIK 2 runs that
task's level first and then the same levels, on the same rows (evaluated once for both).
"""

from __future__ import annotations

import functools
import math
from typing import Any, NamedTuple

import numpy as np

from uvms_mission.base import jit
from uvms_mission.base.arrays import BoolArray, FloatArray, FloatMatrix, IntArray, IntMatrix
from uvms_mission.math.icat import DEFAULT_LAMBDA, DEFAULT_THRESHOLD, DEFAULT_WEIGHT
from uvms_mission.models.disturbances import pack_disturbances
from uvms_mission.models.kinematics import NEEDS_ALTITUDE, SeafloorArrays, pack_seafloor
from uvms_mission.models.robot import RobotArrays
from uvms_mission.simulation.phases import ConditionProgram, pack_conditions
from uvms_mission.simulation.plan import Plan
from uvms_mission.simulation.run_result import column_layout
from uvms_mission.tasks.task import Task


class ChainLayout(NamedTuple):
    """One TPIK's priority levels over its stacked rows: where each level's rows start, its iCAT parameters."""

    level_starts: IntArray  # (levels + 1,) row offsets of the levels
    lambdas: FloatArray  # (levels,)
    thresholds: FloatArray  # (levels,)
    weights: FloatArray  # (levels,)


class TopLevel(NamedTuple):
    """TPIK 2's top level (parallel coordination): the same every step, so computed once, at the first."""

    ready: IntArray  # 1 once computed
    Q: FloatMatrix  # (n + 6, n + 6) the projector after it
    QP2: FloatMatrix  # (n + 6, 6)
    W: FloatMatrix  # (6, 6)


class Layout(NamedTuple):
    """What the compiled step reads, fixed for a run (``T`` tasks, the TPIK 2 top task last)."""

    robot: RobotArrays
    seafloor: SeafloorArrays
    task_code: IntArray  # (T,) slot of the task's measurement in the run's parts; -1: measured in Python
    row_start: IntArray  # (T + 1,) rows of task i: row_start[i]:row_stop[i]
    row_stop: IntArray
    parameter_start: IntArray  # (T + 1,) into parameters
    parameters: FloatArray
    integer_start: IntArray  # (T + 1,) into integers
    integers: IntArray
    kind: IntArray  # (T,) activation kind codes
    gain: FloatArray  # (T,)
    max_speed: FloatArray  # (T,) inf: no saturation
    uses_gain: BoolArray  # (T,)
    needs: IntArray  # (T,) snapshot parts (NEEDS_* bits)
    upper_start: FloatArray  # (rows,) bounds of the activation rule, per row
    upper: FloatArray
    lower: FloatArray
    lower_end: FloatArray
    row_task: IntArray  # (rows,) the task of each row
    hierarchy_tasks: int  # tasks of the hierarchy (the TPIK 2 top task, if any, comes after)
    first_row: int  # first row of the hierarchy (6 with parallel coordination, else 0)
    chain: ChainLayout  # TPIK 1: the levels over rows[first_row:], offsets relative to first_row
    second_chain: ChainLayout  # TPIK 2 (parallel coordination): its top level, then the same levels, over all rows
    parallel: bool
    members: FloatMatrix  # (phases, hierarchy tasks) 1 for the tasks of each phase's action
    conditions: ConditionProgram
    condition_reads: IntMatrix  # (phases, hierarchy tasks) 1 where the phase's condition reads a value
    transition_time: float  # [s]
    dt: float  # [s]
    steps: int  # the last step index (duration / dt)
    log_every: int
    disturbances: FloatMatrix  # (count, 10), see uvms_mission.models.disturbances
    column_source: IntArray  # (columns,) see uvms_mission.simulation.run_result
    column_index: IntArray
    always_needs: int  # snapshot parts every step needs (the altitude of a robot with a sensor)
    dynamic: bool  # the dynamic plant moves the vehicle (else the command is the motion)
    plant_parameters: FloatArray  # uvms_mission.dynamics.plant.pack_plant (empty: kinematic)
    plant_integers: IntArray
    plant_initial_state: FloatArray  # a run's plant state at t = 0 (copied into RunState.plant_state)
    plant_entries: int  # entries of the plant's log


class RunState(NamedTuple):
    """What the compiled step updates (scalars are 1-element arrays)."""

    q: FloatArray  # (n,) [rad]
    pose: FloatArray  # (6,) [m, rad]
    measured_velocity: FloatArray  # (6,) [m/s, rad/s]
    step: IntArray  # the next step to run
    phase: IntArray  # the running phase
    switched_at: FloatArray  # [s] when it began
    start_activation: FloatArray  # (hierarchy tasks,) phase activations at the last switch
    target_activation: FloatArray  # (hierarchy tasks,)
    phase_activation: FloatArray  # (hierarchy tasks,) this step's
    entered_at: FloatArray  # (phases,) NaN: not entered
    J: FloatMatrix  # (rows, n + 6) this step's stacked Jacobians
    out: FloatArray  # (rows,) errors (or references) as measured
    bounded: FloatArray  # (rows,) what the activation rule reads
    reference: FloatArray  # (rows,)
    internal: FloatArray  # (rows,) internal activations
    activation: FloatArray  # (rows,) total activations
    values: FloatArray  # (T,) every task's value
    measured: IntArray  # (T,) 1 once measured this step
    command: FloatArray  # (n + 6,) this step's commanded velocity
    disturbance: FloatArray  # (6,)
    scale: FloatArray  # velocity-limit factor
    completed: IntArray
    finished: IntArray
    min_altitude: FloatArray  # [m] inf: none
    altitude_lost: IntArray
    min_margin: FloatArray  # [rad]
    limited_steps: IntArray
    log: FloatMatrix  # (rows, columns) the logged table
    log_count: IntArray
    reading_given: IntArray  # 1: use `reading` as this step's altitude (a live link)
    reading: FloatArray  # [m] NaN: no reading
    error: IntArray  # (3,) error code, step, task (see uvms_mission.simulation.step)
    top_level: TopLevel  # TPIK 2's top level (parallel coordination)
    # The dynamic plant (empty arrays with the kinematic one).
    plant_state: FloatArray  # changed in place by the plant
    plant_log: FloatArray  # (entries,) the plant's log of its last step
    plant_error_squares: FloatArray  # (6,) sum over steps of the squared velocity error
    plant_counts: IntArray  # (2,) steps advanced, steps with a saturated thruster
    plant_peak: FloatArray  # (2,) largest |thrust| [N] and its thruster's index


@functools.cache
def layout_type() -> Any:
    """The numba type of every :class:`Layout` that :func:`lay_out` makes, whatever the plan."""
    return jit.record_type(Layout)


@functools.cache
def run_state_type() -> Any:
    """The numba type of every :class:`RunState` that :func:`new_run_state` makes."""
    return jit.record_type(RunState)


def _stacked(tasks: list[Task], starts: list[int], slots: list[type[Task]]) -> dict[str, np.ndarray]:
    """Per-task and per-row arrays; task ``i``'s rows start at ``starts[i]``."""
    rows = sum(task.rows for task in tasks)
    packed = [task.pack() for task in tasks]
    parameters = [np.ascontiguousarray(numbers, dtype=np.float64).ravel() for numbers, _ in packed]
    integers = [np.ascontiguousarray(whole, dtype=np.int64).ravel() for _, whole in packed]
    bounds = np.full((4, rows), np.nan)
    row_task = np.zeros(rows, dtype=np.int64)
    for index, (task, start) in enumerate(zip(tasks, starts, strict=True)):
        bounds[:, start : start + task.rows] = task.activation.bounds(task.rows)
        row_task[start : start + task.rows] = index
    return {
        "task_code": np.array(
            [slots.index(type(task)) if type(task) in slots else -1 for task in tasks], dtype=np.int64
        ),
        "row_start": np.array(starts, dtype=np.int64),
        "row_stop": np.array([start + task.rows for task, start in zip(tasks, starts, strict=True)], dtype=np.int64),
        "parameter_start": np.cumsum([0] + [p.size for p in parameters]).astype(np.int64),
        "parameters": np.concatenate(parameters) if parameters else np.zeros(0),
        "integer_start": np.cumsum([0] + [i.size for i in integers]).astype(np.int64),
        "integers": np.concatenate(integers).astype(np.int64) if integers else np.zeros(0, dtype=np.int64),
        "kind": np.array([task.activation.code for task in tasks], dtype=np.int64),
        "gain": np.array([task.gain for task in tasks], dtype=np.float64),
        "max_speed": np.array([task.max_speed_or_inf() for task in tasks], dtype=np.float64),
        "uses_gain": np.array([task.uses_gain for task in tasks], dtype=np.bool_),
        "needs": np.array([type(task).needs for task in tasks], dtype=np.int64),
        "upper_start": np.ascontiguousarray(bounds[0]),
        "upper": np.ascontiguousarray(bounds[1]),
        "lower": np.ascontiguousarray(bounds[2]),
        "lower_end": np.ascontiguousarray(bounds[3]),
        "row_task": row_task,
    }


def compiled_types(plan: Plan) -> list[type[Task]]:
    """The task types of a plan with a compiled measurement, in the order of their slots (``task_code``)."""
    found: list[type[Task]] = []
    for task in [*plan.tasks, *([] if plan.tpik2_top is None else [plan.tpik2_top])]:
        if type(task).compiled is not None and type(task) not in found:
            found.append(type(task))
    return found


def _plain(value: Any) -> Any:
    """``value`` as the one type the compiled step is compiled for.

    Arrays become writable, C-contiguous copies (a read-only or strided array is another type to
    numba, and would compile the whole step again); numbers become Python ``int``, ``float`` and
    ``bool``; tuples of arrays are normalised field by field.
    """
    if isinstance(value, np.ndarray):
        return np.array(value, order="C", copy=True)
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    if isinstance(value, tuple) and hasattr(value, "_fields"):
        return type(value)(*(_plain(item) for item in value))
    return value


def _packed_plant(plan: Plan) -> tuple[FloatArray, IntArray, FloatArray, int]:  # packed once, by lay_out
    """The dynamic plant's ``(parameters, integers, initial state, log entries)`` (empty: kinematic)."""
    if plan.plant is None:
        return np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0), 0
    from uvms_mission.dynamics.plant import pack_plant, plant_columns

    parameters, integers, state = pack_plant(plan.plant, plan.robot.joint_count, plan.initial_pose)
    return parameters, integers, state, len(plant_columns(plan.plant))


def lay_out(plan: Plan) -> Layout:
    """The layout of a plan for the compiled step."""
    parallel = plan.tpik2_top is not None
    hierarchy = len(plan.tasks)
    first_row = 6 if parallel else 0
    task_rows = np.array([task.rows for task in plan.tasks], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(task_rows)]).astype(np.int64)
    tasks, starts = list(plan.tasks), [first_row + int(offset) for offset in offsets[:-1]]
    if plan.tpik2_top is not None:
        tasks.append(plan.tpik2_top)
        starts.append(0)
    level_starts = np.array([offsets[level.task_indices[0]] for level in plan.levels] + [offsets[-1]], dtype=np.int64)
    lambdas = np.array([level.lambda_ for level in plan.levels], dtype=np.float64)
    thresholds = np.array([level.threshold for level in plan.levels], dtype=np.float64)
    weights = np.array([level.weight for level in plan.levels], dtype=np.float64)
    members = np.array([phase.members for phase in plan.phases], dtype=np.float64).reshape(len(plan.phases), hierarchy)
    reads = np.zeros((len(plan.phases), hierarchy), dtype=np.int64)
    for index, phase in enumerate(plan.phases):
        for task_index in phase.condition_tasks():
            reads[index, task_index] = 1
    columns = column_layout(plan)
    plant = _packed_plant(plan)
    layout = Layout(
        robot=plan.robot.pack(),
        seafloor=pack_seafloor(plan.environment),
        **_stacked(tasks, starts, compiled_types(plan)),
        hierarchy_tasks=hierarchy,
        first_row=first_row,
        chain=ChainLayout(level_starts, lambdas, thresholds, weights),
        second_chain=ChainLayout(
            np.concatenate([[0], level_starts + 6]).astype(np.int64),
            np.concatenate([[DEFAULT_LAMBDA], lambdas]),
            np.concatenate([[DEFAULT_THRESHOLD], thresholds]),
            np.concatenate([[DEFAULT_WEIGHT], weights]),
        ),
        parallel=parallel,
        members=np.ascontiguousarray(members),
        conditions=pack_conditions(plan.phases),
        condition_reads=reads,
        transition_time=float(plan.transition_time),
        dt=float(plan.dt),
        steps=max(1, round(plan.duration / plan.dt)),
        log_every=int(plan.log_every),
        disturbances=pack_disturbances(plan.disturbances),
        column_source=np.array([column.source for column in columns], dtype=np.int64),
        column_index=np.array([column.index for column in columns], dtype=np.int64),
        always_needs=NEEDS_ALTITUDE if plan.robot.has_altitude_sensor else 0,
        dynamic=plan.plant is not None,
        plant_parameters=plant[0],
        plant_integers=plant[1],
        plant_initial_state=plant[2],
        plant_entries=plant[3],
    )
    return _plain(layout)


def new_run_state(plan: Plan, layout: Layout) -> RunState:
    """The state of a run at ``t = 0``: the plan's initial state, the first phase fully active."""
    n = plan.robot.joint_count
    rows = int(layout.row_task.size)
    tasks = int(layout.task_code.size)
    hierarchy = layout.hierarchy_tasks
    first = np.asarray(plan.phases[0].members, dtype=np.float64)
    entered = np.full(len(plan.phases), math.nan)
    entered[0] = 0.0
    max_rows = layout.steps // layout.log_every + len(plan.phases) + 2
    return RunState(
        q=np.array(plan.initial_joints, dtype=np.float64),
        pose=np.array(plan.initial_pose, dtype=np.float64),
        measured_velocity=np.zeros(6),
        step=np.zeros(1, dtype=np.int64),
        phase=np.zeros(1, dtype=np.int64),
        switched_at=np.zeros(1),
        start_activation=first.copy(),
        target_activation=first.copy(),
        phase_activation=np.zeros(hierarchy),
        entered_at=entered,
        J=np.zeros((rows, n + 6)),
        out=np.zeros(rows),
        bounded=np.zeros(rows),
        reference=np.zeros(rows),
        internal=np.zeros(rows),
        activation=np.zeros(rows),
        values=np.full(tasks, math.nan),
        measured=np.zeros(tasks, dtype=np.int64),
        command=np.zeros(n + 6),
        disturbance=np.zeros(6),
        scale=np.ones(1),
        completed=np.zeros(1, dtype=np.int64),
        finished=np.zeros(1, dtype=np.int64),
        min_altitude=np.full(1, math.inf),
        altitude_lost=np.zeros(1, dtype=np.int64),
        min_margin=np.full(1, math.inf),
        limited_steps=np.zeros(1, dtype=np.int64),
        log=np.zeros((max_rows, layout.column_source.size)),
        log_count=np.zeros(1, dtype=np.int64),
        reading_given=np.zeros(1, dtype=np.int64),
        reading=np.full(1, math.nan),
        error=np.zeros(3, dtype=np.int64),
        top_level=TopLevel(np.zeros(1, dtype=np.int64), np.eye(n + 6), np.zeros((n + 6, 6)), np.zeros((6, 6))),
        plant_state=layout.plant_initial_state.copy(),
        plant_log=np.zeros(layout.plant_entries),
        plant_error_squares=np.zeros(6),
        plant_counts=np.zeros(2, dtype=np.int64),
        plant_peak=np.zeros(2),
    )
