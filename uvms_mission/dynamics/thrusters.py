"""Thrusters as data: the configuration matrix, allocation with saturation, the first-order lag.

A thruster at position ``r`` pushing along the unit direction ``d`` (body frame) with force
``f`` gives the wrench ``f [d; r x d]``: the columns of the configuration matrix ``B`` (6 x k),
``tau = B f``. The allocation is the weighted pseudo-inverse on the controlled axes ``s``:
``f = W^-1 B_s^T (B_s W^-1 B_s^T)^-1 tau_s``, the least ``f^T W f`` producing ``tau_s``
exactly; a larger weight makes a thruster work less. Each force has limits
``force_min <= f_i <= force_max``; a demand beyond them is scaled as a whole by the largest
factor that fits, so the wrench keeps its direction (it is shorter, never turned). The thrust
follows its command through a first-order lag ``T f' = f_cmd - f``, integrated exactly for a
command held over the step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uvms_mission.base.jit import kernel

FloatArray = NDArray[np.float64]

AXIS_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
# A singular value of B_s below this fraction of the largest is treated as zero (rank check).
RANK_TOLERANCE = 1e-9


def configuration_matrix(positions: ArrayLike, directions: ArrayLike) -> FloatArray:
    """``B`` (6 x k): column i is ``[d_i; r_i x d_i]``.

    Args:
        positions: k x 3 thruster positions [m], body frame.
        directions: k x 3 unit thrust directions, body frame.
    """
    r = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    return np.vstack((d.T, np.cross(r, d).T))


def missing_axes(B: ArrayLike, axes: Sequence[int]) -> list[str]:
    """The controlled ``axes`` a layout cannot produce on their own, each named.

    An axis whose unit wrench is out of reach of ``B[axes]`` is named alone (``"heave"``); one
    that comes only with others, as ``"surge (only together with pitch)"``. Empty when
    ``B[axes]`` has full row rank.
    """
    rows = np.asarray(B, dtype=np.float64)[list(axes)]
    U, singular, _ = np.linalg.svd(rows) if rows.size else (np.eye(len(axes)), np.zeros(0), None)
    largest = float(singular[0]) if singular.size else 0.0
    rank = int(np.sum(singular > RANK_TOLERANCE * largest)) if largest > 0 else 0
    reach = U[:, :rank] @ U[:, :rank].T  # projector onto the wrenches the layout can produce
    missing = []
    for index, axis in enumerate(axes):
        produced = reach[:, index]  # the nearest producible wrench to the unit wrench on `axis`
        if abs(1.0 - produced[index]) <= 1e-9:
            continue
        partners = [AXIS_NAMES[axes[int(j)]] for j in np.flatnonzero(np.abs(produced) > 1e-9) if j != index]
        if not partners:
            missing.append(AXIS_NAMES[axis])
        else:
            missing.append(f"{AXIS_NAMES[axis]} (only together with {', '.join(partners)})")
    return missing


def allocation_matrix(B: ArrayLike, weights: ArrayLike, axes: Sequence[int]) -> FloatArray:
    """``A`` (k x 6) with ``f = A tau``: the weighted pseudo-inverse on ``axes`` (other columns zero).

    Raises:
        numpy.linalg.LinAlgError: the layout cannot produce every axis of ``axes`` (check
            :func:`missing_axes` first).
    """
    B = np.asarray(B, dtype=np.float64)
    inverse_weights = 1.0 / np.asarray(weights, dtype=np.float64)
    rows = B[list(axes)]
    weighted = inverse_weights[:, None] * rows.T  # W^-1 B_s^T, k x m
    A = np.zeros((B.shape[1], 6))
    A[:, list(axes)] = weighted @ np.linalg.inv(rows @ weighted)
    return A


@kernel
def allocate_into(
    A: FloatArray,
    tau: FloatArray,
    force_min: FloatArray,
    force_max: FloatArray,
    forces: FloatArray,
    saturated: FloatArray,
) -> float:
    """Thrust commands for the wrench ``tau``, scaled into the limits; returns the scale (1: none).

    ``forces`` (k) receives ``s A tau`` with the largest ``s <= 1`` that respects every limit;
    ``saturated`` (k) is 1 for a thruster whose unscaled demand was beyond its limit, else 0.
    """
    count = forces.size
    scale = 1.0
    for i in range(count):
        demand = 0.0
        for j in range(6):
            demand += A[i, j] * tau[j]
        forces[i] = demand
        saturated[i] = 0.0
        if demand > force_max[i]:
            saturated[i] = 1.0
            scale = min(scale, force_max[i] / demand)
        elif demand < force_min[i]:
            saturated[i] = 1.0
            scale = min(scale, force_min[i] / demand)
    if scale < 1.0:
        for i in range(count):
            forces[i] *= scale
    return scale


@kernel
def lag_into(forces: FloatArray, commands: FloatArray, time_constants: FloatArray, h: float, mean: FloatArray) -> None:
    """Advance the thrust ``forces`` (k) by ``h`` towards ``commands``; ``mean`` gets their mean over the step.

    ``T f' = f_cmd - f`` with the command held: ``f(h) = f_cmd + (f(0) - f_cmd) e^(-h/T)``;
    a time constant of 0 follows the command at once.
    """
    for i in range(forces.size):
        time_constant = time_constants[i]
        offset = forces[i] - commands[i]
        if time_constant <= 0.0:
            forces[i] = commands[i]
            mean[i] = commands[i]
            continue
        decay = math.exp(-h / time_constant)
        mean[i] = commands[i] + offset * time_constant / h * (1.0 - decay)
        forces[i] = commands[i] + offset * decay
