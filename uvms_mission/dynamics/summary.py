"""Summary figures of a dynamic-plant run, from its logged columns (see ``plant.plant_columns``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.dynamics.plant import VELOCITY_AXES


def tracking_rms(velocity_error: ArrayLike) -> dict[str, float]:
    """RMS of the velocity error per body axis (``vx`` ... ``wz``) [m/s, rad/s].

    Args:
        velocity_error: rows x 6, the ``velocity_error_*`` columns.
    """
    errors = np.asarray(velocity_error, dtype=np.float64).reshape(-1, 6)
    if errors.shape[0] == 0:
        return {axis: float("nan") for axis in VELOCITY_AXES}
    rms = np.sqrt(np.mean(errors**2, axis=0))
    return {axis: float(value) for axis, value in zip(VELOCITY_AXES, rms, strict=True)}


def saturated_fraction(saturation_flags: ArrayLike) -> float:
    """Fraction of the rows in which at least one thruster saturated (0 with no rows).

    Args:
        saturation_flags: rows x k, the ``saturated.*`` columns (1 or 0).
    """
    flags = np.asarray(saturation_flags, dtype=np.float64)
    if flags.ndim != 2 or flags.shape[0] == 0:
        return 0.0
    return float(np.mean(np.any(flags > 0.5, axis=1)))


def peak_thrust(thrusts: ArrayLike, names: Sequence[str]) -> tuple[float, str]:
    """The largest thrust magnitude [N] over the rows, and the thruster that gave it.

    Args:
        thrusts: rows x k, the ``thrust.*`` columns.
        names: the k thruster names.
    """
    forces = np.abs(np.asarray(thrusts, dtype=np.float64))
    if forces.size == 0:
        return 0.0, ""
    row, column = np.unravel_index(int(np.argmax(forces)), forces.shape)
    return float(forces[row, column]), names[int(column)]


def plant_summary(columns: Mapping[str, ArrayLike], thruster_names: Sequence[str]) -> dict[str, Any]:
    """The summary entries of a dynamic-plant run from its columns (name -> values over the rows).

    Computed over the rows given: pass every step's entries for exact fractions, the logged
    rows for the logged steps only.

    Returns:
        ``tracking_rms`` (per axis), ``saturated_fraction``, ``peak_thrust_N`` and
        ``peak_thrust_thruster``.
    """
    velocity_error = np.column_stack([np.asarray(columns[f"velocity_error_{axis}"]) for axis in VELOCITY_AXES])
    flags = np.column_stack([np.asarray(columns[f"saturated.{name}"]) for name in thruster_names])
    thrusts = np.column_stack([np.asarray(columns[f"thrust.{name}"]) for name in thruster_names])
    peak, where = peak_thrust(thrusts, thruster_names)
    return {
        "tracking_rms": tracking_rms(velocity_error),
        "saturated_fraction": saturated_fraction(flags),
        "peak_thrust_N": peak,
        "peak_thrust_thruster": where,
    }
