"""The robot description file format (YAML), validated once and turned into a :class:`Robot`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from uvms_mission.formats.yamlfile import FieldPath, read_checked, resolve_named_file
from uvms_mission.models.robot import Robot, VelocityLimits, mounting_transform

BUILTIN_ROBOTS_DIR = Path(__file__).parent.parent / "data" / "robots"

MAX_JOINTS = 64

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
PositiveFloat = Annotated[float, Field(gt=0)]
JointValues = Annotated[list[float], Field(min_length=0, max_length=MAX_JOINTS)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class DHTable(_Strict):
    """Standard DH parameters, one entry per joint."""

    d: JointValues = Field(description="offsets along z [m]")
    a: JointValues = Field(description="lengths along x [m]")
    alpha: JointValues = Field(description="twists about x [rad]")


class JointLimits(_Strict):
    """Joint position limits [rad]."""

    min: JointValues
    max: JointValues


class Arm(_Strict):
    """The manipulator."""

    dh: DHTable
    joint_limits: JointLimits
    q0: JointValues = Field(description="default initial joint positions [rad]")


class Frame(_Strict):
    """A fixed frame: roll-pitch-yaw [rad] and origin [m]."""

    rpy: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    xyz: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])


class AltitudeSensor(_Strict):
    """A range sensor along ``-z_v`` from the vehicle origin."""

    range: PositiveFloat = Field(description="longest ray that reports a hit [m]")


class VelocityLimitsFile(_Strict):
    """Commanded-velocity limits; the command is scaled uniformly into them.

    A limit is positive: a robot that must not move a joint says so with a task, not a zero limit.
    """

    joint: JointValues | PositiveFloat | None = Field(default=None, description="[rad/s], one per joint or one for all")
    linear: PositiveFloat | None = Field(default=None, description="vehicle linear speed per axis [m/s]")
    angular: PositiveFloat | None = Field(default=None, description="vehicle angular speed per axis [rad/s]")


class RobotFile(_Strict):
    """A robot description file."""

    name: str
    description: str = ""
    arm: Arm
    mounting: Frame = Field(description="vTb: the arm base in the vehicle frame")
    tool: Frame = Field(default_factory=Frame, description="eTt: the tool in the end-effector frame")
    altitude_sensor: AltitudeSensor | None = None
    velocity_limits: VelocityLimitsFile | None = None
    dynamics: Annotated[str, Field(min_length=1)] | None = Field(
        default=None,
        description="default vehicle profile of plant: dynamic: a built-in name or a path relative to this file",
    )


def meaning_problems(spec: RobotFile) -> list[tuple[FieldPath, str]]:
    """What the schema cannot say field by field: one entry per joint everywhere, ordered limits, positive speeds."""
    problems: list[tuple[FieldPath, str]] = []
    arm = spec.arm
    joints = len(arm.dh.d)
    sized: list[tuple[FieldPath, list[float]]] = [
        (("arm", "dh", "a"), arm.dh.a),
        (("arm", "dh", "alpha"), arm.dh.alpha),
        (("arm", "joint_limits", "min"), arm.joint_limits.min),
        (("arm", "joint_limits", "max"), arm.joint_limits.max),
        (("arm", "q0"), arm.q0),
    ]
    joint_speed = None if spec.velocity_limits is None else spec.velocity_limits.joint
    if isinstance(joint_speed, list):
        sized.append((("velocity_limits", "joint"), joint_speed))
        for index, value in enumerate(joint_speed):
            if value <= 0:
                problems.append((("velocity_limits", "joint", index), f"a speed limit must be positive, not {value:g}"))
    for where, values in sized:
        if len(values) != joints:
            problems.append((where, f"has {len(values)} entries; the arm has {joints} joints (dh.d)"))
    if len(arm.joint_limits.min) == len(arm.joint_limits.max):
        for index, (low, high) in enumerate(zip(arm.joint_limits.min, arm.joint_limits.max, strict=True)):
            if not low < high:
                problems.append(
                    (("arm", "joint_limits", "min", index), f"joint {index + 1}: min {low:g} is not below max {high:g}")
                )
    return problems


def robot_from_file(spec: RobotFile) -> Robot:
    """Build the numeric robot from a validated description."""
    limits = VelocityLimits()
    if spec.velocity_limits is not None:
        joint = spec.velocity_limits.joint
        joint_array = (
            None
            if joint is None
            else np.broadcast_to(np.asarray(joint, dtype=np.float64), (len(spec.arm.dh.d),)).copy()
        )
        limits = VelocityLimits(joint_array, spec.velocity_limits.linear, spec.velocity_limits.angular)
    return Robot(
        name=spec.name,
        description=spec.description,
        dh_d=np.array(spec.arm.dh.d, dtype=np.float64),
        dh_a=np.array(spec.arm.dh.a, dtype=np.float64),
        dh_alpha=np.array(spec.arm.dh.alpha, dtype=np.float64),
        joint_min=np.array(spec.arm.joint_limits.min, dtype=np.float64),
        joint_max=np.array(spec.arm.joint_limits.max, dtype=np.float64),
        q0=np.array(spec.arm.q0, dtype=np.float64),
        vTb=mounting_transform(spec.mounting.rpy, spec.mounting.xyz),
        eTt=mounting_transform(spec.tool.rpy, spec.tool.xyz),
        altitude_range=None if spec.altitude_sensor is None else spec.altitude_sensor.range,
        velocity_limits=limits,
    )


def load_robot_file(path: Path) -> RobotFile:
    """Read and validate a robot description file, sense included (see :func:`meaning_problems`).

    Raises:
        InputError: every problem, located.
    """
    return read_checked(path, RobotFile, meaning_problems)


def robot_dynamics_profile(name_or_path: str | Path) -> str | Path | None:
    """The vehicle profile a robot file names for ``plant: dynamic`` (a path is made relative to the file).

    Returns:
        A built-in profile name, a path, or ``None`` when the robot names none.

    Raises:
        UnknownNameError: a name that is neither built in nor an existing file.
        InputError: the file is not a valid robot description.
    """
    path = resolve_named_file(name_or_path, BUILTIN_ROBOTS_DIR, "robot")
    named = load_robot_file(path).dynamics
    if named is None or ("/" not in named and not named.endswith((".yaml", ".yml"))):
        return named
    return path.parent / named


def load_robot(name_or_path: str | Path) -> Robot:
    """Load a built-in robot by name (``robust``, ``dexrov``) or a robot description file.

    Args:
        name_or_path: a built-in name, or the path of a robot YAML file.

    Returns:
        The robot.

    Raises:
        UnknownNameError: a name that is neither built in nor an existing file.
        InputError: the file is not a valid robot description.
    """
    return robot_from_file(load_robot_file(resolve_named_file(name_or_path, BUILTIN_ROBOTS_DIR, "robot")))
