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

FloatArray = NDArray[np.float64]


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
        scale = math.sin(2.0 * math.pi * self.frequency * t + self.phase) if self.sinusoidal else 1.0
        velocity = self.amplitude * scale
        if self.in_world:
            return np.concatenate([vRw @ velocity[:3], vRw @ velocity[3:]])
        return velocity


def total_disturbance(disturbances: Sequence[Disturbance], t: float, vRw: FloatArray) -> FloatArray:
    """Sum of all disturbances at time ``t``, in ``<v>``."""
    total = np.zeros(6)
    for disturbance in disturbances:
        total += disturbance.body_velocity(t, vRw)
    return total
