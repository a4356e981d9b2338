"""A vehicle's dynamic profile and the dynamic plant's settings: plain numeric data, in FRD.

Built from a profile file by :mod:`uvms_mission.formats.vehicle_file` (which converts FLU data and
checks it), or by hand. Everything here is in Fossen's body frame (x forward, y starboard,
z down); :mod:`uvms_mission.dynamics.frames` says how it meets the product's frames.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from uvms_mission.dynamics.controller import MARGINAL, largest_stable_step, loop_spectral_radius
from uvms_mission.dynamics.model import rigid_body_mass
from uvms_mission.dynamics.thrusters import AXIS_NAMES, configuration_matrix

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Thruster:
    """One thruster.

    Attributes:
        name: names its log columns (``thrust.NAME``).
        position: [m], body frame (FRD).
        direction: unit vector of positive thrust, body frame (FRD).
        force_min: most negative thrust [N] (<= 0).
        force_max: largest thrust [N] (> 0).
        time_constant: of the first-order lag [s]; 0 follows the command at once.
        weight: allocation weight; a larger one makes this thruster work less.
    """

    name: str
    position: FloatArray
    direction: FloatArray
    force_min: float
    force_max: float
    time_constant: float
    weight: float = 1.0


@dataclass(frozen=True)
class VelocityController:
    """The per-axis PI velocity controller (see :mod:`uvms_mission.dynamics.controller`).

    Attributes:
        kp: proportional gains (6) [N s/m, N m s/rad].
        ki: integral gains (6) [N/m, N m/rad].
        feed_forward: add the model's damping, Coriolis and restoring load at the reference.
        controlled_axes: indices (0 surge ... 5 yaw) the thrusters act on; others get no demand.
    """

    kp: FloatArray
    ki: FloatArray
    feed_forward: bool = True
    controlled_axes: tuple[int, ...] = (0, 1, 2, 3, 4, 5)


@dataclass(frozen=True)
class VehicleProfile:
    """A vehicle's rigid body, hydrodynamics, thrusters and velocity controller (FRD, SI).

    Attributes:
        name: profile name.
        mass: [kg].
        center_of_gravity: ``r_g`` [m].
        inertia_at_cg: 3x3 [kg m^2].
        added_mass: ``M_A`` 6x6.
        linear_damping: 6, positive.
        quadratic_damping: 6, positive.
        weight: ``W`` [N].
        buoyancy: ``B`` [N].
        center_of_buoyancy: ``r_b`` [m].
        thrusters: the thrusters.
        controller: the velocity controller.
        description: one line.
        source: where the numbers come from.
    """

    name: str
    mass: float
    center_of_gravity: FloatArray
    inertia_at_cg: FloatArray
    added_mass: FloatArray
    linear_damping: FloatArray
    quadratic_damping: FloatArray
    weight: float
    buoyancy: float
    center_of_buoyancy: FloatArray
    thrusters: tuple[Thruster, ...]
    controller: VelocityController
    description: str = ""
    source: str = ""

    @property
    def rigid_body_mass_matrix(self) -> FloatArray:
        """``M_RB`` (6x6)."""
        return rigid_body_mass(self.mass, self.center_of_gravity, self.inertia_at_cg)

    @property
    def mass_matrix(self) -> FloatArray:
        """``M = M_RB + M_A`` (6x6)."""
        return self.rigid_body_mass_matrix + self.added_mass

    @property
    def configuration_matrix(self) -> FloatArray:
        """``B`` (6 x thrusters)."""
        return configuration_matrix(
            [thruster.position for thruster in self.thrusters], [thruster.direction for thruster in self.thrusters]
        )


@dataclass(frozen=True)
class ArmServo:
    """The arm joints' first-order servo.

    Attributes:
        time_constant: [s]; 0 follows the commanded rate at once.
        speed_limits: per joint [rad/s]; ``None``: unlimited.
    """

    time_constant: float = 0.05
    speed_limits: FloatArray | None = None


@dataclass(frozen=True)
class DynamicPlant:
    """What ``plant: dynamic`` runs: the vehicle profile, the arm servo, the sub-steps per step.

    Attributes:
        profile: the vehicle.
        sub_steps: integration (and controller) sub-steps per simulation step.
        arm_servo: the arm's joint servo.
    """

    profile: VehicleProfile
    sub_steps: int = 1
    arm_servo: ArmServo = field(default_factory=ArmServo)


@dataclass(frozen=True)
class UnstableLoop:
    """A velocity loop unstable at the sub-step: which axis, its gains and the largest stable step."""

    axis: int
    kp: float
    ki: float
    largest_step: float  # [s]; 0: unstable at any step

    @property
    def axis_name(self) -> str:
        """``surge`` ... ``yaw``."""
        return AXIS_NAMES[self.axis]


def unstable_loops(profile: VehicleProfile, step: float) -> list[UnstableLoop]:
    """The controlled axes whose loop (linearised at rest) is unstable at the sub-step ``step`` [s].

    The loop of an axis is its diagonal inertia ``M_ii``, linear damping, PI gains and the
    slowest thruster's lag (see :func:`~uvms_mission.dynamics.controller.loop_spectral_radius`).
    """
    inertia = np.diag(profile.mass_matrix)
    slowest = max((thruster.time_constant for thruster in profile.thrusters), default=0.0)
    found = []
    for axis in profile.controller.controlled_axes:
        arguments = (
            float(inertia[axis]),
            float(profile.linear_damping[axis]),
            float(profile.controller.kp[axis]),
            float(profile.controller.ki[axis]),
            slowest,
        )
        if loop_spectral_radius(*arguments, step) > MARGINAL:
            found.append(UnstableLoop(axis, arguments[2], arguments[3], largest_stable_step(*arguments)))
    return found
