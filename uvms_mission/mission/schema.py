"""The mission file format: pydantic models, the single source of the JSON Schema.

Units are SI and radians everywhere; any number may be written as arithmetic with ``pi``
(``pi/2``). Positions and goals may name a point or frame of the site (``rock``, ``rock_goal``).
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

import pydantic
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag

from uvms_mission.expressions import Number
from uvms_mission.names import PlainName
from uvms_mission.site_file import SiteFile
from uvms_mission.yamlfile import key_tag

Vector3 = Annotated[list[Number], Field(min_length=3, max_length=3)]
Vector6 = Annotated[list[Number], Field(min_length=6, max_length=6)]
PositiveNumber = Annotated[Number, Field(gt=0)]
NonNegativeNumber = Annotated[Number, Field(ge=0)]
PointRef = Annotated[Vector3 | str, Field(description="world point [m]: coordinates or a site point name")]
ActivationKind = Literal["equality", "upper", "lower", "two_sided"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


# ----------------------------------------------------------------------------------------- tasks


class _TaskSpec(_Strict):
    """Fields every task type has."""

    description: str = Field(default="", description="free text for plots and tables")
    gain: NonNegativeNumber = Field(default=0.5, description="reference gain [1/s]")
    max_speed: PositiveNumber | None = Field(
        default=None, description="saturation of the reference (largest component)"
    )
    kind: ActivationKind = Field(default="equality", description="equality, or an inequality: upper / lower bound")
    minimum: Number | None = Field(default=None, description="lower bound (kind lower or two_sided)")
    maximum: Number | None = Field(default=None, description="upper bound (kind upper or two_sided)")
    buffer: NonNegativeNumber = Field(default=0.0, description="width of the activation ramp inside the bound")

    # Bounds come from the task itself (per joint) instead of minimum / maximum.
    _bounds_from_task: ClassVar[bool] = False

    @classmethod
    def _kinds(cls) -> tuple[str, ...]:
        return ("equality", "upper")

    @pydantic.model_validator(mode="after")
    def _check_activation(self) -> _TaskSpec:
        if self.kind not in self._kinds():
            raise ValueError(
                f"kind {self.kind!r} is not available for this task; valid choices: {', '.join(self._kinds())}"
            )
        if self._bounds_from_task:
            return self
        if self.kind in ("upper", "two_sided") and self.maximum is None:
            raise ValueError(f"kind {self.kind} needs 'maximum'")
        if self.kind in ("lower", "two_sided") and self.minimum is None:
            raise ValueError(f"kind {self.kind} needs 'minimum'")
        if (
            self.kind == "two_sided"
            and self.minimum is not None
            and self.maximum is not None
            and not self.minimum < self.maximum
        ):
            raise ValueError("minimum must be below maximum")
        return self


class VehiclePositionSpec(_TaskSpec):
    """Vehicle origin to a world point (3 rows)."""

    type: Literal["vehicle_position"]
    target: PointRef


class VehicleOrientationSpec(_TaskSpec):
    """Vehicle attitude to a world orientation (3 rows)."""

    type: Literal["vehicle_orientation"]
    target: Vector3 = Field(description="roll, pitch, yaw [rad]")


class HorizontalAttitudeSpec(_TaskSpec):
    """Tilt of the vehicle z axis from the vertical (1 row)."""

    type: Literal["horizontal_attitude"]
    kind: ActivationKind = "upper"
    maximum: Number | None = 0.1
    buffer: NonNegativeNumber = 0.075
    gain: NonNegativeNumber = 0.2


class MinimumAltitudeSpec(_TaskSpec):
    """Altitude above a minimum (1 row)."""

    type: Literal["minimum_altitude"]
    kind: ActivationKind = "lower"
    buffer: NonNegativeNumber = 0.5

    @classmethod
    def _kinds(cls) -> tuple[str, ...]:
        return ("lower",)


class AltitudeSpec(_TaskSpec):
    """Altitude to a target (landing) (1 row)."""

    type: Literal["altitude"]
    target: NonNegativeNumber = Field(default=0.1, description="altitude to reach [m]")


class AlignmentSpec(_TaskSpec):
    """Vehicle x axis towards a point, in the horizontal plane (1 row)."""

    type: Literal["alignment"]
    target: PointRef
    dofs: Literal["both", "rotation", "translation"] = "both"


class GoalFrame(_Strict):
    """A goal frame in the world."""

    position: PointRef
    rpy: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="[rad]")


class _ToolSpec(_TaskSpec):
    goal: Annotated[str | GoalFrame, Field(description="a site frame name, or position + rpy")]


class ToolPositionSpec(_ToolSpec):
    """Tool origin to a goal point (3 rows)."""

    type: Literal["tool_position"]


class ToolOrientationSpec(_ToolSpec):
    """Tool orientation to a goal orientation (3 rows)."""

    type: Literal["tool_orientation"]


class VehicleNullVelocitySpec(_TaskSpec):
    """Vehicle commanded velocity to zero (6 rows)."""

    type: Literal["vehicle_null_velocity"]

    @classmethod
    def _kinds(cls) -> tuple[str, ...]:
        return ("equality",)


class VehicleVelocitySpec(_TaskSpec):
    """Vehicle body velocity to a given or the measured velocity (6 rows)."""

    type: Literal["vehicle_velocity"]
    velocity: Vector6 | Literal["measured"] = Field(default="measured", description="[v, omega] in <v>, or 'measured'")

    @classmethod
    def _kinds(cls) -> tuple[str, ...]:
        return ("equality",)


class JointLimitsSpec(_TaskSpec):
    """Arm joints inside their limits (one row per joint)."""

    type: Literal["joint_limits"]
    kind: ActivationKind = "two_sided"
    buffer: NonNegativeNumber | list[NonNegativeNumber] = Field(default=0.1, description="[rad], one or one per joint")  # type: ignore[assignment]
    joint_min: list[Number] | None = Field(default=None, description="override of the robot's lower limits [rad]")
    joint_max: list[Number] | None = Field(default=None, description="override of the robot's upper limits [rad]")

    @classmethod
    def _kinds(cls) -> tuple[str, ...]:
        return ("two_sided",)

    _bounds_from_task: ClassVar[bool] = True


class ManipulabilitySpec(_TaskSpec):
    """Arm manipulability above a minimum (1 row)."""

    type: Literal["manipulability"]
    kind: ActivationKind = "lower"
    minimum: Number | None = 0.02
    buffer: NonNegativeNumber = 0.03
    target: Number = Field(default=0.12, description="manipulability the reference drives towards")
    gain: NonNegativeNumber = 0.1

    @classmethod
    def _kinds(cls) -> tuple[str, ...]:
        return ("lower",)


class PreferredShapeSpec(_TaskSpec):
    """Chosen arm joints towards preferred values (one row per joint)."""

    type: Literal["preferred_shape"]
    joints: list[Annotated[int, Field(ge=1)]] = Field(min_length=1, description="1-based joint numbers")
    shape: list[Number] = Field(min_length=1, description="preferred positions of those joints [rad]")

    @pydantic.model_validator(mode="after")
    def _same_length(self) -> PreferredShapeSpec:
        if len(self.joints) != len(self.shape):
            raise ValueError(f"joints has {len(self.joints)} entries but shape has {len(self.shape)}")
        if len(set(self.joints)) != len(self.joints):
            raise ValueError("a joint appears twice in joints")
        return self


TaskSpec = Annotated[
    VehiclePositionSpec
    | VehicleOrientationSpec
    | HorizontalAttitudeSpec
    | MinimumAltitudeSpec
    | AltitudeSpec
    | AlignmentSpec
    | ToolPositionSpec
    | ToolOrientationSpec
    | VehicleNullVelocitySpec
    | VehicleVelocitySpec
    | JointLimitsSpec
    | ManipulabilitySpec
    | PreferredShapeSpec,
    Field(discriminator="type"),
]

TASK_SPECS: dict[str, type[_TaskSpec]] = {
    spec.model_fields["type"].annotation.__args__[0]: spec  # type: ignore[union-attr]
    for spec in (
        VehiclePositionSpec,
        VehicleOrientationSpec,
        HorizontalAttitudeSpec,
        MinimumAltitudeSpec,
        AltitudeSpec,
        AlignmentSpec,
        ToolPositionSpec,
        ToolOrientationSpec,
        VehicleNullVelocitySpec,
        VehicleVelocitySpec,
        JointLimitsSpec,
        ManipulabilitySpec,
        PreferredShapeSpec,
    )
}

# ------------------------------------------------------------------------------------ hierarchy


class LevelSpec(_Strict):
    """A priority level with its own iCAT parameters."""

    tasks: str | list[str] = Field(description="task id, or ids stacked on one level")
    lambda_: PositiveNumber | None = Field(
        default=None, alias="lambda", description="regularization (default 1e-4; 1e-6 for manipulability)"
    )
    threshold: PositiveNumber | None = Field(
        default=None, description="singular-value threshold (default 1e-2; 1e-4 for manipulability)"
    )
    weight: NonNegativeNumber | None = Field(default=None, description="control-direction weight (default 10)")


LevelEntry = Annotated[str | list[str] | LevelSpec, Field(description="task id, list of ids, or a level object")]

# ----------------------------------------------------------------------------------- conditions


class ErrorBelowArgs(_Strict):
    """Which task's value, and the bound."""

    task: str
    value: Number


class ErrorBelow(_Strict):
    """Holds when the task's control variable (its scalar value) is below ``value``."""

    error_below: ErrorBelowArgs


class AltitudeBelow(_Strict):
    """Holds when the measured altitude is below the value [m]."""

    altitude_below: Number


class TimeInPhase(_Strict):
    """Holds once the phase has lasted this long [s]."""

    time_in_phase: NonNegativeNumber


class AllOf(_Strict):
    """Holds when every listed condition holds."""

    all: list[Condition] = Field(min_length=1)


class AnyOf(_Strict):
    """Holds when at least one listed condition holds."""

    any: list[Condition] = Field(min_length=1)


_CONDITION_KEYS = ("error_below", "altitude_below", "time_in_phase", "all", "any")


Condition = Annotated[
    Annotated[ErrorBelow, Tag("error_below")]
    | Annotated[AltitudeBelow, Tag("altitude_below")]
    | Annotated[TimeInPhase, Tag("time_in_phase")]
    | Annotated[AllOf, Tag("all")]
    | Annotated[AnyOf, Tag("any")],
    Discriminator(
        key_tag(_CONDITION_KEYS),
        custom_error_type="condition",
        custom_error_message=f"a condition is a mapping with exactly one of: {', '.join(_CONDITION_KEYS)}",
    ),
]
AllOf.model_rebuild()
AnyOf.model_rebuild()

# ------------------------------------------------------------------------------------- mission


class PhaseSpec(_Strict):
    """A mission phase: the action it runs and the condition that ends it."""

    name: str
    action: str
    until: Condition | None = Field(default=None, description="exit condition; none: the phase lasts to the end")


class SimulationSpec(_Strict):
    """Time stepping and logging."""

    dt: PositiveNumber = Field(default=0.005, description="time step [s]")
    duration: PositiveNumber = Field(description="longest simulated time [s]")
    log_every: Annotated[int, Field(ge=1, le=1_000_000_000)] = Field(
        default=10, description="log one step in this many"
    )
    integrator: Literal["euler_rpy", "exp"] = Field(default="euler_rpy", description="vehicle pose integrator")


class InitialStateSpec(_Strict):
    """Where the robot starts."""

    pose: Vector6 = Field(description="vehicle [x, y, z, roll, pitch, yaw] in the world [m, rad]")
    joints: list[Number] | None = Field(default=None, description="arm joints [rad]; default the robot's q0")


class DisturbanceSpec(_Strict):
    """A velocity disturbance (a current) added to the commanded vehicle velocity."""

    type: Literal["constant", "sinusoidal"]
    amplitude: Vector6 = Field(description="[vx, vy, vz, wx, wy, wz] [m/s, rad/s]")
    frequency: NonNegativeNumber = Field(default=0.0, description="[Hz], sinusoidal only")
    phase: Number = Field(default=0.0, description="[rad], sinusoidal only")
    frame: Literal["world", "body"] = Field(default="world", description="frame of the amplitude vector")


class MissionSpec(_Strict):
    """A whole mission."""

    name: PlainName = Field(description="names the default run folder runs/<name>")
    description: str = ""
    robot: str = Field(min_length=1, description="built-in robot (robust, dexrov) or a robot file path")
    environment: Annotated[str, Field(min_length=1)] | SiteFile = Field(
        description="built-in site (robust_site, dexrov_site), a site file path, or an inline site"
    )
    simulation: SimulationSpec
    initial_state: InitialStateSpec
    tasks: dict[str, TaskSpec] = Field(min_length=1, description="task id -> definition")
    hierarchy: list[LevelEntry] = Field(min_length=1, description="priority levels, highest first")
    actions: dict[str, list[str]] = Field(default_factory=dict, description="action id -> task ids")
    phases: list[PhaseSpec] = Field(default_factory=list, description="ordered phases; none: one phase of every task")
    transition_time: NonNegativeNumber = Field(
        default=1.0, description="fade in/out time of tasks at a phase change [s]"
    )
    coordination: Literal["single", "parallel"] = Field(
        default="single", description="one TPIK, or parallel arm-vehicle coordination"
    )
    disturbances: list[DisturbanceSpec] = Field(default_factory=list)


def level_task_ids(entry: str | list[str] | LevelSpec) -> list[str]:
    """The task ids of one hierarchy entry."""
    if isinstance(entry, LevelSpec):
        entry = entry.tasks
    return [entry] if isinstance(entry, str) else list(entry)
