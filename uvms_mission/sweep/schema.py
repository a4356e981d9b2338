"""The sweep file format: a base mission, the parameters to vary, how to combine them, the metrics.

Values are what a ``--set`` override would take (numbers, ``pi`` arithmetic, vectors); each
parameter is a dotted path into the mission.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

import pydantic
from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag

from uvms_mission.formats.expressions import Number
from uvms_mission.formats.names import PlainName
from uvms_mission.formats.yamlfile import MAX_DEPTH, key_tag

MAX_POINTS = 100_000  # runs in one sweep; checked before any point is built
MAX_CONDITION_LENGTH = 500  # characters of a success condition


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


Count = Annotated[int, Field(ge=1, le=MAX_POINTS)]


class Linspace(_Strict):
    """``num`` evenly spaced values from ``start`` to ``stop`` (both included)."""

    linspace: tuple[Number, Number, Count] = Field(description="[start, stop, num]")

    @pydantic.model_validator(mode="after")
    def _finite(self) -> Linspace:
        if not math.isfinite(self.linspace[1] - self.linspace[0]):
            raise ValueError("the range is too wide for a float")
        return self


class Logspace(_Strict):
    """``num`` values evenly spaced in log10 from ``10**start`` to ``10**stop``."""

    logspace: tuple[Number, Number, Count] = Field(description="[start, stop, num] (exponents)")

    @pydantic.model_validator(mode="after")
    def _finite(self) -> Logspace:
        if max(self.logspace[0], self.logspace[1]) > 300:
            raise ValueError("exponents above 300 give values beyond the largest float")
        return self


class Uniform(_Strict):
    """Random mode only: a value drawn uniformly in ``[low, high)``."""

    uniform: tuple[Number, Number] = Field(description="[low, high]")

    @pydantic.model_validator(mode="after")
    def _ordered(self) -> Uniform:
        if not self.uniform[0] < self.uniform[1]:
            raise ValueError("low must be below high")
        if not math.isfinite(self.uniform[1] - self.uniform[0]):
            raise ValueError("the range is too wide for a float")
        return self


class Normal(_Strict):
    """Random mode only: a value drawn from a normal distribution, truncated to ``bounds`` if given."""

    normal: tuple[Number, Annotated[float, Field(gt=0)]] = Field(description="[mean, standard deviation]")
    bounds: tuple[Number, Number] | None = Field(default=None, description="[low, high]: draws outside are redrawn")

    @pydantic.model_validator(mode="after")
    def _ordered(self) -> Normal:
        if self.bounds is not None:
            low, high = self.bounds
            if not low < high:
                raise ValueError("bounds: low must be below high")
            if not low <= self.normal[0] <= high:
                raise ValueError("bounds: the mean must lie within the bounds")
        return self


class Choice(_Strict):
    """Random mode only: one of ``choice`` drawn with probabilities proportional to ``weights`` (default equal)."""

    choice: Annotated[list[Any], Field(min_length=1)] = Field(description="the values")
    weights: list[Annotated[float, Field(ge=0)]] | None = Field(default=None, description="one per value")

    @pydantic.field_validator("choice")
    @classmethod
    def _finite_choices(cls, values: list[Any]) -> list[Any]:
        return _finite_values(values)

    @pydantic.model_validator(mode="after")
    def _weights_fit(self) -> Choice:
        if self.weights is not None:
            if len(self.weights) != len(self.choice):
                raise ValueError(f"weights: {len(self.weights)} weights for {len(self.choice)} values")
            if not sum(self.weights) > 0:
                raise ValueError("weights: at least one weight must be positive")
        return self


def _finite_values(value: Any) -> Any:
    """Refuse ``.inf`` and ``.nan`` anywhere in a listed value (a mission never takes them)."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"values must be finite, not {value}")
    if isinstance(value, list):
        for item in value:
            _finite_values(item)
    if isinstance(value, dict):
        for item in value.values():
            _finite_values(item)
    return value


Value = Annotated[Any, AfterValidator(_finite_values)]
GENERATORS = ("linspace", "logspace", "uniform", "normal", "choice")
Distribution = Uniform | Normal | Choice
"""Values drawn at random (mode random only)."""


ParameterValues = Annotated[
    Annotated[list[Value], Field(min_length=1), Tag("list")]
    | Annotated[Linspace, Tag("linspace")]
    | Annotated[Logspace, Tag("logspace")]
    | Annotated[Uniform, Tag("uniform")]
    | Annotated[Normal, Tag("normal")]
    | Annotated[Choice, Tag("choice")],
    Discriminator(
        key_tag(GENERATORS, lambda value: "list" if isinstance(value, list) else None),
        custom_error_type="parameter_values",
        custom_error_message=f"values are a list, or a mapping with exactly one of: {', '.join(GENERATORS)}",
    ),
    Field(
        description="a list of values (numbers, vectors, names), linspace, logspace; "
        "or (mode random) uniform, normal, choice"
    ),
]
SweepMode = Literal["grid", "zip", "random"]


def _check_path(path: str) -> str:
    parts = path.split(".")
    if any(part.strip() == "" for part in parts):
        raise ValueError(f"{path!r} is not a dotted path into the mission (tasks.alignment.gain)")
    if len(parts) > MAX_DEPTH:
        raise ValueError(f"a path has at most {MAX_DEPTH} parts")
    return path


MissionPath = Annotated[str, AfterValidator(_check_path)]


class SweepSpec(_Strict):
    """A whole sweep."""

    name: PlainName = Field(description="names the default sweep folder runs/<name>")
    description: str = ""
    mission: str = Field(min_length=1, description="the base mission file, relative to this file")
    mode: SweepMode = Field(
        default="grid", description="grid: every combination; zip: the i-th value of each; random: n draws"
    )
    parameters: dict[MissionPath, ParameterValues] = Field(min_length=1, description="dotted mission path -> values")
    n: Count | None = Field(default=None, validate_default=True, description="random mode: number of runs")
    seed: Annotated[int, Field(ge=0)] = Field(default=0, description="random mode: seed of the draws")
    overrides: dict[MissionPath, Value] = Field(
        default_factory=dict, description="dotted path -> value, fixed for every run"
    )
    metrics: list[str] | None = Field(
        default=None, description="columns of sweep.csv; default: see the README (uvms sweep metrics)"
    )
    success: Annotated[str, Field(min_length=1, max_length=MAX_CONDITION_LENGTH)] | None = Field(
        default=None,
        description="a condition on a run's metrics, e.g. 'completed and final.alignment < 0.05'; "
        "the sweep reports the success rate with confidence intervals",
    )

    @pydantic.field_validator("parameters")
    @classmethod
    def _fit_mode(
        cls, parameters: dict[str, list[Any] | Linspace | Logspace | Distribution], info: pydantic.ValidationInfo
    ) -> dict[str, list[Any] | Linspace | Logspace | Distribution]:
        mode = info.data.get("mode", "grid")
        if mode == "random":
            return parameters
        drawn = [path for path, values in parameters.items() if isinstance(values, Uniform | Normal | Choice)]
        if drawn:
            kind = next(iter(parameters[drawn[0]].model_dump()))  # type: ignore[union-attr]
            raise ValueError(f"{kind} draws need mode random (parameter {drawn[0]})")
        counts = {path: value_count(values) for path, values in parameters.items()}
        if mode == "zip" and len(set(counts.values())) > 1:
            listed = ", ".join(f"{path}: {count}" for path, count in counts.items())
            raise ValueError(f"mode zip needs the same number of values for every parameter ({listed})")
        total = math.prod(counts.values()) if mode == "grid" else max(counts.values())
        if total > MAX_POINTS:
            shape = " x ".join(str(count) for count in counts.values())
            raise ValueError(f"the sweep has {total} points ({shape}); the limit is {MAX_POINTS}")
        return parameters

    @pydantic.field_validator("n")
    @classmethod
    def _n_fits_mode(cls, n: int | None, info: pydantic.ValidationInfo) -> int | None:
        mode = info.data.get("mode")
        if mode == "random" and n is None:
            raise ValueError("mode random needs 'n', the number of runs")
        if mode in ("grid", "zip") and n is not None:
            raise ValueError(f"'n' is for mode random only (mode is {mode})")
        return n


def value_count(values: list[Any] | Linspace | Logspace | Distribution) -> int:
    """How many values a (non-random) parameter lists; 0 for a random distribution."""
    if isinstance(values, Linspace):
        return values.linspace[2]
    if isinstance(values, Logspace):
        return values.logspace[2]
    if isinstance(values, Uniform | Normal | Choice):
        return 0
    return len(values)
