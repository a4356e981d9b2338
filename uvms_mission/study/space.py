"""A study's search space in Optuna's terms: each parameter's distribution, and a trial's values back.

A range is a float (or integer) distribution, on a log scale if asked; a choice is categorical.
Optuna stores categorical values that are numbers, names, booleans or null as they are; a vector
(or any other value) is stored as its JSON text and read back from it.
"""

from __future__ import annotations

import json
from typing import Any

from uvms_mission.study.schema import Choices, Range

_PLAIN = (str, int, float, bool, type(None))


def _labels(space: Choices) -> list[Any]:
    if all(isinstance(value, _PLAIN) for value in space.choice):
        return list(space.choice)
    return [json.dumps(value) for value in space.choice]


def distributions(parameters: dict[str, Range | Choices]) -> dict[str, Any]:
    """Optuna distributions, parameter path -> distribution."""
    from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

    made: dict[str, Any] = {}
    for path, space in parameters.items():
        if isinstance(space, Choices):
            made[path] = CategoricalDistribution(_labels(space))
        elif space.integer:
            made[path] = IntDistribution(int(space.low), int(space.high), log=space.log)
        else:
            made[path] = FloatDistribution(float(space.low), float(space.high), log=space.log)
    return made


def point_of(parameters: dict[str, Range | Choices], params: dict[str, Any]) -> dict[str, Any]:
    """The mission values of a trial's parameters (Optuna's ``trial.params``; those it has), path -> value."""
    point: dict[str, Any] = {}
    for path, space in parameters.items():
        if path not in params:
            continue
        value = params[path]
        if isinstance(space, Choices) and not all(isinstance(v, _PLAIN) for v in space.choice):
            value = json.loads(value)
        point[path] = value
    return point
