"""The site file format (YAML): seafloor, named points, goal frames, objects; built into an Environment."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import pydantic
from pydantic import BaseModel, ConfigDict, Field

from uvms_mission.errors import InputError
from uvms_mission.formats.expressions import Number
from uvms_mission.formats.yamlfile import (
    FieldPath,
    Positions,
    UnreadableFileError,
    file_version,
    located_problem,
    read_text,
    read_validated,
    resolve_named_file,
)
from uvms_mission.math.geometry import rotation_from_rpy, transform
from uvms_mission.models.environment import (
    CompositeSeafloor,
    Environment,
    HeightmapSeafloor,
    Hill,
    PlaneSeafloor,
    SceneObject,
    Seafloor,
    Slope,
    resolve_point,
)

BUILTIN_SITES_DIR = Path(__file__).parent.parent / "data" / "sites"
MAX_HEIGHTMAP_BYTES = 16 << 20  # 16 MiB of CSV
MAX_HEIGHTMAP_CELLS = 1_000_000  # a 1000 x 1000 grid: 8 MB of heights

Vector2 = Annotated[list[Number], Field(min_length=2, max_length=2)]
Vector3 = Annotated[list[Number], Field(min_length=3, max_length=3)]
PointRef = Vector3 | str


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class PlaneSpec(_Strict):
    """A flat floor."""

    type: Literal["plane"]
    level: Number = Field(description="floor height z [m]")


class HeightmapSpec(_Strict):
    """A grid of heights in a CSV file (rows along y, columns along x), bilinear."""

    type: Literal["heightmap"]
    file: str = Field(min_length=1, description="CSV path, relative to the site file")
    origin: Vector2 = Field(description="(x, y) of the first grid value [m]")
    spacing: Vector2 = Field(description="grid spacing (dx, dy) [m]")

    @pydantic.field_validator("spacing")
    @classmethod
    def _positive(cls, value: list[float]) -> list[float]:
        if min(value) <= 0:
            raise ValueError("spacing must be positive")
        return value


class SlopeSpec(_Strict):
    """A planar slope."""

    gradient: Vector2 = Field(description="dz/dx, dz/dy [m/m]")
    through: Vector2 = Field(default_factory=lambda: [0.0, 0.0], description="point where it adds 0 [m]")


class HillSpec(_Strict):
    """A Gaussian hill (negative amplitude: a hollow)."""

    centre: Vector2
    amplitude: Number
    sigma: Vector2

    @pydantic.field_validator("sigma")
    @classmethod
    def _positive(cls, value: list[float]) -> list[float]:
        if min(value) <= 0:
            raise ValueError("sigma must be positive")
        return value


class CompositeSpec(_Strict):
    """A base level plus slopes and hills."""

    type: Literal["composite"]
    level: Number
    slopes: list[SlopeSpec] = Field(default_factory=list)
    hills: list[HillSpec] = Field(default_factory=list)


SeafloorSpec = Annotated[PlaneSpec | HeightmapSpec | CompositeSpec, Field(discriminator="type")]


class FrameSpec(_Strict):
    """A goal frame: a position (a named point or coordinates) and roll-pitch-yaw."""

    position: PointRef
    rpy: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])


class ObjectSpec(_Strict):
    """An object of the scene."""

    name: str
    shape: Literal["sphere", "cylinder"]
    centre: PointRef
    radius: float = Field(gt=0)
    axis: Vector3 | None = Field(default=None, description="cylinder axis in the world (any length but zero)")
    length: float = Field(default=0.0, ge=0)

    @pydantic.field_validator("axis")
    @classmethod
    def _nonzero(cls, value: list[float] | None) -> list[float] | None:
        if value is not None and not 0 < math.hypot(*value) < math.inf:
            raise ValueError("the axis must have a finite, non-zero length")
        return value


class SiteFile(_Strict):
    """A site description."""

    name: str
    description: str = ""
    seafloor: SeafloorSpec
    points: dict[str, Vector3] = Field(default_factory=dict)
    frames: dict[str, FrameSpec] = Field(default_factory=dict)
    objects: list[ObjectSpec] = Field(default_factory=list)


def _point(
    ref: list[float] | str, points: dict[str, np.ndarray], where: FieldPath, problems: list[tuple[FieldPath, str]]
) -> np.ndarray:
    try:
        return resolve_point(ref, points)
    except ValueError as error:
        problems.append((where, str(error)))
        return np.zeros(3)


_GRIDS: dict[tuple[str, int, int, int], np.ndarray] = {}


def read_heightmap(path: Path) -> np.ndarray:
    """The grid of a heightmap CSV file: one row of comma-separated heights per line.

    Blank lines and lines starting with ``#`` are skipped. Messages name lines and values by
    number, never quote the file's content (it may be any file).

    Raises:
        ValueError: unreadable, not a regular file, larger than :data:`MAX_HEIGHTMAP_BYTES` or
            :data:`MAX_HEIGHTMAP_CELLS`, empty, ragged, or holding a value that is not a finite number.
    """
    version = file_version(path)
    if version is not None and version in _GRIDS:
        return _GRIDS[version]
    try:
        text = read_text(path, MAX_HEIGHTMAP_BYTES)
    except UnreadableFileError as error:
        where = f" (line {error.line}, column {error.column})" if error.line else ""
        raise ValueError(f"{error}{where}") from None
    rows: list[list[float]] = []
    cells = 0
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        row = []
        for column, cell in enumerate(stripped.split(","), start=1):
            try:
                value = float(cell)
            except ValueError:
                raise ValueError(f"line {number}, value {column} is not a number") from None
            if not math.isfinite(value):
                raise ValueError(f"line {number}, value {column} is not a finite number")
            row.append(value)
        if rows and len(row) != len(rows[0]):
            raise ValueError(f"line {number} has {len(row)} values; the first row has {len(rows[0])}")
        cells += len(row)
        if cells > MAX_HEIGHTMAP_CELLS:
            raise ValueError(f"the grid has more than {MAX_HEIGHTMAP_CELLS} values")
        rows.append(row)
    if not rows:
        raise ValueError("the grid is empty (no line of numbers)")
    heights = np.array(rows, dtype=np.float64)
    heights.flags.writeable = False  # shared by every site built from this file
    if version is not None:
        _GRIDS.clear()  # one grid kept: the last one read
        _GRIDS[version] = heights
    return heights


def _seafloor(
    spec: PlaneSpec | HeightmapSpec | CompositeSpec, base: Path, file: str, positions: Positions, prefix: FieldPath
) -> Seafloor:
    if isinstance(spec, PlaneSpec):
        return PlaneSeafloor(spec.level)
    if isinstance(spec, CompositeSpec):
        return CompositeSeafloor(
            spec.level,
            tuple(Slope((s.gradient[0], s.gradient[1]), (s.through[0], s.through[1])) for s in spec.slopes),
            tuple(Hill((h.centre[0], h.centre[1]), h.amplitude, (h.sigma[0], h.sigma[1])) for h in spec.hills),
        )
    grid_path = (base / spec.file) if not Path(spec.file).is_absolute() else Path(spec.file)
    where = (*prefix, "seafloor", "file")
    try:
        heights = read_heightmap(grid_path)
    except ValueError as error:
        raise InputError([located_problem(file, positions, where, f"heightmap {spec.file}: {error}")]) from None
    return HeightmapSeafloor(spec.origin[0], spec.origin[1], spec.spacing[0], spec.spacing[1], heights)


def environment_from_spec(
    spec: SiteFile, base: Path, file: str, positions: Positions, prefix: FieldPath = ()
) -> Environment:
    """Build the numeric environment from a validated site, resolving named points.

    Raises:
        InputError: a name that refers to no point, or an unreadable heightmap.
    """
    problems: list[tuple[FieldPath, str]] = []
    points = {name: np.array(value, dtype=np.float64) for name, value in spec.points.items()}
    frames = {}
    for name, frame in spec.frames.items():
        position = _point(frame.position, points, (*prefix, "frames", name, "position"), problems)
        frames[name] = transform(rotation_from_rpy(*frame.rpy), position)
    objects = []
    for index, obj in enumerate(spec.objects):
        centre = _point(obj.centre, points, (*prefix, "objects", index, "centre"), problems)
        axis = None if obj.axis is None else np.array(obj.axis) / math.hypot(*obj.axis)
        objects.append(SceneObject(obj.name, obj.shape, centre, obj.radius, axis, obj.length))
    if problems:
        raise InputError([located_problem(file, positions, path, message) for path, message in problems])
    return Environment(
        spec.name, _seafloor(spec.seafloor, base, file, positions, prefix), points, frames, objects, spec.description
    )


def load_site(name_or_path: str | Path) -> Environment:
    """Load a built-in site (``robust_site``, ``dexrov_site``) or a site file.

    Raises:
        UnknownNameError: unknown name.
        InputError: invalid file.
    """
    path = resolve_named_file(name_or_path, BUILTIN_SITES_DIR, "site")
    spec, positions = read_validated(path, SiteFile)
    return environment_from_spec(spec, path.parent, str(path), positions)
