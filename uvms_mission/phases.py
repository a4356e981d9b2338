"""Actions, phase transitions and exit conditions, driven by simulated time.

The hierarchy is unified: all tasks in one priority order; an action is a subset. Each task's
phase activation at time ``t`` after a switch at ``t_s`` is

    a(t) = a(t_s) + (target - a(t_s)) * bell_increasing(t - t_s, 0, T)

with ``target`` 1 for the tasks of the new action and 0 for the others. From a settled phase this
is exactly the rule of DESIGN.md section 4 (1 for tasks in both actions, a rising bell for the
new ones, a falling bell for the old ones, 0 for the rest), and a switch during a transition starts
from the activations reached so far, with no jump.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from uvms_mission.icat import _bell_increasing

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


class Condition:
    """An exit condition; evaluated on the task values, the altitude and the time in phase."""

    def holds(self, values: FloatArray, altitude: float | None, time_in_phase: float) -> bool:
        """Whether the condition holds now."""
        raise NotImplementedError


@dataclass(frozen=True)
class ErrorBelow(Condition):
    """The value of task ``task_index`` is below ``bound`` (NaN never is)."""

    task_index: int
    bound: float

    def holds(self, values: FloatArray, altitude: float | None, time_in_phase: float) -> bool:
        """See the class docstring."""
        return bool(values[self.task_index] < self.bound)


@dataclass(frozen=True)
class AltitudeBelow(Condition):
    """The measured altitude is below ``bound`` [m] (no reading: does not hold)."""

    bound: float

    def holds(self, values: FloatArray, altitude: float | None, time_in_phase: float) -> bool:
        """See the class docstring."""
        return altitude is not None and altitude < self.bound


@dataclass(frozen=True)
class TimeInPhase(Condition):
    """The phase has lasted at least ``duration`` [s]."""

    duration: float

    def holds(self, values: FloatArray, altitude: float | None, time_in_phase: float) -> bool:
        """See the class docstring."""
        # Half a nanosecond of slack: time is accumulated in steps of dt.
        return time_in_phase >= self.duration - 5e-10


@dataclass(frozen=True)
class AllOf(Condition):
    """Every condition holds."""

    conditions: tuple[Condition, ...]

    def holds(self, values: FloatArray, altitude: float | None, time_in_phase: float) -> bool:
        """See the class docstring."""
        return all(c.holds(values, altitude, time_in_phase) for c in self.conditions)


@dataclass(frozen=True)
class AnyOf(Condition):
    """At least one condition holds."""

    conditions: tuple[Condition, ...]

    def holds(self, values: FloatArray, altitude: float | None, time_in_phase: float) -> bool:
        """See the class docstring."""
        return any(c.holds(values, altitude, time_in_phase) for c in self.conditions)


@dataclass(frozen=True)
class Phase:
    """A phase: its name, the tasks of its action (a mask over the unified list), its exit condition."""

    name: str
    action: str
    members: BoolArray
    until: Condition | None


class PhaseSchedule:
    """Which phase runs and each task's phase activation, over simulated time."""

    def __init__(self, phases: Sequence[Phase], transition_time: float) -> None:
        self.phases = list(phases)
        self.transition_time = transition_time
        self.index = 0
        self.entered_at = [0.0] + [math.nan] * (len(self.phases) - 1)
        self._switched_at = 0.0
        # At t = 0 the first action is fully active: no fade-in.
        self._start = self.phases[0].members.astype(np.float64)
        self._target = self._start.copy()

    @property
    def current(self) -> Phase:
        """The running phase."""
        return self.phases[self.index]

    @property
    def is_last(self) -> bool:
        """Whether the running phase is the last one."""
        return self.index == len(self.phases) - 1

    def time_in_phase(self, t: float) -> float:
        """Time since the running phase began [s]."""
        return t - self._switched_at

    def activations(self, t: float) -> FloatArray:
        """Phase activation of every task at time ``t`` [s]."""
        if self.transition_time <= 0.0:
            return self._target
        progress = _bell_increasing(t - self._switched_at, 0.0, self.transition_time, 0.0, 1.0)
        if progress >= 1.0:
            return self._target
        return self._start + (self._target - self._start) * progress

    def advance(self, t: float) -> None:
        """Switch to the next phase at time ``t``, starting from the activations reached."""
        self._start = self.activations(t).copy()
        self.index += 1
        self._switched_at = t
        self.entered_at[self.index] = t
        self._target = self.current.members.astype(np.float64)
