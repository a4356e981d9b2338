"""Expansion of a sweep's parameters into its run points, in a deterministic order, lazily.

A sweep may have up to :data:`~uvms_mission.sweep.schema.MAX_POINTS` points: they are never held
all at once. :class:`Points` is a sequence that builds a point when it is asked for (a grid point
from its index, a random point by drawing in order from the seed).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from typing import Any, overload

import numpy as np

from uvms_mission.sweep.schema import Choice, Linspace, Logspace, Normal, SweepSpec, Uniform

Point = dict[str, Any]
Origin = dict[str, int | None]
"""Which value of each parameter a point took: its index in the parameter's values (None: a continuous draw)."""


def parameter_values(values: list[Any] | Linspace | Logspace) -> list[Any]:
    """The explicit values of a listed, linspace or logspace parameter."""
    if isinstance(values, Linspace):
        start, stop, num = values.linspace
        return [float(v) for v in np.linspace(start, stop, num)]
    if isinstance(values, Logspace):
        start, stop, num = values.logspace
        return [float(v) for v in np.logspace(start, stop, num)]
    return list(values)


def _truncated_normal(rng: np.random.Generator, normal: Normal) -> float:
    """One draw of a normal distribution restricted to its bounds, by inverting the CDF (one uniform draw)."""
    mean, deviation = normal.normal
    if normal.bounds is None:
        return float(rng.normal(mean, deviation))
    from scipy.special import ndtr, ndtri

    low, high = (ndtr((bound - mean) / deviation) for bound in normal.bounds)
    value = mean + deviation * float(ndtri(low + rng.uniform() * (high - low)))
    return min(max(value, normal.bounds[0]), normal.bounds[1])  # rounding at a far tail stays inside


class Points(Sequence[Point]):
    """The run points of a sweep: path -> value, in the order the runs are numbered.

    ``grid`` varies the last parameter fastest; ``zip`` takes the i-th value of each; ``random``
    draws ``n`` points from ``numpy.random.default_rng(seed)``, parameter by parameter in file
    order (a list is a uniform choice among its values, ``choice`` a weighted one, ``uniform`` in
    ``[low, high)``, ``normal`` truncated to its bounds), so a seed always gives the same points
    and the first k points of a longer sweep are those of a shorter one.
    The spec has already bounded the number of points (:data:`~uvms_mission.sweep.schema.MAX_POINTS`).
    """

    def __init__(self, spec: SweepSpec) -> None:
        self.spec = spec
        self.paths = list(spec.parameters)
        self._lists = {
            path: parameter_values(values)  # type: ignore[arg-type]
            for path, values in spec.parameters.items()
            if isinstance(values, list | Linspace | Logspace)
        }
        if spec.mode == "random":
            self._count = spec.n or 0
        elif spec.mode == "zip":
            self._count = len(next(iter(self._lists.values())))
        else:
            self._count = math.prod(len(values) for values in self._lists.values())

    def __len__(self) -> int:
        return self._count

    def with_origins(self) -> Iterator[tuple[Point, Origin]]:
        """Every point in run order with the index of the value each parameter took."""
        if self.spec.mode == "random":
            yield from self._draws()
            return
        lists = [list(enumerate(self._lists[path])) for path in self.paths]
        combined = itertools.product(*lists) if self.spec.mode == "grid" else zip(*lists, strict=True)
        for combination in combined:
            yield (
                {path: value for path, (_, value) in zip(self.paths, combination, strict=True)},
                {path: index for path, (index, _) in zip(self.paths, combination, strict=True)},
            )

    def _draws(self) -> Iterator[tuple[Point, Origin]]:
        rng = np.random.default_rng(self.spec.seed)
        weights = {
            path: np.asarray(values.weights, dtype=float) / sum(values.weights)
            for path, values in self.spec.parameters.items()
            if isinstance(values, Choice) and values.weights is not None
        }
        for _ in range(self._count):
            point: Point = {}
            origin: Origin = {}
            for path, values in self.spec.parameters.items():
                if isinstance(values, Uniform):
                    low, high = values.uniform
                    point[path], origin[path] = float(rng.uniform(low, high)), None
                elif isinstance(values, Normal):
                    point[path], origin[path] = _truncated_normal(rng, values), None
                elif isinstance(values, Choice):
                    if path in weights:
                        index = int(rng.choice(len(values.choice), p=weights[path]))
                    else:
                        index = int(rng.integers(len(values.choice)))
                    point[path], origin[path] = values.choice[index], index
                else:
                    index = int(rng.integers(len(self._lists[path])))
                    point[path], origin[path] = self._lists[path][index], index
            yield point, origin

    def __iter__(self) -> Iterator[Point]:
        return (point for point, _ in self.with_origins())

    @overload
    def __getitem__(self, index: int) -> Point: ...

    @overload
    def __getitem__(self, index: slice) -> list[Point]: ...

    def __getitem__(self, index: int | slice) -> Point | list[Point]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self._count))]
        if index < 0:
            index += self._count
        if not 0 <= index < self._count:
            raise IndexError(f"point {index} of a sweep of {self._count} points")
        if self.spec.mode == "random":  # drawn in order: point i follows the draws of the points before it
            return next(itertools.islice(iter(self), index, None))
        if self.spec.mode == "zip":
            return {path: self._lists[path][index] for path in self.paths}
        point: Point = {}
        for path in reversed(self.paths):
            index, position = divmod(index, len(self._lists[path]))
            point[path] = self._lists[path][position]
        return {path: point[path] for path in self.paths}


def expand(spec: SweepSpec) -> list[Point]:
    """Every run point of a sweep as a list, in the order the runs are numbered; see :class:`Points`."""
    return list(Points(spec))
