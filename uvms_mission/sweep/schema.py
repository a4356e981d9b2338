"""The sweep file format: a base mission, the parameters to vary, how to combine them, the metrics.

Values are what a ``--set`` override would take (numbers, ``pi`` arithmetic, vectors); each
parameter is a dotted path into the mission.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import pydantic
from pydantic import BaseModel, ConfigDict, Field

from uvms_mission.expressions import Number


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Linspace(_Strict):
    """``num`` evenly spaced values from ``start`` to ``stop`` (both included)."""

    linspace: tuple[Number, Number, Annotated[int, Field(ge=1)]] = Field(description="[start, stop, num]")


class Logspace(_Strict):
    """``num`` values evenly spaced in log10 from ``10**start`` to ``10**stop``."""

    logspace: tuple[Number, Number, Annotated[int, Field(ge=1)]] = Field(description="[start, stop, num] (exponents)")


class Uniform(_Strict):
    """Random mode only: a value drawn uniformly in ``[low, high)``."""

    uniform: tuple[Number, Number] = Field(description="[low, high]")

    @pydantic.model_validator(mode="after")
    def _ordered(self) -> Uniform:
        if not self.uniform[0] < self.uniform[1]:
            raise ValueError("low must be below high")
        return self


ParameterValues = Annotated[
    list[Any] | Linspace | Logspace | Uniform,
    Field(description="a list of values (numbers, vectors, names), linspace, logspace, or (random) uniform"),
]
SweepMode = Literal["grid", "zip", "random"]


class SweepSpec(_Strict):
    """A whole sweep."""

    name: str
    description: str = ""
    mission: str = Field(description="the base mission file, relative to this file")
    mode: SweepMode = Field(
        default="grid", description="grid: every combination; zip: the i-th value of each; random: n draws"
    )
    parameters: dict[str, ParameterValues] = Field(min_length=1, description="dotted mission path -> values")
    n: Annotated[int, Field(ge=1)] | None = Field(default=None, description="random mode: number of runs")
    seed: int = Field(default=0, description="random mode: seed of the draws")
    overrides: dict[str, Any] = Field(default_factory=dict, description="dotted path -> value, fixed for every run")
    metrics: list[str] | None = Field(
        default=None, description="columns of sweep.csv; default: see the README (uvms sweep metrics)"
    )

    @pydantic.model_validator(mode="after")
    def _mode_fits(self) -> SweepSpec:
        if self.mode == "random":
            if self.n is None:
                raise ValueError("mode random needs 'n', the number of runs")
            return self
        if self.n is not None:
            raise ValueError(f"'n' is for mode random only (mode is {self.mode})")
        uniform = [path for path, values in self.parameters.items() if isinstance(values, Uniform)]
        if uniform:
            raise ValueError(f"uniform draws need mode random (parameter {uniform[0]})")
        if any(isinstance(values, list) and not values for values in self.parameters.values()):
            raise ValueError("a parameter has an empty list of values")
        if self.mode == "zip":
            lengths = {path: value_count(values) for path, values in self.parameters.items()}
            if len(set(lengths.values())) > 1:
                listed = ", ".join(f"{path}: {count}" for path, count in lengths.items())
                raise ValueError(f"mode zip needs the same number of values for every parameter ({listed})")
        return self


def value_count(values: list[Any] | Linspace | Logspace | Uniform) -> int:
    """How many values a (non-uniform) parameter lists."""
    if isinstance(values, Linspace):
        return values.linspace[2]
    if isinstance(values, Logspace):
        return values.logspace[2]
    if isinstance(values, Uniform):
        return 0
    return len(values)
