"""Confidence intervals of a success rate: Wilson score and Clopper-Pearson (exact), from scipy.

Both come from :func:`scipy.stats.binomtest` (``proportion_ci``), imported when first needed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

DEFAULT_LEVEL = 0.95


def _interval(successes: int, runs: int, level: float, method: str) -> tuple[float, float]:
    if runs < 1:
        raise ValueError("an interval needs at least one run")
    if not 0 <= successes <= runs:
        raise ValueError(f"{successes} successes of {runs} runs")
    if not 0 < level < 1:
        raise ValueError(f"the confidence level is between 0 and 1, not {level}")
    from scipy.stats import binomtest

    interval = binomtest(successes, runs).proportion_ci(confidence_level=level, method=method)
    return float(interval.low), float(interval.high)


def wilson_interval(successes: int, runs: int, level: float = DEFAULT_LEVEL) -> tuple[float, float]:
    """The Wilson score interval of ``successes`` out of ``runs`` at confidence ``level``.

    Raises:
        ValueError: no runs, a count out of range, or a level outside (0, 1).
    """
    return _interval(successes, runs, level, "wilson")


def clopper_pearson_interval(successes: int, runs: int, level: float = DEFAULT_LEVEL) -> tuple[float, float]:
    """The Clopper-Pearson (exact) interval of ``successes`` out of ``runs`` at confidence ``level``.

    Raises:
        ValueError: no runs, a count out of range, or a level outside (0, 1).
    """
    return _interval(successes, runs, level, "exact")


def wilson_halfwidth(successes: int, runs: int, level: float = DEFAULT_LEVEL) -> float:
    """Half the width of the Wilson interval [1]."""
    low, high = wilson_interval(successes, runs, level)
    return (high - low) / 2


@dataclass(frozen=True)
class SuccessRate:
    """How often runs succeeded, with both intervals.

    Attributes:
        successes: runs that met the condition.
        runs: runs counted (failed points count as not successful).
        level: the confidence level of the intervals.
    """

    successes: int
    runs: int
    level: float = DEFAULT_LEVEL

    @property
    def rate(self) -> float | None:
        """``successes / runs`` (None without runs)."""
        return self.successes / self.runs if self.runs else None

    def document(self) -> dict[str, Any]:
        """The ``success`` block of ``sweep.json`` and ``--json``."""
        if not self.runs:
            empty = {"wilson": None, "clopper_pearson": None}
            return {"successes": 0, "runs": 0, "rate": None, "level": self.level, **empty}
        return {
            "successes": self.successes,
            "runs": self.runs,
            "rate": self.rate,
            "level": self.level,
            "wilson": list(wilson_interval(self.successes, self.runs, self.level)),
            "clopper_pearson": list(clopper_pearson_interval(self.successes, self.runs, self.level)),
        }
