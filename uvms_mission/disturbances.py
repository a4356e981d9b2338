"""Velocity disturbances (currents): added to the commanded vehicle velocity before integration.

A disturbance gives a 6-vector ``[v, omega]``: constant, or ``amplitude sin(2 pi f t + phase)``;
amplitudes given in the world frame are rotated into ``<v>`` (``blkdiag(vRw, vRw)``) because the
commanded velocity is a body velocity.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from uvms_mission.jit import kernel

FloatArray = NDArray[np.float64]

# Columns of a packed disturbance: amplitude (6), frequency, phase, sinusoidal, in_world.
PACKED_WIDTH = 10


@dataclass(frozen=True)
class Disturbance:
    """One velocity disturbance.

    Attributes:
        amplitude: ``[vx, vy, vz, wx, wy, wz]`` [m/s, rad/s].
        frequency: [Hz]; 0 with ``sinusoidal=False`` is a constant.
        phase: [rad].
        sinusoidal: whether the amplitude is modulated by ``sin(2 pi f t + phase)``.
        in_world: whether the amplitude is expressed in the world frame (else in ``<v>``).
    """

    amplitude: FloatArray
    frequency: float = 0.0
    phase: float = 0.0
    sinusoidal: bool = False
    in_world: bool = True

    def body_velocity(self, t: float, vRw: FloatArray) -> FloatArray:
        """The disturbance at time ``t`` [s], as a body velocity in ``<v>``."""
        return total_disturbance(pack_disturbances([self]), t, np.ascontiguousarray(vRw))


def pack_disturbances(disturbances: Sequence[Disturbance]) -> FloatArray:
    """The disturbances as rows of :data:`PACKED_WIDTH` numbers, for :func:`total_disturbance`."""
    packed = np.zeros((len(disturbances), PACKED_WIDTH))
    for row, disturbance in zip(packed, disturbances, strict=True):
        row[:6] = disturbance.amplitude
        row[6:] = disturbance.frequency, disturbance.phase, float(disturbance.sinusoidal), float(disturbance.in_world)
    return packed


@kernel(inline=True)
def total_disturbance(packed: FloatArray, t: float, vRw: FloatArray) -> FloatArray:
    """Sum of the packed disturbances at time ``t`` [s], in ``<v>``."""
    total = np.zeros(6)
    for row in range(packed.shape[0]):
        scale = 1.0
        if packed[row, 8] != 0.0:
            scale = math.sin(2.0 * math.pi * packed[row, 6] * t + packed[row, 7])
        velocity = packed[row, :6] * scale
        if packed[row, 9] != 0.0:
            total[:3] += vRw @ np.ascontiguousarray(velocity[:3])
            total[3:] += vRw @ np.ascontiguousarray(velocity[3:])
        else:
            total += velocity
    return total
