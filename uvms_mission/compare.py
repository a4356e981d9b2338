"""Two or more runs side by side: their summaries and final values, and which of them differ."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms_mission.errors import InputError, Problem
from uvms_mission.provenance import PROVENANCE_KEY
from uvms_mission.viz.run_data import RunData, read_run_data

# Summary keys compared, in the order shown; then every phase entry and every final value.
SUMMARY_KEYS = (
    "mission",
    "completed",
    "end_reason",
    "end_time",
    "steps",
    "min_altitude",
    "altitude_lost_steps",
    "joint_limit_margin",
    "velocity_limited_steps",
    "wall_time_s",
)
PROVENANCE_KEYS = ("overrides", "mission_hash", "uvms_mission", "started_at")


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


@dataclass(frozen=True)
class ComparedValue:
    """One quantity in every run compared.

    Attributes:
        name: ``end_time``, ``entered.<phase>``, ``final.<task>``, ``provenance.<key>``...
        values: its value in each run, in the order the runs were given (None when a run lacks it).
    """

    name: str
    values: list[Any]

    @property
    def differs(self) -> bool:
        """Whether some run has another value than the first."""
        return any(not _same(value, self.values[0]) for value in self.values[1:])

    @property
    def difference(self) -> float | None:
        """``second - first`` for two numbers (not booleans); None otherwise."""
        if len(self.values) != 2:
            return None
        first, second = self.values
        numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in self.values)
        return float(second - first) if numbers else None


@dataclass(frozen=True)
class Comparison:
    """Runs compared: the runs, and every quantity of their summaries."""

    runs: list[RunData]
    values: list[ComparedValue]

    def differing(self) -> list[ComparedValue]:
        """The quantities that are not the same in every run."""
        return [value for value in self.values if value.differs]


def _summary_values(summary: dict[str, Any]) -> dict[str, Any]:
    return {key: summary.get(key) for key in SUMMARY_KEYS}


def _phase_entries(summary: dict[str, Any]) -> dict[str, Any]:
    return {f"entered.{phase['name']}": phase.get("entered_at") for phase in summary.get("phases", [])}


def _final_values(summary: dict[str, Any]) -> dict[str, Any]:
    return {f"final.{task}": value for task, value in summary.get("final", {}).items()}


def _provenance_values(summary: dict[str, Any]) -> dict[str, Any]:
    provenance = summary.get(PROVENANCE_KEY, {})
    return {f"provenance.{key}": provenance.get(key) for key in PROVENANCE_KEYS}


def compare_summaries(summaries: Sequence[dict[str, Any]]) -> list[ComparedValue]:
    """Every quantity of the summaries, side by side: summary keys, phase entries, final values, provenance."""
    values = []
    for section in (_summary_values, _phase_entries, _final_values, _provenance_values):
        columns = [section(summary) for summary in summaries]
        names = dict.fromkeys(name for column in columns for name in column)
        values += [ComparedValue(name, [column.get(name) for column in columns]) for name in names]
    return values


def compare_runs(run_dirs: Sequence[str | Path]) -> Comparison:
    """Read run folders and compare their summaries.

    Raises:
        InputError: fewer than two folders, or one that is not a run folder.
    """
    if len(run_dirs) < 2:
        raise InputError([Problem("compare", 0, 0, "", "give two or more run directories to compare")])
    problems, runs = [], []
    for run_dir in run_dirs:
        try:
            runs.append(read_run_data(run_dir))
        except InputError as error:
            problems.extend(error.problems)
    if problems:
        raise InputError(problems)
    return Comparison(runs, compare_summaries([run.summary for run in runs]))
