"""Velocity disturbances (currents): added to the commanded vehicle velocity before integration.

A disturbance gives a 6-vector ``[v, omega]``: constant, or ``amplitude sin(2 pi f t + phase)``;
amplitudes given in the world frame are rotated into ``<v>`` (``blkdiag(vRw, vRw)``) because the
commanded velocity is a body velocity. Each shape is declared once in :data:`DISTURBANCE_SHAPES`
(its name in mission files, ``disturbances[].type``, its summary, its code in the packed rows
and its Python form); the schema's choices and the checks every shape must pass are read from there.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uvms_mission.base.jit import kernel
from uvms_mission.models.kinds import Kinds

FloatArray = NDArray[np.float64]

# Columns of a packed disturbance: amplitude (6), frequency, phase, shape code, in_world.
PACKED_WIDTH = 10


@dataclass(frozen=True)
class DisturbanceShape:
    """The declaration of a disturbance shape: how the amplitude is modulated in time.

    Attributes:
        name: its name in mission files (``disturbances[].type``).
        summary: one line for the schema and the docs.
        code: its number in the packed rows, which :func:`total_disturbance` branches on.
        modulation: the Python form of the factor on the amplitude, ``(t [s], frequency [Hz],
            phase [rad]) -> factor``: what the kernel must reproduce.
    """

    name: str
    summary: str
    code: float
    modulation: Callable[[float, float, float], float]


# Every disturbance shape, the default first.
DISTURBANCE_SHAPES: Kinds[DisturbanceShape] = Kinds(
    "disturbance type",
    DisturbanceShape("constant", "the amplitude at all times", 0.0, lambda t, frequency, phase: 1.0),
    DisturbanceShape(
        "sinusoidal",
        "amplitude sin(2 pi frequency t + phase)",
        1.0,
        lambda t, frequency, phase: math.sin(2.0 * math.pi * frequency * t + phase),
    ),
)


@dataclass(frozen=True)
class Disturbance:
    """One velocity disturbance.

    Attributes:
        amplitude: ``[vx, vy, vz, wx, wy, wz]`` [m/s, rad/s].
        frequency: [Hz] (sinusoidal).
        phase: [rad] (sinusoidal).
        shape: the name of a :data:`DISTURBANCE_SHAPES` entry: how the amplitude is modulated.
        in_world: whether the amplitude is expressed in the world frame (else in ``<v>``).

    Raises:
        UnknownNameError: an unknown shape; the message lists the valid ones.
    """

    amplitude: FloatArray
    frequency: float = 0.0
    phase: float = 0.0
    shape: str = DISTURBANCE_SHAPES.default
    in_world: bool = True

    def __post_init__(self) -> None:
        DISTURBANCE_SHAPES[self.shape]  # refused here, not as a wrong number in a packed row

    def body_velocity(self, t: float, vRw: FloatArray) -> FloatArray:
        """The disturbance at time ``t`` [s], as a body velocity in ``<v>``."""
        return total_disturbance(pack_disturbances([self]), t, np.ascontiguousarray(vRw))


def disturbance_signature() -> Any:
    """The numba signature of :func:`disturbance_into` (a unit: the step loop calls it through a pointer)."""
    from numba import types

    matrix = types.float64[:, ::1]
    return types.none(matrix, types.float64, matrix, types.float64[::1])


@kernel(signature=disturbance_signature)
def disturbance_into(packed: FloatArray, t: float, vRw: FloatArray, disturbance: FloatArray) -> None:
    """:func:`total_disturbance` into ``disturbance`` (6): the unit of a run with disturbances."""
    total = total_disturbance(packed, t, vRw)
    for i in range(6):
        disturbance[i] = total[i]


def pack_disturbances(disturbances: Sequence[Disturbance]) -> FloatArray:
    """The disturbances as rows of :data:`PACKED_WIDTH` numbers, for :func:`total_disturbance`."""
    packed = np.zeros((len(disturbances), PACKED_WIDTH))
    for row, disturbance in zip(packed, disturbances, strict=True):
        row[:6] = disturbance.amplitude
        code = DISTURBANCE_SHAPES[disturbance.shape].code
        row[6:] = disturbance.frequency, disturbance.phase, code, float(disturbance.in_world)
    return packed


@kernel(inline=True)
def total_disturbance(packed: FloatArray, t: float, vRw: FloatArray) -> FloatArray:
    """Sum of the packed disturbances at time ``t`` [s], in ``<v>``."""
    total = np.zeros(6)
    for row in range(packed.shape[0]):
        scale = 1.0
        if packed[row, 8] != 0.0:
            scale = math.sin(2.0 * math.pi * packed[row, 6] * t + packed[row, 7])
        velocity = np.empty(6)
        for i in range(6):
            velocity[i] = packed[row, i] * scale
        if packed[row, 9] != 0.0:
            linear = vRw @ np.ascontiguousarray(velocity[:3])
            angular = vRw @ np.ascontiguousarray(velocity[3:])
            # Entry by entry: a slice's += brings numba's broadcasting code (seconds of compiling).
            for i in range(3):
                total[i] += linear[i]
                total[3 + i] += angular[i]
        else:
            for i in range(6):
                total[i] += velocity[i]
    return total
