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
from typing import Any

import numpy as np

from uvms_mission.base.arrays import FloatArray
from uvms_mission.base.jit import kernel
from uvms_mission.errors import unknown_message

_NO_GRID = np.zeros((1, 1))

# Ray marching: the fixed-point refinement converges in a handful of steps on smooth floors.
_RAY_ITERATIONS = 30
_RAY_TOLERANCE = 1e-9  # [m]
_RAY_MARCH_STEP = 0.25  # [m], fallback search along the ray


PLANE, COMPOSITE, HEIGHTMAP = 0, 1, 2
PackedSeafloor = tuple[int, FloatArray, FloatArray]  # (kind, parameters, grid of heights)


class Seafloor(abc.ABC):
    """A seafloor height field, evaluated by the compiled :func:`seafloor_height`."""

    @abc.abstractmethod
    def pack(self) -> PackedSeafloor:
        """The seafloor as ``(kind, parameters, grid)`` arrays for :func:`seafloor_height`."""

    def height(self, x: float, y: float) -> float:
        """Seafloor height ``z`` [m] below the world point ``(x, y)``."""
        kind, parameters, grid = self.pack()
        return float(seafloor_height(kind, parameters, grid, float(x), float(y)))

    def heights_over(self, xs: Sequence[float], ys: Sequence[float]) -> list[list[float]]:
        """Heights ``z`` [m] over the grid ``xs`` x ``ys``: row ``i`` is ``ys[i]``, column ``j`` is ``xs[j]``."""
        kind, parameters, grid = self.pack()
        # Plain Python, the same arithmetic: a drawing's grid (~1,700 points) takes milliseconds,
        # where compiling the kernel for a run whose ray never needed it took about a second.
        height = seafloor_height.py_func
        return [[float(height(kind, parameters, grid, float(x), float(y))) for x in xs] for y in ys]


@dataclass(frozen=True)
class PlaneSeafloor(Seafloor):
    """A flat, horizontal seafloor at ``z = level`` [m]."""

    level: float

    def pack(self) -> PackedSeafloor:
        """See :meth:`Seafloor.pack`."""
        return PLANE, np.array([self.level], dtype=np.float64), _NO_GRID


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

    def pack(self) -> PackedSeafloor:
        """See :meth:`Seafloor.pack`."""
        parameters = np.array([self.origin_x, self.origin_y, self.spacing_x, self.spacing_y], dtype=np.float64)
        return HEIGHTMAP, parameters, np.ascontiguousarray(self.heights, dtype=np.float64)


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

    def pack(self) -> PackedSeafloor:
        """See :meth:`Seafloor.pack`: ``[level, slopes, hills, (gx, gy, x0, y0) each, (cx, cy, a, sx, sy) each]``."""
        values = [self.level, float(len(self.slopes)), float(len(self.hills))]
        for slope in self.slopes:
            values += [*slope.gradient, *slope.through]
        for hill in self.hills:
            values += [*hill.centre, hill.amplitude, *hill.sigma]
        return COMPOSITE, np.array(values, dtype=np.float64), _NO_GRID


@kernel
def seafloor_height(kind: int, parameters: FloatArray, grid: FloatArray, x: float, y: float) -> float:
    """Height ``z`` [m] of a packed seafloor (:meth:`Seafloor.pack`) below ``(x, y)``.

    A heightmap is interpolated bilinearly and held constant past its border; a composite floor
    adds its planar slopes and Gaussian hills to its level.
    """
    if kind == PLANE:
        return parameters[0]
    if kind == COMPOSITE:
        z = parameters[0]
        slopes, hills = int(parameters[1]), int(parameters[2])
        for index in range(slopes):
            s = 3 + 4 * index
            z += parameters[s] * (x - parameters[s + 2]) + parameters[s + 1] * (y - parameters[s + 3])
        for index in range(hills):
            h = 3 + 4 * slopes + 5 * index
            dx = (x - parameters[h]) / parameters[h + 3]
            dy = (y - parameters[h + 1]) / parameters[h + 4]
            z += parameters[h + 2] * math.exp(-0.5 * (dx * dx + dy * dy))
        return z
    rows, cols = grid.shape
    u = min(max((x - parameters[0]) / parameters[2], 0.0), cols - 1.0)
    v = min(max((y - parameters[1]) / parameters[3], 0.0), rows - 1.0)
    i = min(int(u), cols - 2) if cols > 1 else 0
    j = min(int(v), rows - 2) if rows > 1 else 0
    fu, fv = u - i, v - j
    i1, j1 = min(i + 1, cols - 1), min(j + 1, rows - 1)
    bottom = (1 - fu) * grid[j, i] + fu * grid[j, i1]
    top = (1 - fu) * grid[j1, i] + fu * grid[j1, i1]
    return (1 - fv) * bottom + fv * top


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
    kind, parameters, grid = seafloor.pack()
    h = packed_ray_altitude(
        kind,
        parameters,
        grid,
        np.ascontiguousarray(origin, dtype=np.float64),
        np.ascontiguousarray(direction, dtype=np.float64),
        float(max_range),
    )
    return None if math.isnan(h) else float(h)


@kernel
def _gap(
    kind: int, parameters: FloatArray, grid: FloatArray, origin: FloatArray, direction: FloatArray, length: float
) -> float:
    """Height of the ray point at ``length`` above the floor [m]."""
    down = -direction[2]
    x, y = origin[0] + length * direction[0], origin[1] + length * direction[1]
    return origin[2] - length * down - seafloor_height(kind, parameters, grid, x, y)


def _ray_signature() -> Any:
    from numba import types

    vector = types.float64[::1]
    return types.float64(types.int64, vector, types.float64[:, ::1], vector, vector, types.float64)


@kernel(signature=_ray_signature)
def packed_ray_altitude(
    kind: int, parameters: FloatArray, grid: FloatArray, origin: FloatArray, direction: FloatArray, max_range: float
) -> float:
    """Altitude along a ray over a packed seafloor (see :meth:`Environment.altitude`); NaN: no hit."""
    down = -direction[2]
    if down <= 1e-9:
        return math.nan
    ox, oy, oz = origin[0], origin[1], origin[2]
    dx, dy = direction[0], direction[1]
    if _gap(kind, parameters, grid, origin, direction, 0.0) <= 0.0:
        return math.nan  # the origin is at or under the floor: the ray starts inside it
    # Fixed-point refinement from the vertical guess; exact in one step over a plane.
    length = (oz - seafloor_height(kind, parameters, grid, ox, oy)) / down
    for _ in range(_RAY_ITERATIONS):
        if length < 0.0 or length > 2 * max_range:
            break
        updated = (oz - seafloor_height(kind, parameters, grid, ox + length * dx, oy + length * dy)) / down
        if abs(updated - length) < _RAY_TOLERANCE:
            length = updated
            return length * down if length <= max_range else math.nan
        length = updated
    # Steep terrain: march to the first sign change, then bisect.
    previous = 0.0
    current = _RAY_MARCH_STEP
    while current <= max_range + _RAY_MARCH_STEP:
        if _gap(kind, parameters, grid, origin, direction, current) <= 0.0:
            low, high = previous, current
            for _ in range(60):
                middle = 0.5 * (low + high)
                if _gap(kind, parameters, grid, origin, direction, middle) > 0.0:
                    low = middle
                else:
                    high = middle
            hit = 0.5 * (low + high)
            return hit * down if hit <= max_range else math.nan
        previous, current = current, current + _RAY_MARCH_STEP
    return math.nan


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
    where = f" in site {site}" if site else ""
    raise ValueError(unknown_message("point", ref, {*points, *(frames or {})}, where, none="(none)"))
