"""The study file format: a base mission, the parameters to search, the metric to optimise.

A study is what ``uvms tune`` runs: each parameter is a dotted path into the mission (as for
``--set``) with a range (``low``, ``high``, optionally on a log scale or in integers) or a list of
choices; ``minimize`` or ``maximize`` names a sweep metric; ``constraint`` is a condition on the
metrics that a trial must meet to count.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import pydantic
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag

from uvms_mission.formats.expressions import Number
from uvms_mission.formats.names import PlainName
from uvms_mission.formats.yamlfile import key_tag
from uvms_mission.sweep.schema import MAX_CONDITION_LENGTH, MissionPath, Value

MAX_TRIALS = 10_000  # trials in one study
MAX_BATCH = 256  # trials asked for at once
Sampler = Literal["tpe", "cmaes", "random"]  # how trials are chosen (names: typing.get_args(Sampler))


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Range(_Strict):
    """A number searched between ``low`` and ``high`` (both included)."""

    low: Number = Field(description="the smallest value")
    high: Number = Field(description="the largest value")
    log: bool = Field(default=False, description="search on a log scale (low must be positive)")
    integer: bool = Field(default=False, description="integer values only")

    @pydantic.model_validator(mode="after")
    def _ordered(self) -> Range:
        if not self.low < self.high:
            raise ValueError("low must be below high")
        if not math.isfinite(self.high - self.low):
            raise ValueError("the range is too wide for a float")
        if self.log and self.low <= 0:
            raise ValueError("a log scale needs a positive low")
        if self.integer and not (float(self.low).is_integer() and float(self.high).is_integer()):
            raise ValueError("an integer range needs integer low and high")
        return self


class Choices(_Strict):
    """One of a list of values (numbers, names, vectors)."""

    choice: Annotated[list[Value], Field(min_length=1)] = Field(description="the values")


SearchSpace = Annotated[
    Annotated[Range, Tag("low")] | Annotated[Choices, Tag("choice")],
    Discriminator(
        key_tag(("low", "choice")),
        custom_error_type="search_space",
        custom_error_message="a parameter is {low: L, high: H[, log: true][, integer: true]} or {choice: [a, b, ...]}",
    ),
]


class StudySpec(_Strict):
    """A whole study."""

    name: PlainName = Field(description="names the default study folder runs/<name>")
    description: str = ""
    mission: str = Field(min_length=1, description="the base mission file, relative to this file")
    parameters: dict[MissionPath, SearchSpace] = Field(min_length=1, description="dotted mission path -> range")
    minimize: str | None = Field(default=None, description="the metric to make as small as possible")
    maximize: str | None = Field(default=None, description="the metric to make as large as possible")
    constraint: Annotated[str, Field(min_length=1, max_length=MAX_CONDITION_LENGTH)] | None = Field(
        default=None, description="a condition on the metrics a trial must meet to count ('completed and ...')"
    )
    trials: Annotated[int, Field(ge=1, le=MAX_TRIALS)] = Field(default=50, description="trials in the study")
    batch: Annotated[int, Field(ge=1, le=MAX_BATCH)] = Field(
        default=4, description="trials asked for together (the study's course depends on it, not on the workers)"
    )
    sampler: Sampler = Field(default="tpe", description="how trials are chosen")
    seed: Annotated[int, Field(ge=0)] = Field(default=0, description="seed of the sampler")
    overrides: dict[MissionPath, Value] = Field(
        default_factory=dict, description="dotted path -> value, fixed for every trial"
    )
    metrics: list[str] | None = Field(
        default=None, description="more columns of trials.csv; default: the sweep metrics (see the README)"
    )

    @pydantic.model_validator(mode="after")
    def _one_objective(self) -> StudySpec:
        if (self.minimize is None) == (self.maximize is None):
            raise ValueError("give exactly one of minimize and maximize (a metric name)")
        if self.sampler == "cmaes" and all(isinstance(space, Choices) for space in self.parameters.values()):
            raise ValueError("sampler cmaes searches ranges; every parameter here is a choice (use tpe or random)")
        return self

    @property
    def objective(self) -> str:
        """The metric optimised."""
        return self.minimize if self.minimize is not None else str(self.maximize)

    @property
    def direction(self) -> Literal["minimize", "maximize"]:
        """Which way the metric goes."""
        return "minimize" if self.minimize is not None else "maximize"
