"""Expansion of a sweep's parameters into its run points, in a deterministic order."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from uvms_mission.sweep.schema import Linspace, Logspace, SweepSpec, Uniform

Point = dict[str, Any]
Origin = dict[str, int | None]
"""Which value of each parameter a point took: its index in the parameter's values (None: a uniform draw)."""


def parameter_values(values: list[Any] | Linspace | Logspace) -> list[Any]:
    """The explicit values of a listed, linspace or logspace parameter."""
    if isinstance(values, Linspace):
        start, stop, num = values.linspace
        return [float(v) for v in np.linspace(start, stop, num)]
    if isinstance(values, Logspace):
        start, stop, num = values.logspace
        return [float(v) for v in np.logspace(start, stop, num)]
    return list(values)


def expand_with_origins(spec: SweepSpec) -> list[tuple[Point, Origin]]:
    """The run points of a sweep with the index of the value each parameter took; see :func:`expand`."""
    paths = list(spec.parameters)
    if spec.mode == "random":
        rng = np.random.default_rng(spec.seed)
        choices = {
            path: parameter_values(values)
            for path, values in spec.parameters.items()
            if not isinstance(values, Uniform)
        }
        drawn = []
        for _ in range(spec.n or 0):
            point: Point = {}
            origin: Origin = {}
            for path, values in spec.parameters.items():
                if isinstance(values, Uniform):
                    low, high = values.uniform
                    point[path], origin[path] = float(rng.uniform(low, high)), None
                else:
                    index = int(rng.integers(len(choices[path])))
                    point[path], origin[path] = choices[path][index], index
            drawn.append((point, origin))
        return drawn
    lists = [list(enumerate(parameter_values(values))) for values in spec.parameters.values()]  # type: ignore[arg-type]
    combined = itertools.product(*lists) if spec.mode == "grid" else zip(*lists, strict=True)
    return [
        (
            {path: value for path, (_, value) in zip(paths, combination, strict=True)},
            {path: index for path, (index, _) in zip(paths, combination, strict=True)},
        )
        for combination in combined
    ]


def expand(spec: SweepSpec) -> list[Point]:
    """The run points of a sweep: path -> value, in the order the runs are numbered.

    ``grid`` varies the last parameter fastest; ``zip`` takes the i-th value of each; ``random``
    draws ``n`` points from ``numpy.random.default_rng(seed)``, parameter by parameter in file
    order (a list is a uniform choice among its values), so a seed always gives the same points.
    The spec has already bounded the number of points (:data:`~uvms_mission.sweep.schema.MAX_POINTS`).
    """
    return [point for point, _ in expand_with_origins(spec)]
