"""The site file format (YAML): seafloor, named points, goal frames, objects; built into an Environment."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import pydantic
from pydantic import BaseModel, ConfigDict, Field

from uvms_mission.environment import (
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
from uvms_mission.errors import InputError, Problem
from uvms_mission.expressions import Number
from uvms_mission.geometry import rotation_from_rpy, transform
from uvms_mission.yamlfile import FieldPath, Positions, dotted, locate, read_validated, resolve_named_file

BUILTIN_SITES_DIR = Path(__file__).parent / "data" / "sites"

Vector2 = Annotated[list[Number], Field(min_length=2, max_length=2)]
Vector3 = Annotated[list[Number], Field(min_length=3, max_length=3)]
PointRef = Vector3 | str


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PlaneSpec(_Strict):
    """A flat floor."""

    type: Literal["plane"]
    level: Number = Field(description="floor height z [m]")


class HeightmapSpec(_Strict):
    """A grid of heights in a CSV file (rows along y, columns along x), bilinear."""

    type: Literal["heightmap"]
    file: str = Field(description="CSV path, relative to the site file")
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
    axis: Vector3 | None = None
    length: float = Field(default=0.0, ge=0)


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


def _seafloor(spec: PlaneSpec | HeightmapSpec | CompositeSpec, base: Path, file: str, positions: Positions) -> Seafloor:
    if isinstance(spec, PlaneSpec):
        return PlaneSeafloor(spec.level)
    if isinstance(spec, CompositeSpec):
        return CompositeSeafloor(
            spec.level,
            tuple(Slope((s.gradient[0], s.gradient[1]), (s.through[0], s.through[1])) for s in spec.slopes),
            tuple(Hill((h.centre[0], h.centre[1]), h.amplitude, (h.sigma[0], h.sigma[1])) for h in spec.hills),
        )
    grid_path = (base / spec.file) if not Path(spec.file).is_absolute() else Path(spec.file)
    line, column = locate(positions, ("seafloor", "file"))
    try:
        heights = np.loadtxt(grid_path, delimiter=",", ndmin=2)
    except (OSError, ValueError) as error:
        raise InputError(
            [Problem(file, line, column, "seafloor.file", f"cannot read heightmap {grid_path}: {error}")]
        ) from None
    if not np.all(np.isfinite(heights)):
        raise InputError([Problem(file, line, column, "seafloor.file", "heightmap has non-finite values")])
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
        axis = None if obj.axis is None else np.array(obj.axis) / max(np.linalg.norm(obj.axis), 1e-12)
        objects.append(SceneObject(obj.name, obj.shape, centre, obj.radius, axis, obj.length))
    if problems:
        raise InputError([Problem(file, *locate(positions, path), dotted(path), message) for path, message in problems])
    return Environment(
        spec.name, _seafloor(spec.seafloor, base, file, positions), points, frames, objects, spec.description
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
