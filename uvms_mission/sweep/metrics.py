"""Metrics of a run for the sweep table.

Summary values, phase entry times, final task values and aggregates of any ``results.csv`` column.

A column aggregate may be restricted to the rows of one phase, optionally after a settling time:
``mean.x.tool_position@manipulate+10`` is the mean tool error from 10 s after ``manipulate``
started to the end of that phase.

A metric is resolved once against the base mission's plan (so an unknown name is reported before
any run) and then computed from a run's columns, phases and summary, the same way for a fresh run
and for one read back from its directory.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from uvms_mission.simulation.plan import Plan
from uvms_mission.simulation.run_result import result_columns

Columns = Mapping[str, np.ndarray]
Summary = Mapping[str, Any]
Phases = Sequence[str]

SUMMARY_METRICS: dict[str, str] = {
    "completed": "completed",
    "end_reason": "end_reason",
    "end_time": "end_time",
    "steps": "steps",
    "min_altitude": "min_altitude",
    "altitude_lost_steps": "altitude_lost_steps",
    "joint_limit_margin": "joint_limit_margin",
    "velocity_limited_steps": "velocity_limited_steps",
    "wall_time": "wall_time_s",
}
AGGREGATES: dict[str, Callable[[np.ndarray], float]] = {
    "min": lambda values: float(np.nanmin(values)),
    "max": lambda values: float(np.nanmax(values)),
    "mean": lambda values: float(np.nanmean(values)),
    "last": lambda values: float(values[-1]),
}
# Metrics that depend on the machine, not on the mission: left out when comparing tables.
MACHINE_METRICS = ("wall_time",)


@dataclass(frozen=True)
class Metric:
    """A named metric and how to compute it from a run."""

    name: str
    compute: Callable[[Columns, Phases, Summary], Any]


def _summary_metric(name: str, key: str) -> Metric:
    return Metric(name, lambda columns, phases, summary: summary.get(key))


def _entered_at(summary: Summary, phase: str) -> float | None:
    return next((p["entered_at"] for p in summary["phases"] if p["name"] == phase), None)


def _entered(name: str, phase: str) -> Metric:
    return Metric(name, lambda columns, phases, summary: _entered_at(summary, phase))


def _final(name: str, task_id: str) -> Metric:
    return Metric(name, lambda columns, phases, summary: summary["final"].get(task_id))


def _aggregate(
    name: str, aggregate: Callable[[np.ndarray], float], column: str, phase: str | None, settle: float
) -> Metric:
    def compute(columns: Columns, phases: Phases, summary: Summary) -> Any:
        values = columns[column]
        if phase is not None:
            entered = _entered_at(summary, phase)
            if entered is None:
                return None
            rows = (np.asarray(phases) == phase) & (columns["t"] >= entered + settle - 1e-9)
            values = values[rows]
        if values.size == 0 or np.all(np.isnan(values)):
            return None
        return aggregate(values)

    return Metric(name, compute)


def _tool_task(plan: Plan) -> str | None:
    return next((i for i, t in zip(plan.task_ids, plan.task_types, strict=True) if t == "tool_position"), None)


def default_metric_names(plan: Plan) -> list[str]:
    """The metrics a sweep tabulates when its file lists none."""
    names = ["completed", "end_time"]
    names += [f"entered.{phase.name}" for phase in plan.phases[1:]]
    names += [f"final.{task_id}" for task_id in plan.task_ids]
    names += ["min_altitude", "joint_limit_margin"]
    if _tool_task(plan) is not None:
        names.append("tool_error")
    names.append("wall_time")
    return names


def resolve_metric(name: str, plan: Plan) -> Metric:
    """The metric called ``name`` for missions like ``plan``.

    Raises:
        ValueError: an unknown name; the message lists the valid forms and names.
    """
    if name in SUMMARY_METRICS:
        return _summary_metric(name, SUMMARY_METRICS[name])
    if name == "tool_error":
        tool = _tool_task(plan)
        if tool is None:
            raise ValueError("tool_error needs a tool_position task in the mission")
        return _final(name, tool)
    prefix, _, rest = name.partition(".")
    phases = [phase.name for phase in plan.phases]
    if prefix == "entered" and rest in phases:
        return _entered(name, rest)
    if prefix == "final" and rest in plan.task_ids:
        return _final(name, rest)
    columns = result_columns(plan)
    column, at, window = rest.partition("@")
    if prefix in AGGREGATES and column in columns and column != "phase":
        phase, settle = None, 0.0
        if at:
            phase, plus, settle_text = window.partition("+")
            if phase not in phases:
                raise ValueError(f"unknown phase {phase!r} after '@'; valid choices: {', '.join(phases)}")
            try:
                settle = float(settle_text) if plus else 0.0
            except ValueError:
                raise ValueError(f"the settling time after '+' is a number of seconds, not {settle_text!r}") from None
        return _aggregate(name, AGGREGATES[prefix], column, phase, settle)
    if prefix == "entered":
        raise ValueError(f"unknown phase {rest!r}; valid choices: {', '.join(phases)}")
    if prefix == "final":
        raise ValueError(f"unknown task {rest!r}; valid choices: {', '.join(plan.task_ids)}")
    if prefix in AGGREGATES:
        raise ValueError(f"unknown column {column!r}; valid choices: {', '.join(c for c in columns if c != 'phase')}")
    raise ValueError(
        f"unknown metric {name!r}; valid choices: {', '.join(SUMMARY_METRICS)}, tool_error, entered.<phase>, "
        f"final.<task>, {'/'.join(AGGREGATES)}.<results.csv column>[@<phase>[+<seconds>]]"
    )


def metric_text(value: Any) -> str:
    """A parameter or metric value as a sweep.csv cell (empty for none, 10 significant digits, JSON lists)."""
    if isinstance(value, list | dict):
        return json.dumps(value)
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)
