"""Actions, phase transitions and exit conditions, driven by simulated time.

The hierarchy is unified: all tasks in one priority order; an action is a subset. Each task's
phase activation at time ``t`` after a switch at ``t_s`` is

    a(t) = a(t_s) + (target - a(t_s)) * bell_increasing(t - t_s, 0, T)

with ``target`` 1 for the tasks of the new action and 0 for the others. From a settled phase this
is the rule of ``docs/missions.md``: 1 for tasks in both actions, a rising bell for the new ones,
a falling bell for the old ones, 0 for the rest; a switch during a transition starts from the
activations reached so far, with no jump. At ``t = 0`` the first action is fully active.

Conditions are data (:class:`ErrorBelow`, :class:`AltitudeBelow`, :class:`TimeInPhase`,
:class:`AllOf`, :class:`AnyOf`); :func:`pack_conditions` turns each phase's condition into a small
postfix program that the compiled :func:`condition_holds` evaluates.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from uvms_mission.base.arrays import BoolArray, FloatArray, IntArray
from uvms_mission.base.jit import kernel
from uvms_mission.math.icat import bell_increasing

# Half a nanosecond of slack on time_in_phase: time is accumulated in steps of dt.
TIME_SLACK = 5e-10


@dataclass(frozen=True)
class ErrorBelow:
    """The value of task ``task_index`` is below ``bound`` (NaN never is)."""

    task_index: int
    bound: float


@dataclass(frozen=True)
class AltitudeBelow:
    """The measured altitude is below ``bound`` [m] (no reading: does not hold)."""

    bound: float


@dataclass(frozen=True)
class TimeInPhase:
    """The phase has lasted at least ``duration`` [s]."""

    duration: float


@dataclass(frozen=True)
class AllOf:
    """Every condition holds."""

    conditions: tuple[Condition, ...]


@dataclass(frozen=True)
class AnyOf:
    """At least one condition holds."""

    conditions: tuple[Condition, ...]


Condition = ErrorBelow | AltitudeBelow | TimeInPhase | AllOf | AnyOf


@dataclass(frozen=True)
class Phase:
    """A phase: its name, the tasks of its action (a mask over the unified list), its exit condition."""

    name: str
    action: str
    members: BoolArray
    until: Condition | None

    def condition_tasks(self) -> set[int]:
        """Indices of the tasks whose values the exit condition reads."""
        found: set[int] = set()
        pending = [] if self.until is None else [self.until]
        while pending:
            condition = pending.pop()
            if isinstance(condition, ErrorBelow):
                found.add(condition.task_index)
            elif isinstance(condition, AllOf | AnyOf):
                pending.extend(condition.conditions)
        return found


# Operations of the packed condition programs.
OP_ERROR_BELOW, OP_ALTITUDE_BELOW, OP_TIME_IN_PHASE, OP_ALL, OP_ANY = 1, 2, 3, 4, 5


class ConditionProgram(NamedTuple):
    """Every phase's exit condition in postfix form: phase ``p`` owns nodes ``starts[p]:starts[p+1]``.

    A node is ``(op, integer, number)``: the task index and bound of ``error_below``, the bound of
    ``altitude_below``, the duration of ``time_in_phase``, the child count of ``all`` / ``any``.
    A phase without a condition owns no node.
    """

    starts: IntArray
    ops: IntArray
    integers: IntArray
    numbers: FloatArray


def pack_conditions(phases: Sequence[Phase]) -> ConditionProgram:
    """The exit conditions of ``phases`` as one :class:`ConditionProgram`."""
    ops: list[int] = []
    integers: list[int] = []
    numbers: list[float] = []

    def emit(condition: Condition) -> None:
        if isinstance(condition, AllOf | AnyOf):
            for child in condition.conditions:
                emit(child)
            ops.append(OP_ALL if isinstance(condition, AllOf) else OP_ANY)
            integers.append(len(condition.conditions))
            numbers.append(0.0)
        elif isinstance(condition, ErrorBelow):
            ops.append(OP_ERROR_BELOW)
            integers.append(condition.task_index)
            numbers.append(condition.bound)
        elif isinstance(condition, AltitudeBelow):
            ops.append(OP_ALTITUDE_BELOW)
            integers.append(0)
            numbers.append(condition.bound)
        else:
            ops.append(OP_TIME_IN_PHASE)
            integers.append(0)
            numbers.append(condition.duration)

    starts = [0]
    for phase in phases:
        if phase.until is not None:
            emit(phase.until)
        starts.append(len(ops))
    return ConditionProgram(
        np.array(starts, dtype=np.int64),
        np.array(ops, dtype=np.int64),
        np.array(integers, dtype=np.int64),
        np.array(numbers, dtype=np.float64),
    )


@kernel(inline=True)
def condition_holds(
    program: ConditionProgram, phase: int, values: FloatArray, altitude: float, time_in_phase: float
) -> bool:
    """Whether phase ``phase``'s exit condition holds (``altitude`` NaN: no reading). False without one."""
    start, stop = program.starts[phase], program.starts[phase + 1]
    if start == stop:
        return False
    stack = np.zeros(stop - start, dtype=np.bool_)
    depth = 0
    for node in range(start, stop):
        op = program.ops[node]
        if op == OP_ERROR_BELOW:
            stack[depth] = values[program.integers[node]] < program.numbers[node]
            depth += 1
        elif op == OP_ALTITUDE_BELOW:
            stack[depth] = altitude < program.numbers[node]  # NaN compares false
            depth += 1
        elif op == OP_TIME_IN_PHASE:
            stack[depth] = time_in_phase >= program.numbers[node] - TIME_SLACK
            depth += 1
        else:
            count = program.integers[node]
            result = op == OP_ALL
            for index in range(depth - count, depth):
                result = (result and stack[index]) if op == OP_ALL else (result or stack[index])
            depth -= count
            stack[depth] = result
            depth += 1
    return bool(stack[0])


@kernel(inline=True)
def phase_activations_into(
    out: FloatArray, start: FloatArray, target: FloatArray, switched_at: float, transition_time: float, t: float
) -> None:
    """Every task's phase activation at time ``t`` [s] into ``out`` (see the module docstring)."""
    progress = 1.0 if transition_time <= 0.0 else bell_increasing(t - switched_at, 0.0, transition_time, 0.0, 1.0)
    for i in range(out.size):
        out[i] = target[i] if progress >= 1.0 else start[i] + (target[i] - start[i]) * progress
