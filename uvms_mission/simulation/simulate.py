"""Running a plan: the driver of the compiled step loop (:mod:`uvms_mission.simulation.step`).

The whole mission runs in compiled code, in stretches between progress calls. Two things make
it go step by step instead, still through the same compiled halves of the step: a task type
without a compiled measurement (a plug-in written in Python: its :meth:`Task.measure` runs
between the two halves, on a :class:`~uvms_mission.models.kinematics.Kinematics` view of the snapshot),
and a live link (a viewer, a real-time pacer) that sees every step and may give the altitude.
The summary says which path a run took (``engine``: ``compiled`` or ``python``).

Timing is honest: ``wall_time_s`` is the simulation's own time; ``startup_s`` the one-time
loading (or, on the first run after installing, compiling) of the kernels.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from uvms_mission.base import jit
from uvms_mission.base.interrupts import HOLD
from uvms_mission.errors import SimulationError
from uvms_mission.models.environment import packed_ray_altitude
from uvms_mission.models.kinematics import (
    Kinematics,
    Snapshot,
    State,
    manipulability_part,
    new_snapshot,
    snapshot_complete,
)
from uvms_mission.simulation import step
from uvms_mission.simulation.layout import Layout, RunState, lay_out, new_run_state
from uvms_mission.simulation.live import LiveLink
from uvms_mission.simulation.plan import Plan
from uvms_mission.simulation.run_result import RunResult, column_layout

ProgressCallback = Callable[[float, str], None]
NoticeCallback = Callable[[str], None]


def prepare_kernels(notice: NoticeCallback | None = None) -> float:
    """Load numba before runs (a sweep does this first, so that its notes come before its workers start).

    Returns:
        The seconds it took.
    """
    started = time.perf_counter()
    jit.activate()
    return time.perf_counter() - started


def _bind_parts(
    plan: Plan, layout: Layout, state: RunState, snapshot: Snapshot, stepwise: bool, notice: NoticeCallback | None
) -> tuple[Any, float]:
    """The run's compiled parts and step (compiling what is not cached yet); the seconds it took.

    What must be compiled is compiled in two processes at once: a worker takes the units, this
    process the step loop (when the step loop is cached, they share the units).
    """
    started = time.perf_counter()
    jit.activate()
    from numba import typeof, types

    from uvms_mission.simulation import parts

    units = parts.units_for(plan)
    entries = [step.run_steps, *([step.begin_step, step.end_step] if stepwise else [])]
    compile_step = None
    # Typing the layout costs milliseconds per run (a sweep point's): only when something may be missing.
    if not all(entry.is_compiled for entry in entries):
        # Argument types only (no return type): the key a later call from Python looks the cache up by.
        core = (typeof(layout), typeof(state), typeof(snapshot), parts.PARTS_TYPE)
        signatures = {step.run_steps: (*core, types.int64), step.begin_step: core, step.end_step: core}
        if not all(entry.is_compiled or jit.is_cached(entry, signatures[entry]) for entry in entries):

            def compile_step() -> None:
                for entry in entries:
                    entry.dispatcher().compile(signatures[entry])

    def announce() -> None:
        if notice is not None:
            notice("compiling the numeric kernels this mission needs (once; then cached)")

    # The worker compiles while this process waits: an interrupt then is held as during a compile.
    with HOLD.held():
        parts.compile_units(parts.unit_list(units), parts.default_workers(), announce, compile_step)
    loaded = parts.parts_for(units)
    _warm_up(layout, new_run_state(plan, layout), snapshot, loaded, stepwise)
    return loaded, time.perf_counter() - started


def _warm_up(layout: Layout, state: RunState, snapshot: Snapshot, parts: Any, stepwise: bool) -> None:
    """Load the step's compiled code without running a step of the real state."""
    step.run_steps(layout, state, snapshot, parts, -1)
    if stepwise:
        step.begin_step(layout, state, snapshot, parts)
        step.end_step(layout, state, snapshot, parts)
        step.finish_task(layout, state, 0, False)


class _PythonTasks:
    """The tasks of a plan measured in Python, with what they need each step."""

    def __init__(self, plan: Plan, layout: Layout) -> None:
        self.plan = plan
        tasks = [*plan.tasks, *([] if plan.tpik2_top is None else [plan.tpik2_top])]
        self.indices = [index for index, code in enumerate(layout.task_code) if code < 0]
        self.tasks = [tasks[index] for index in self.indices]
        self.needs = 0
        for task in self.tasks:
            self.needs |= type(task).needs

    def measure(self, layout: Layout, state: RunState, snapshot: Snapshot) -> None:
        snapshot_complete(
            layout.robot,
            layout.seafloor,
            snapshot,
            self.needs,
            bool(state.reading_given[0]),
            float(state.reading[0]),
            manipulability_part,
            packed_ray_altitude,
        )
        kinematics = Kinematics(
            self.plan.robot,
            self.plan.environment,
            State(snapshot.q, snapshot.pose, snapshot.measured_velocity),
            snapshot,
        )
        for index, task in zip(self.indices, self.tasks, strict=True):
            start, stop = int(layout.row_start[index]), int(layout.row_stop[index])
            for part in (state.J, state.out, state.bounded):
                part[start:stop] = 0.0
            value, active = task.measure(
                kinematics, state.J[start:stop], state.out[start:stop], state.bounded[start:stop]
            )
            state.values[index] = value
            step.finish_task(layout, state, index, bool(active))


def simulate(
    plan: Plan,
    progress: ProgressCallback | None = None,
    progress_every: int = 200,
    link: LiveLink | None = None,
    notice: NoticeCallback | None = None,
) -> RunResult:
    """Run a compiled mission.

    Args:
        plan: the compiled mission.
        progress: called as ``progress(t, phase_name)`` every ``progress_every`` steps and at the end.
        progress_every: steps between progress calls.
        link: a live companion that sees every step and may supply the altitude (see
            :class:`~uvms_mission.simulation.live.LiveLink`).
        notice: called with a one-line message when something slow happens once (compiling).

    Returns:
        The logged table and the summary.

    Raises:
        SimulationError: a task's rows, the command or the state stopped being finite (the message
            names the step, the time, the phase and the task).
    """
    layout = lay_out(plan)
    state = new_run_state(plan, layout)
    snapshot = new_snapshot(plan.robot.joint_count)
    python_tasks = _PythonTasks(plan, layout)
    stepwise = bool(python_tasks.indices) or link is not None
    parts, startup = _bind_parts(plan, layout, state, snapshot, stepwise, notice)
    if python_tasks.indices and notice is not None:
        names = ", ".join(sorted({type(task).name for task in python_tasks.tasks}))
        notice(
            f"task type {names} has no compiled measurement: this run steps through Python, several times "
            "slower (a type that declares `compiled` runs at full speed; see docs/plugins.md)"
        )

    started = time.perf_counter()
    phase_names = [phase.name for phase in plan.phases]
    column_names = [column.name for column in column_layout(plan)]
    every = max(1, int(progress_every))
    while not state.finished[0]:
        if stepwise:
            _one_step(plan, layout, state, snapshot, parts, python_tasks, link, (phase_names, column_names))
        else:
            next_stop = 0 if state.step[0] == 0 else (int(state.step[0]) // every + 1) * every
            step.run_steps(layout, state, snapshot, parts, min(next_stop, layout.steps))
        _raise_on_error(plan, layout, state)
        k = int(state.step[0]) - (0 if state.finished[0] else 1)
        if progress is not None and (state.finished[0] or k % every == 0):
            progress(k * plan.dt, phase_names[int(state.phase[0])])
    wall_time = time.perf_counter() - started
    data = np.array(state.log[: int(state.log_count[0])])
    summary = _summary(plan, state, link, wall_time, startup, "python" if python_tasks.indices else "compiled")
    return RunResult(column_names, data, phase_names, summary)


def _one_step(
    plan: Plan,
    layout: Layout,
    state: RunState,
    snapshot: Snapshot,
    parts: Any,
    python_tasks: _PythonTasks,
    link: LiveLink | None,
    names: tuple[list[str], list[str]],
) -> None:
    phase_names, column_names = names
    t = int(state.step[0]) * plan.dt
    rows_before = int(state.log_count[0])
    if link is not None and link.altitude_source is not None:
        reading = link.altitude(t)
        state.reading_given[0] = 1
        state.reading[0] = math.nan if reading is None else float(reading)
    step.begin_step(layout, state, snapshot, parts)
    if python_tasks.indices and not state.error[0]:
        python_tasks.measure(layout, state, snapshot)
    if not state.error[0]:
        step.end_step(layout, state, snapshot, parts)
    if link is not None and not state.error[0]:
        rows = int(state.log_count[0])
        row = dict(zip(column_names, state.log[rows - 1].tolist(), strict=True)) if rows > rows_before else None
        link.publish(t, np.array(snapshot.q), np.array(snapshot.pose), phase_names[int(state.phase[0])], row)


def _raise_on_error(plan: Plan, layout: Layout, state: RunState) -> None:
    code, at_step, index = (int(value) for value in state.error)
    if code == step.OK:
        return
    t = at_step * plan.dt
    where = f"at step {at_step} (t = {t:.4f} s, phase {plan.phases[int(state.phase[0])].name})"
    if code == step.TASK_NOT_FINITE:
        task_id = plan.task_ids[index] if index < len(plan.task_ids) else "tpik2.measured_velocity"
        message = f"task {task_id!r} gave a non-finite Jacobian, reference or activation {where}"
    elif code == step.COMMAND_NOT_FINITE:
        message = f"the commanded velocity is no longer finite {where}"
    elif code == step.STATE_NOT_FINITE:
        message = f"the state is no longer finite after {where}"
    elif code == step.PLANT_FAILED:
        from uvms_mission.dynamics.plant import plant_failure

        message = f"the dynamic plant stopped: {plant_failure(index)} {where}"
    else:
        name = column_layout(plan)[index].name
        message = f"the logged value {name!r} is not finite {where}"
    raise SimulationError(message)


def _plant_summary(plan: Plan, state: RunState) -> dict[str, Any]:
    """The dynamic plant's figures over every step it advanced."""
    assert plan.plant is not None
    steps = max(1, int(state.plant_counts[0]))
    names = [thruster.name for thruster in plan.plant.profile.thrusters]
    axes = ("vx", "vy", "vz", "wx", "wy", "wz")
    return {
        "profile": plan.plant.profile.name,
        "tracking_rms": {
            axis: math.sqrt(float(value) / steps) for axis, value in zip(axes, state.plant_error_squares, strict=True)
        },
        "saturated_fraction": int(state.plant_counts[1]) / steps,
        "peak_thrust_N": float(state.plant_peak[0]),
        "peak_thrust_thruster": names[int(state.plant_peak[1])] if names else None,
    }


def _summary(
    plan: Plan, state: RunState, link: LiveLink | None, wall_time: float, startup: float, engine: str
) -> dict[str, Any]:
    completed = bool(state.completed[0])
    min_altitude = float(state.min_altitude[0])
    values = state.values[: len(plan.task_ids)]
    if not plan.robot.has_altitude_sensor:
        source = None
    elif link is not None and link.altitude_source is not None:
        source = link.altitude_source
    else:
        source = "site"
    return {
        "mission": plan.name,
        "completed": completed or plan.phases[-1].until is None,
        "end_reason": "condition" if completed else "duration",
        "end_time": int(state.step[0]) * plan.dt,
        "phases": [
            {"name": phase.name, "action": phase.action, "entered_at": None if math.isnan(entered) else float(entered)}
            for phase, entered in zip(plan.phases, state.entered_at, strict=True)
        ],
        "final": {
            task_id: (float(value) if math.isfinite(value) else None)
            for task_id, value in zip(plan.task_ids, values, strict=True)
        },
        "min_altitude": None if math.isinf(min_altitude) else min_altitude,
        "altitude_source": source,
        "altitude_lost_steps": int(state.altitude_lost[0]),
        "joint_limit_margin": float(state.min_margin[0]),
        "velocity_limited_steps": int(state.limited_steps[0]),
        "steps": int(state.step[0]),
        "engine": engine,
        **({} if plan.plant is None else {"plant": _plant_summary(plan, state)}),
        "wall_time_s": wall_time,
        "startup_s": startup,
    }
