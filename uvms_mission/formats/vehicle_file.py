"""The vehicle dynamics profile file format (YAML), validated once and built into a :class:`VehicleProfile`.

A profile gives a vehicle's rigid body, hydrodynamic coefficients, restoring forces, thrusters
and velocity controller, and cites its source. Its vectors and matrices are written in one body
frame, ``frame: frd`` (Fossen's: x forward, y starboard, z down) or ``frame: flu`` (the
product's ``<v>`` and ROS's: x forward, y port, z up); the numbers are converted to FRD once
(``uvms_mission.dynamics.frames``). Hydrodynamic coefficients are written positive (as papers
print them): a damping force opposes the motion, and added mass adds to the inertia.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from uvms_mission.base.arrays import FloatArray
from uvms_mission.dynamics.controller import gains_from_bandwidth
from uvms_mission.dynamics.frames import AXIS_SIGNS, matrix_between
from uvms_mission.dynamics.model import rigid_body_mass
from uvms_mission.dynamics.profile import Thruster, VehicleProfile, VelocityController
from uvms_mission.dynamics.thrusters import AXIS_NAMES, configuration_matrix, missing_axes
from uvms_mission.formats.names import PlainName
from uvms_mission.formats.yamlfile import FieldPath, read_checked, resolve_named_file

BUILTIN_VEHICLES_DIR = Path(__file__).parent.parent / "data" / "vehicles"

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Vector6 = Annotated[list[float], Field(min_length=6, max_length=6)]
Matrix3 = Annotated[list[Vector3], Field(min_length=3, max_length=3)]
Matrix6 = Annotated[list[Vector6], Field(min_length=6, max_length=6)]
PositiveFloat = Annotated[float, Field(gt=0)]
NonNegativeFloat = Annotated[float, Field(ge=0)]
NonNegative6 = Annotated[list[NonNegativeFloat], Field(min_length=6, max_length=6)]
Positive6 = Annotated[list[PositiveFloat], Field(min_length=6, max_length=6)]
AxisName = Literal["surge", "sway", "heave", "roll", "pitch", "yaw"]
_ALL_AXES: tuple[AxisName, ...] = ("surge", "sway", "heave", "roll", "pitch", "yaw")

# Relative tolerance of the symmetry check of inertia and added mass.
SYMMETRY_TOLERANCE = 1e-9


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class DisplacedVolume(_Strict):
    """Buoyancy from the displaced volume: ``B = fluid_density * gravity * displaced_volume``."""

    displaced_volume: PositiveFloat = Field(description="[m^3]")
    fluid_density: PositiveFloat = Field(description="[kg/m^3]")


class ThrusterFile(_Strict):
    """One thruster."""

    name: PlainName = Field(description="names its log columns (thrust.NAME, saturated.NAME)")
    position: Vector3 = Field(description="[m], in the profile's frame")
    direction: Vector3 = Field(description="direction of positive thrust, in the profile's frame (normalised)")
    force_max: PositiveFloat = Field(description="largest thrust [N]")
    force_min: Annotated[float, Field(le=0)] | None = Field(
        default=None, description="most negative thrust [N] (<= 0); default -force_max"
    )
    time_constant: NonNegativeFloat = Field(description="first-order lag of the thrust [s]; 0: none")
    weight: PositiveFloat = Field(default=1.0, description="allocation weight; larger: the thruster works less")


class ControllerFile(_Strict):
    """The velocity controller: per-axis PI gains, given or placed from a bandwidth."""

    bandwidth: PositiveFloat | Positive6 | None = Field(
        default=None, description="closed-loop natural frequency [rad/s], one or per axis; gives kp and ki"
    )
    damping_ratio: PositiveFloat = Field(default=1.0, description="closed-loop damping ratio with bandwidth")
    kp: NonNegative6 | None = Field(default=None, description="proportional gains per axis (overrides bandwidth)")
    ki: NonNegative6 | None = Field(default=None, description="integral gains per axis (overrides bandwidth)")
    feed_forward: bool = Field(default=True, description="add the model's damping, Coriolis and restoring load")
    axes: list[AxisName] = Field(
        default_factory=lambda: list(_ALL_AXES), min_length=1, description="axes the thrusters control"
    )


class VehicleFile(_Strict):
    """A vehicle dynamics profile file."""

    name: PlainName
    description: str = ""
    source: str = Field(min_length=1, description="where the numbers come from")
    frame: Literal["frd", "flu"] = Field(description="body frame of every vector and matrix below")
    mass: PositiveFloat = Field(description="[kg]")
    center_of_gravity: Vector3 = Field(description="r_g [m]")
    inertia: Vector3 | Matrix3 = Field(description="about the CG [kg m^2]: diagonal or 3x3")
    added_mass: Vector6 | Matrix6 = Field(description="positive added mass [kg, kg m, kg m^2]: diagonal or 6x6")
    linear_damping: NonNegative6 = Field(description="[N s/m, N m s/rad], positive")
    quadratic_damping: NonNegative6 = Field(description="[N s^2/m^2, N m s^2/rad^2], positive")
    gravity: PositiveFloat = Field(description="[m/s^2]")
    center_of_buoyancy: Vector3 = Field(description="r_b [m]")
    buoyancy: PositiveFloat | DisplacedVolume = Field(description="[N], or the displaced volume and fluid density")
    thrusters: list[ThrusterFile] = Field(min_length=1)
    controller: ControllerFile


def _matrix(values: list[float] | list[list[float]]) -> FloatArray:
    array = np.asarray(values, dtype=np.float64)
    return np.diag(array) if array.ndim == 1 else array


def _definiteness_problem(matrix: FloatArray, what: str) -> str | None:
    scale = float(np.max(np.abs(matrix))) or 1.0
    asymmetry = float(np.max(np.abs(matrix - matrix.T)))
    if asymmetry > SYMMETRY_TOLERANCE * scale:
        i, j = np.unravel_index(int(np.argmax(np.abs(matrix - matrix.T))), matrix.shape)
        return f"{what} must be symmetric: entry [{i}][{j}] = {matrix[i, j]:g} but [{j}][{i}] = {matrix[j, i]:g}"
    smallest = float(np.min(np.linalg.eigvalsh(matrix)))
    if smallest <= 0:
        return f"{what} must be positive definite; its smallest eigenvalue is {smallest:g}"
    return None


def meaning_problems(spec: VehicleFile) -> list[tuple[FieldPath, str]]:
    """What the schema cannot say field by field: definite matrices, a layout that reaches every controlled axis."""
    problems: list[tuple[FieldPath, str]] = []
    inertia = _matrix(spec.inertia)
    added_mass = _matrix(spec.added_mass)
    for where, matrix, what in (
        (("inertia",), inertia, "the inertia"),
        (("added_mass",), added_mass, "the added mass"),
    ):
        problem = _definiteness_problem(matrix, what)
        if problem is not None:
            problems.append((where, problem))
    names: dict[str, int] = {}
    for index, thruster in enumerate(spec.thrusters):
        if thruster.name in names:
            problems.append(
                (
                    ("thrusters", index, "name"),
                    f"name {thruster.name!r} is taken by thruster {names[thruster.name]}",
                )
            )
        names.setdefault(thruster.name, index)
        if float(np.linalg.norm(thruster.direction)) < 1e-9:
            problems.append((("thrusters", index, "direction"), "the direction must not be zero"))
    if problems:
        return problems
    axes = [AXIS_NAMES.index(axis) for axis in dict.fromkeys(spec.controller.axes)]
    positions = [t.position for t in spec.thrusters]
    directions = [np.asarray(t.direction) / np.linalg.norm(t.direction) for t in spec.thrusters]
    for missing in missing_axes(configuration_matrix(positions, directions), axes):
        problems.append(
            (
                ("thrusters",),
                f"the thrusters cannot produce {missing}, which the controller needs "
                "(add or turn a thruster, or leave the axis out of controller.axes)",
            )
        )
    controller = spec.controller
    for gain in ("kp", "ki"):
        if getattr(controller, gain) is None and controller.bandwidth is None:
            problems.append((("controller",), f"give controller.{gain} or controller.bandwidth"))
    return problems


def profile_from_file(spec: VehicleFile) -> VehicleProfile:
    """Build the numeric profile (FRD) from a validated file (see :func:`meaning_problems`)."""
    signs = AXIS_SIGNS if spec.frame == "flu" else np.ones(3)

    def to_frd_vector(vector: list[float]) -> FloatArray:
        return signs * np.asarray(vector, dtype=np.float64)

    def to_frd_matrix(matrix: FloatArray) -> FloatArray:
        return matrix_between(matrix) if spec.frame == "flu" else matrix

    inertia = to_frd_matrix(_matrix(spec.inertia))
    added_mass = to_frd_matrix(_matrix(spec.added_mass))
    center_of_gravity = to_frd_vector(spec.center_of_gravity)
    buoyancy = spec.buoyancy
    if isinstance(buoyancy, DisplacedVolume):
        buoyancy_force = buoyancy.fluid_density * spec.gravity * buoyancy.displaced_volume
    else:
        buoyancy_force = float(buoyancy)
    thrusters = tuple(
        Thruster(
            name=t.name,
            position=to_frd_vector(t.position),
            direction=to_frd_vector(t.direction) / float(np.linalg.norm(t.direction)),
            force_min=-t.force_max if t.force_min is None else t.force_min,
            force_max=t.force_max,
            time_constant=t.time_constant,
            weight=t.weight,
        )
        for t in spec.thrusters
    )
    controller = spec.controller
    mass_matrix = rigid_body_mass(spec.mass, center_of_gravity, inertia) + added_mass
    if controller.bandwidth is not None:
        kp, ki = gains_from_bandwidth(mass_matrix, controller.bandwidth, controller.damping_ratio)
    else:
        kp = ki = np.zeros(6)
    return VehicleProfile(
        name=spec.name,
        mass=spec.mass,
        center_of_gravity=center_of_gravity,
        inertia_at_cg=inertia,
        added_mass=added_mass,
        linear_damping=np.asarray(spec.linear_damping, dtype=np.float64),
        quadratic_damping=np.asarray(spec.quadratic_damping, dtype=np.float64),
        weight=spec.mass * spec.gravity,
        buoyancy=buoyancy_force,
        center_of_buoyancy=to_frd_vector(spec.center_of_buoyancy),
        thrusters=thrusters,
        controller=VelocityController(
            kp=kp if controller.kp is None else np.asarray(controller.kp, dtype=np.float64),
            ki=ki if controller.ki is None else np.asarray(controller.ki, dtype=np.float64),
            feed_forward=controller.feed_forward,
            controlled_axes=tuple(sorted(AXIS_NAMES.index(axis) for axis in set(controller.axes))),
        ),
        description=spec.description,
        source=spec.source,
    )


def vehicle_file_path(name_or_path: str | Path) -> Path:
    """The file of a built-in profile name or of a user path.

    Raises:
        UnknownNameError: neither; the message lists the built-in profiles.
    """
    return resolve_named_file(name_or_path, BUILTIN_VEHICLES_DIR, "vehicle profile")


def load_vehicle_file(path: Path) -> VehicleFile:
    """Read and validate a profile file, sense included.

    Raises:
        InputError: every problem, located.
    """
    return read_checked(path, VehicleFile, meaning_problems)


def load_vehicle_profile(name_or_path: str | Path) -> VehicleProfile:
    """Load a built-in profile by name (``bluerov2_heavy``, ``rexrov``) or a profile file.

    Raises:
        UnknownNameError: a name that is neither built in nor an existing file.
        InputError: the file is not a valid profile.
    """
    return profile_from_file(load_vehicle_file(vehicle_file_path(name_or_path)))
