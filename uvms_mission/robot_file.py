"""The robot description file format (YAML), validated once and turned into a :class:`Robot`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import pydantic
from pydantic import BaseModel, ConfigDict, Field

from uvms_mission.robot import Robot, VelocityLimits, mounting_transform
from uvms_mission.yamlfile import read_validated, resolve_named_file

BUILTIN_ROBOTS_DIR = Path(__file__).parent / "data" / "robots"

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class DHTable(_Strict):
    """Standard DH parameters, one entry per joint."""

    d: list[float] = Field(min_length=1, description="offsets along z [m]")
    a: list[float] = Field(min_length=1, description="lengths along x [m]")
    alpha: list[float] = Field(min_length=1, description="twists about x [rad]")

    @pydantic.model_validator(mode="after")
    def _same_length(self) -> DHTable:
        if not len(self.d) == len(self.a) == len(self.alpha):
            raise ValueError("d, a and alpha must have one entry per joint")
        return self


class JointLimits(_Strict):
    """Joint position limits [rad]."""

    min: list[float]
    max: list[float]


class Arm(_Strict):
    """The manipulator."""

    dh: DHTable
    joint_limits: JointLimits
    q0: list[float] = Field(description="default initial joint positions [rad]")

    @pydantic.model_validator(mode="after")
    def _consistent(self) -> Arm:
        joints = len(self.dh.d)
        for name, values in (
            ("joint_limits.min", self.joint_limits.min),
            ("joint_limits.max", self.joint_limits.max),
            ("q0", self.q0),
        ):
            if len(values) != joints:
                raise ValueError(f"{name} has {len(values)} entries, the arm has {joints} joints")
        if any(low >= high for low, high in zip(self.joint_limits.min, self.joint_limits.max, strict=True)):
            raise ValueError("every joint_limits.min must be below its joint_limits.max")
        return self


class Frame(_Strict):
    """A fixed frame: roll-pitch-yaw [rad] and origin [m]."""

    rpy: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    xyz: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])


class AltitudeSensor(_Strict):
    """A range sensor along ``-z_v`` from the vehicle origin."""

    range: float = Field(gt=0, description="longest ray that reports a hit [m]")


class VelocityLimitsFile(_Strict):
    """Commanded-velocity limits; the command is scaled uniformly into them."""

    joint: list[float] | float | None = Field(default=None, description="[rad/s], one per joint or one for all")
    linear: float | None = Field(default=None, gt=0, description="vehicle linear speed per axis [m/s]")
    angular: float | None = Field(default=None, gt=0, description="vehicle angular speed per axis [rad/s]")


class RobotFile(_Strict):
    """A robot description file."""

    name: str
    description: str = ""
    arm: Arm
    mounting: Frame = Field(description="vTb: the arm base in the vehicle frame")
    tool: Frame = Field(default_factory=Frame, description="eTt: the tool in the end-effector frame")
    altitude_sensor: AltitudeSensor | None = None
    velocity_limits: VelocityLimitsFile | None = None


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
    spec, _ = read_validated(resolve_named_file(name_or_path, BUILTIN_ROBOTS_DIR, "robot"), RobotFile)
    return robot_from_file(spec)
