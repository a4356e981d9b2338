r"""The task abstraction of the iCAT framework.

A task ``i`` of ``m`` rows is, at every step, four things read from the kinematics snapshot:

- a control variable ``x`` (m rows; reported as one scalar ``value`` for logs and conditions:
  a norm, an angle, an altitude);
- a Jacobian ``J`` (m x 13) with ``xdot = J ydot``, columns ``[qdot (7), v (3), omega (3)]``, the
  vehicle velocities in ``<v>``;
- a reference rate ``xdot_ref`` (m), usually ``gain * error``, optionally saturated uniformly so
  that its largest component is at most ``max_speed``;
- an internal activation ``A`` (m, the diagonal of a diagonal matrix) from the control variable:
  ``1`` for an equality, ``bell_increasing(x, x_max - buffer, x_max)`` for an upper bound,
  ``bell_decreasing(x, x_min, x_min + buffer)`` for a lower bound, the sum of both for two sides.

The simulator multiplies ``A`` by the phase activation of the task and hands the rows to the iCAT
chain at the task's priority level.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from uvms_mission.geometry import saturate
from uvms_mission.icat import _bell_array, _bell_decreasing, _bell_increasing

if TYPE_CHECKING:
    from uvms_mission.kinematics import Kinematics

FloatArray = NDArray[np.float64]
ActivationKind = Literal["equality", "upper", "lower", "two_sided"]


class TaskState(NamedTuple):
    """What a task contributes to one step."""

    jacobian: FloatArray  # J, (m, 13)
    reference: FloatArray  # xdot_ref, (m,)
    activation: FloatArray  # internal activation diagonal, (m,)
    value: float  # the control variable as one scalar, for logs and conditions


@dataclass(frozen=True)
class Activation:
    """Internal activation rule of a task.

    Attributes:
        kind: ``equality``, ``upper`` (``x <= upper``), ``lower`` (``x >= lower``) or ``two_sided``.
        lower: the lower bound (scalar or per row).
        upper: the upper bound (scalar or per row).
        buffer: width of the bell below ``upper`` / above ``lower`` (scalar or per row).
    """

    kind: ActivationKind = "equality"
    lower: float | FloatArray | None = None
    upper: float | FloatArray | None = None
    buffer: float | FloatArray = 0.0

    def __post_init__(self) -> None:
        scalar = all(np.ndim(v) == 0 for v in (self.buffer, self.lower, self.upper))  # type: ignore[arg-type]
        object.__setattr__(self, "_scalar_bounds", scalar)
        object.__setattr__(self, "_row_bounds", {})

    def _bounds(self, rows: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Per-row ``(upper - buffer, upper, lower, lower + buffer)``, built once per row count."""
        cached = self._row_bounds.get(rows)  # type: ignore[attr-defined]
        if cached is None:
            buffer = np.broadcast_to(np.asarray(self.buffer, dtype=np.float64), (rows,))
            nan = np.full(rows, np.nan)
            upper = nan if self.upper is None else np.broadcast_to(np.asarray(self.upper, dtype=np.float64), (rows,))
            lower = nan if self.lower is None else np.broadcast_to(np.asarray(self.lower, dtype=np.float64), (rows,))
            cached = tuple(np.ascontiguousarray(a) for a in (upper - buffer, upper, lower, lower + buffer))
            self._row_bounds[rows] = cached  # type: ignore[attr-defined]
        return cached

    def diagonal(self, x: float | FloatArray, rows: int) -> FloatArray:
        """Activation diagonal for the bounded quantity ``x`` (scalar: the same for every row)."""
        if self.kind == "equality":
            return np.ones(rows)
        if self._scalar_bounds and isinstance(x, float | int):  # type: ignore[attr-defined]
            value = 0.0
            buffer = float(self.buffer)  # type: ignore[arg-type]
            if self.kind in ("upper", "two_sided"):
                upper = float(self.upper)  # type: ignore[arg-type]
                value += _bell_increasing(float(x), upper - buffer, upper, 0.0, 1.0)
            if self.kind in ("lower", "two_sided"):
                lower = float(self.lower)  # type: ignore[arg-type]
                value += _bell_decreasing(float(x), lower, lower + buffer, 0.0, 1.0)
            return np.full(rows, value)
        x_rows = np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=np.float64), (rows,)))
        upper_start, upper_rows, lower_rows, lower_end = self._bounds(rows)
        zeros, ones = np.zeros(rows), np.ones(rows)
        result = np.zeros(rows)
        if self.kind in ("upper", "two_sided"):
            result += _bell_array(x_rows, upper_start, upper_rows, zeros, ones, True)
        if self.kind in ("lower", "two_sided"):
            result += _bell_array(x_rows, lower_rows, lower_end, zeros, ones, False)
        return result


class Task(abc.ABC):
    """Base of every task type; see the module docstring for the math.

    Subclasses set ``type_name`` (the YAML ``type``), ``rows`` and ``summary`` (one line for
    ``uvms tasks``) and implement :meth:`evaluate`.

    Attributes:
        gain: reference gain [1/s].
        max_speed: saturation of the reference (largest component), ``None`` for none.
        activation: the internal activation rule.
    """

    type_name: ClassVar[str]
    summary: ClassVar[str]
    rows: int

    def __init__(self, *, gain: float, max_speed: float | None = None, activation: Activation | None = None) -> None:
        self.gain = float(gain)
        self.max_speed = max_speed
        self.activation = activation or Activation()

    def saturated(self, reference: FloatArray) -> FloatArray:
        """The reference, rescaled into ``max_speed`` when one is set."""
        return reference if self.max_speed is None else saturate(reference, self.max_speed)

    @abc.abstractmethod
    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """Jacobian, reference, internal activation and scalar value at this snapshot."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(gain={self.gain}, max_speed={self.max_speed}, activation={self.activation})"


def vehicle_block(
    rows: int, linear: FloatArray | None = None, angular: FloatArray | None = None, joints: int = 7
) -> FloatArray:
    """Jacobian with zero arm columns and the given linear / angular vehicle blocks."""
    J = np.zeros((rows, joints + 6))
    if linear is not None:
        J[:, joints : joints + 3] = linear
    if angular is not None:
        J[:, joints + 3 :] = angular
    return J
