"""The scene: seafloor models, the altitude ray, named points, goal frames and objects.

The seafloor is a height field ``z = height(x, y)`` in the world (z up). The altitude sensor casts
a ray from the vehicle origin along ``-z_v``; the reported altitude is the vertical component of
the hit vector, ``h = o_z - z_hit`` (``d cos(roll) cos(pitch)`` over a plane, for ray length ``d``).
"""

from __future__ import annotations

import abc
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

# Ray marching: the fixed-point refinement converges in a handful of steps on smooth floors.
_RAY_ITERATIONS = 30
_RAY_TOLERANCE = 1e-9  # [m]
_RAY_MARCH_STEP = 0.25  # [m], fallback search along the ray


class Seafloor(abc.ABC):
    """A seafloor height field."""

    @abc.abstractmethod
    def height(self, x: float, y: float) -> float:
        """Seafloor height ``z`` [m] below the world point ``(x, y)``."""


@dataclass(frozen=True)
class PlaneSeafloor(Seafloor):
    """A flat, horizontal seafloor at ``z = level`` [m]."""

    level: float

    def height(self, x: float, y: float) -> float:
        """Seafloor height [m]."""
        return self.level


@dataclass(frozen=True)
class HeightmapSeafloor(Seafloor):
    """A regular grid of heights, bilinearly interpolated and held constant past its border.

    ``heights[j, i]`` is the height at ``x = origin_x + i * spacing_x``, ``y = origin_y + j * spacing_y``.
    """

    origin_x: float
    origin_y: float
    spacing_x: float
    spacing_y: float
    heights: FloatArray

    def __post_init__(self) -> None:
        # The interpolation below divides by the spacing and indexes the grid: refuse what it cannot use.
        if not all(math.isfinite(v) for v in (self.origin_x, self.origin_y, self.spacing_x, self.spacing_y)):
            raise ValueError("heightmap origin and spacing must be finite")
        if not (self.spacing_x > 0 and self.spacing_y > 0):
            raise ValueError("heightmap spacing must be positive")
        if self.heights.ndim != 2 or self.heights.size == 0:
            raise ValueError("heightmap heights must be a non-empty 2-D grid")
        if not np.all(np.isfinite(self.heights)):
            raise ValueError("heightmap heights must be finite")

    def height(self, x: float, y: float) -> float:
        """Seafloor height [m]."""
        rows, cols = self.heights.shape
        u = min(max((x - self.origin_x) / self.spacing_x, 0.0), cols - 1.0)
        v = min(max((y - self.origin_y) / self.spacing_y, 0.0), rows - 1.0)
        i = min(int(u), cols - 2) if cols > 1 else 0
        j = min(int(v), rows - 2) if rows > 1 else 0
        fu, fv = u - i, v - j
        h = self.heights
        i1, j1 = min(i + 1, cols - 1), min(j + 1, rows - 1)
        bottom = (1 - fu) * h[j, i] + fu * h[j, i1]
        top = (1 - fu) * h[j1, i] + fu * h[j1, i1]
        return float((1 - fv) * bottom + fv * top)


@dataclass(frozen=True)
class Slope:
    """A planar slope: ``gradient . ((x, y) - through)`` added to the height [m]."""

    gradient: tuple[float, float]  # [m/m]
    through: tuple[float, float]  # [m]


@dataclass(frozen=True)
class Hill:
    """A Gaussian hill ``amplitude exp(-dx^2/(2 sx^2) - dy^2/(2 sy^2))`` [m]; negative digs a hollow."""

    centre: tuple[float, float]  # [m]
    amplitude: float  # [m]
    sigma: tuple[float, float]  # [m]


@dataclass(frozen=True)
class CompositeSeafloor(Seafloor):
    """A base level plus smooth primitives: planar slopes and Gaussian hills."""

    level: float
    slopes: tuple[Slope, ...] = ()
    hills: tuple[Hill, ...] = ()

    def height(self, x: float, y: float) -> float:
        """Seafloor height [m]."""
        z = self.level
        for slope in self.slopes:
            z += slope.gradient[0] * (x - slope.through[0]) + slope.gradient[1] * (y - slope.through[1])
        for hill in self.hills:
            dx = (x - hill.centre[0]) / hill.sigma[0]
            dy = (y - hill.centre[1]) / hill.sigma[1]
            z += hill.amplitude * math.exp(-0.5 * (dx * dx + dy * dy))
        return z


@dataclass(frozen=True)
class SceneObject:
    """An object of the scene, for conditions, goals and drawing.

    Attributes:
        name: its id.
        shape: ``sphere`` or ``cylinder``.
        centre: centre in the world [m].
        radius: [m].
        axis: unit axis of a cylinder in the world.
        length: length of a cylinder [m].
    """

    name: str
    shape: str
    centre: FloatArray
    radius: float
    axis: FloatArray | None = None
    length: float = 0.0


@dataclass(frozen=True)
class Environment:
    """A site: seafloor, named points, named goal frames and objects."""

    name: str
    seafloor: Seafloor
    points: dict[str, FloatArray] = field(default_factory=dict)
    frames: dict[str, FloatArray] = field(default_factory=dict)  # name -> 4x4 pose in the world
    objects: Sequence[SceneObject] = ()
    description: str = ""

    def altitude(self, origin: FloatArray, direction: FloatArray, max_range: float) -> float | None:
        """Vertical distance from ``origin`` to the seafloor along a ray.

        Args:
            origin: ray origin in the world [m].
            direction: unit ray direction in the world.
            max_range: longest ray length that counts as a hit [m].

        Returns:
            ``origin_z - z_hit`` [m], or ``None`` when the ray does not reach the floor within range
            (pointing upward, or the floor too far).
        """
        return ray_altitude(self.seafloor, origin, direction, max_range)


def ray_altitude(seafloor: Seafloor, origin: FloatArray, direction: FloatArray, max_range: float) -> float | None:
    """See :meth:`Environment.altitude`."""
    down = -float(direction[2])
    if down <= 1e-9:
        return None
    ox, oy, oz = float(origin[0]), float(origin[1]), float(origin[2])
    dx, dy = float(direction[0]), float(direction[1])

    def gap(length: float) -> float:
        return oz - length * down - seafloor.height(ox + length * dx, oy + length * dy)

    if gap(0.0) <= 0.0:
        return None  # the origin is at or under the floor: the ray starts inside it
    # Fixed-point refinement from the vertical guess; exact in one step over a plane.
    length = (oz - seafloor.height(ox, oy)) / down
    for _ in range(_RAY_ITERATIONS):
        if length < 0.0 or length > 2 * max_range:
            break
        updated = (oz - seafloor.height(ox + length * dx, oy + length * dy)) / down
        if abs(updated - length) < _RAY_TOLERANCE:
            length = updated
            return length * down if length <= max_range else None
        length = updated
    # Steep terrain: march to the first sign change, then bisect.
    previous = 0.0
    current = _RAY_MARCH_STEP
    while current <= max_range + _RAY_MARCH_STEP:
        if gap(current) <= 0.0:
            low, high = previous, current
            for _ in range(60):
                middle = 0.5 * (low + high)
                low, high = (middle, high) if gap(middle) > 0.0 else (low, middle)
            hit = 0.5 * (low + high)
            return hit * down if hit <= max_range else None
        previous, current = current, current + _RAY_MARCH_STEP
    return None


def resolve_point(
    ref: Sequence[float] | str,
    points: Mapping[str, FloatArray],
    frames: Mapping[str, FloatArray] | None = None,
    site: str | None = None,
) -> FloatArray:
    """A world point given as coordinates or by name: a named point, or the origin of a named frame.

    Args:
        ref: ``[x, y, z]`` [m] or a name.
        points: named points of the site.
        frames: named frames (4x4 poses) of the site, whose origins may be named too.
        site: the site's name, for the message.

    Raises:
        ValueError: an unknown name; the message lists the valid choices.
    """
    if not isinstance(ref, str):
        return np.array(ref, dtype=np.float64)
    if ref in points:
        return np.asarray(points[ref], dtype=np.float64)
    if frames is not None and ref in frames:
        return np.asarray(frames[ref], dtype=np.float64)[:3, 3].copy()
    names = sorted({*points, *(frames or {})})
    where = f" in site {site}" if site else ""
    raise ValueError(f"unknown point {ref!r}{where}; valid choices: {', '.join(names) or '(none)'}")
