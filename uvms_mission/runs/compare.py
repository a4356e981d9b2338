"""Two or more runs side by side: their summaries and final values, and which of them differ.

Numbers are equal within a tolerance, as :func:`math.isclose` has it: ``|a - b| <= max(rtol *
max(|a|, |b|), atol)``. The default relative tolerance, :data:`DEFAULT_RTOL` (1e-9), hides the
rounding noise of runs that differ only in the order of floating-point operations (a
``min_altitude`` 6.5e-12 apart) and keeps any difference a change of input makes; the absolute
floor, :data:`DEFAULT_ATOL` (1e-12, in the quantity's own unit), is for values at or near zero,
where a relative tolerance alone accepts nothing. Booleans, text and missing values are equal only
when identical; lists compare item by item.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms_mission.errors import InputError, Problem
from uvms_mission.runs.provenance import PROVENANCE_KEY
from uvms_mission.runs.reading import RunData, read_run_data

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
DEFAULT_RTOL = 1e-9  # relative tolerance of numbers: above rounding noise, below any change an input makes
DEFAULT_ATOL = 1e-12  # absolute floor, for values at or near zero (in the quantity's unit)


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def same_value(a: Any, b: Any, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL) -> bool:
    """Whether two summary values are equal: numbers within the tolerances (NaN equals NaN), the rest exactly."""
    if _number(a) and _number(b):
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        return math.isclose(a, b, rel_tol=rtol, abs_tol=atol)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(same_value(x, y, rtol, atol) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same_value(a[key], b[key], rtol, atol) for key in a)
    return bool(a == b)


def check_tolerances(rtol: float, atol: float) -> None:
    """Refuse a tolerance that is negative or not a number.

    Raises:
        InputError: one problem per bad tolerance.
    """
    problems = [
        Problem(name, 0, 0, "", f"must be a number >= 0, not {value!r}")
        for name, value in (("rtol", rtol), ("atol", atol))
        if not (isinstance(value, int | float) and not isinstance(value, bool) and value >= 0)
    ]
    if problems:
        raise InputError(problems)


@dataclass(frozen=True)
class ComparedValue:
    """One quantity in every run compared.

    Attributes:
        name: ``end_time``, ``entered.<phase>``, ``final.<task>``, ``provenance.<key>``...
        values: its value in each run, in the order the runs were given (None when a run lacks it).
        rtol: relative tolerance of numbers (see the module).
        atol: absolute tolerance of numbers, in the quantity's unit.
    """

    name: str
    values: list[Any]
    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL

    @property
    def differs(self) -> bool:
        """Whether some run has another value than the first (numbers beyond the tolerances)."""
        return any(not same_value(value, self.values[0], self.rtol, self.atol) for value in self.values[1:])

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


def compare_summaries(
    summaries: Sequence[dict[str, Any]], rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL
) -> list[ComparedValue]:
    """Every quantity of the summaries, side by side: summary keys, phase entries, final values, provenance.

    Args:
        summaries: the runs' ``summary.json``.
        rtol: relative tolerance of numbers (default :data:`DEFAULT_RTOL`).
        atol: absolute tolerance of numbers (default :data:`DEFAULT_ATOL`).

    Raises:
        InputError: a negative tolerance.
    """
    check_tolerances(rtol, atol)
    values = []
    for section in (_summary_values, _phase_entries, _final_values, _provenance_values):
        columns = [section(summary) for summary in summaries]
        names = dict.fromkeys(name for column in columns for name in column)
        values += [ComparedValue(name, [column.get(name) for column in columns], rtol, atol) for name in names]
    return values


def compare_runs(run_dirs: Sequence[str | Path], rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL) -> Comparison:
    """Read run folders (or missions' folders of runs: their latest) and compare their summaries.

    Args:
        run_dirs: two or more run folders.
        rtol: numbers whose difference is within ``rtol`` times the larger are equal (default 1e-9).
        atol: numbers whose difference is within ``atol`` are equal (default 1e-12): the floor near zero.

    Raises:
        InputError: fewer than two folders, one that is not a run folder, or a negative tolerance.
    """
    check_tolerances(rtol, atol)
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
    return Comparison(runs, compare_summaries([run.summary for run in runs], rtol, atol))
