"""The mission file format: pydantic models, the single source of the JSON Schema.

Units are SI and radians everywhere; any number may be written as arithmetic with ``pi``
(``pi/2``). Positions and goals may name a point or frame of the site (``rock``, ``rock_goal``).
The names of integrators, disturbance shapes and plants, their default and their descriptions
are read from their registries (:mod:`uvms_mission.models.kinds`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeAlias

from pydantic import BaseModel, ConfigDict, Discriminator, Field, SerializerFunctionWrapHandler, Tag, model_serializer

from uvms_mission.formats.expressions import Number
from uvms_mission.formats.mission.task_specs import TaskDefinition, json_schema_with
from uvms_mission.formats.names import PlainName
from uvms_mission.formats.site_file import SiteFile
from uvms_mission.formats.yamlfile import key_tag
from uvms_mission.models.disturbances import DISTURBANCE_SHAPES
from uvms_mission.models.integrators import INTEGRATORS
from uvms_mission.models.plants import PLANTS

Vector6 = Annotated[list[Number], Field(min_length=6, max_length=6)]
PositiveNumber = Annotated[Number, Field(gt=0)]
NonNegativeNumber = Annotated[Number, Field(ge=0)]

if TYPE_CHECKING:  # a Literal built at run time is no type to a type checker
    IntegratorName: TypeAlias = str
    DisturbanceShapeName: TypeAlias = str
    PlantName: TypeAlias = str
else:
    IntegratorName = INTEGRATORS.literal()
    DisturbanceShapeName = DISTURBANCE_SHAPES.literal()
    PlantName = PLANTS.literal()


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


# ----------------------------------------------------------------------------------------- tasks
# Task definitions are derived from the task types' declarations: see uvms_mission.formats.mission.task_specs.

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
    integrator: IntegratorName = Field(
        default=INTEGRATORS.default, description=INTEGRATORS.described("vehicle pose integrator (kinematic plant)")
    )


class InitialStateSpec(_Strict):
    """Where the robot starts."""

    pose: Vector6 = Field(description="vehicle [x, y, z, roll, pitch, yaw] in the world [m, rad]")
    joints: list[Number] | None = Field(default=None, description="arm joints [rad]; default the robot's q0")


class DisturbanceSpec(_Strict):
    """A velocity disturbance (a current) added to the commanded vehicle velocity."""

    type: DisturbanceShapeName = Field(description=DISTURBANCE_SHAPES.described("how the amplitude varies in time"))
    amplitude: Vector6 = Field(description="[vx, vy, vz, wx, wy, wz] [m/s, rad/s]")
    frequency: NonNegativeNumber = Field(default=0.0, description="[Hz], sinusoidal only")
    phase: Number = Field(default=0.0, description="[rad], sinusoidal only")
    frame: Literal["world", "body"] = Field(default="world", description="frame of the amplitude vector")


Positive6 = Annotated[list[PositiveNumber], Field(min_length=6, max_length=6)]
NonNegative6 = Annotated[list[NonNegativeNumber], Field(min_length=6, max_length=6)]
NonPositiveNumber = Annotated[Number, Field(le=0)]


class PlantControllerSpec(_Strict):
    """Overrides of the profile's velocity controller."""

    bandwidth: PositiveNumber | Positive6 | None = Field(
        default=None, description="closed-loop natural frequency [rad/s], one or per axis; places kp and ki"
    )
    damping_ratio: PositiveNumber | None = Field(default=None, description="closed-loop damping ratio with bandwidth")
    kp: NonNegative6 | None = Field(default=None, description="proportional gains per axis [N s/m, N m s/rad]")
    ki: NonNegative6 | None = Field(default=None, description="integral gains per axis [N/m, N m/rad]")
    feed_forward: bool | None = Field(default=None, description="add the model's damping, Coriolis and restoring load")


class PlantThrustersSpec(_Strict):
    """Overrides of every thruster, one value for all or one per thruster (in the profile's order)."""

    force_max: PositiveNumber | list[PositiveNumber] | None = Field(default=None, description="[N]")
    force_min: NonPositiveNumber | list[NonPositiveNumber] | None = Field(default=None, description="[N]")
    time_constant: NonNegativeNumber | list[NonNegativeNumber] | None = Field(
        default=None, description="first-order lag [s]"
    )


class ArmServoSpec(_Strict):
    """The arm joints' first-order servo."""

    time_constant: NonNegativeNumber = Field(default=0.05, description="[s]; 0 follows the command at once")
    speed_limit: PositiveNumber | list[PositiveNumber] | None = Field(
        default=None, description="[rad/s], one or per joint; default the robot's joint velocity limits, else none"
    )


class PlantSpec(_Strict):
    """The dynamic plant with overrides (``plant: dynamic`` takes every default)."""

    profile: Annotated[str, Field(min_length=1)] | None = Field(
        default=None, description="vehicle profile: built-in name or file path; default the robot's"
    )
    sub_steps: Annotated[int, Field(ge=1, le=1000)] = Field(
        default=1, description="controller and integration sub-steps per simulation step"
    )
    controller: PlantControllerSpec = Field(default_factory=PlantControllerSpec)
    thrusters: PlantThrustersSpec = Field(default_factory=PlantThrustersSpec)
    arm_servo: ArmServoSpec = Field(default_factory=ArmServoSpec)


def _plant_tag(value: Any) -> str:
    return "plant-overrides" if isinstance(value, dict | PlantSpec) else "plant-name"


PlantField = Annotated[
    Annotated[PlantName, Tag("plant-name")] | Annotated[PlantSpec, Tag("plant-overrides")],
    Discriminator(_plant_tag),
]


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
    tasks: dict[str, TaskDefinition] = Field(min_length=1, description="task id -> definition")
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
    plant: PlantField = Field(
        default=PLANTS.default,
        description=PLANTS.described("the plant, or a mapping of the dynamic plant's overrides"),
    )

    @model_serializer(mode="wrap")
    def _without_default_plant(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # The default plant is left out, so that a kinematic mission dumps (and hashes) as before.
        data: dict[str, Any] = handler(self)
        if data.get("plant") == PLANTS.default:
            del data["plant"]
        return data


def level_task_ids(entry: str | list[str] | LevelSpec) -> list[str]:
    """The task ids of one hierarchy entry."""
    if isinstance(entry, LevelSpec):
        entry = entry.tasks
    return [entry] if isinstance(entry, str) else list(entry)


def mission_json_schema(include_plugins: bool = True) -> dict[str, Any]:
    """The JSON Schema of mission files (``schemas/mission.schema.json`` holds the built-in types only).

    Args:
        include_plugins: also describe the task types of installed plug-ins.
    """
    return json_schema_with(include_plugins, lambda: MissionSpec.model_json_schema(by_alias=True))
