"""The vocabulary of task parameters: what a task type's ``Parameters`` dataclass may use.

A task type declares its own parameters as a frozen stdlib dataclass whose fields carry their
default, their constraints (``annotated_types``: ``Ge``, ``Gt``, ``Len``...) and a description
(:func:`parameter`). The mission file format is derived from these declarations (each ``float``
also accepts arithmetic with ``pi``, a :data:`PointRef` a site point name, a :data:`GoalRef` a
site frame name), so the task layer itself needs no validation library.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Annotated, Any, Literal

from annotated_types import Ge, Gt, Len, MinLen

Vector3 = Annotated[list[float], Len(3, 3)]
Vector6 = Annotated[list[float], Len(6, 6)]
NonNegative = Annotated[float, Ge(0)]
Positive = Annotated[float, Gt(0)]
JointNumbers = Annotated[list[Annotated[int, Ge(1)]], MinLen(1)]
PointRef = Vector3 | str  # world point [m], or the name of a site point
ActivationKind = Literal["equality", "upper", "lower", "two_sided"]


@dataclass(frozen=True)
class GoalFrame:
    """A goal frame in the world: a position (coordinates or a site point name) and roll-pitch-yaw."""

    position: PointRef = dataclasses.field(metadata={"description": "world point [m] or a site point name"})
    rpy: Vector3 = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0], metadata={"description": "[rad]"})


GoalRef = str | GoalFrame  # the name of a site frame, or a frame


def parameter(
    description: str, default: Any = dataclasses.MISSING, *, factory: Any = dataclasses.MISSING, form: Any = None
) -> Any:
    """A dataclass field with a description (shown by ``uvms tasks`` and in the JSON Schema).

    Args:
        description: what the parameter is, with its unit in brackets (``"[m]"``).
        default: its default; none given: the parameter is required.
        factory: a default factory, for mutable defaults.
        form: how the task checks, packs and shows it (:mod:`uvms_mission.tasks.forms`), when
            its annotation does not say (a point, a frame, a fixed-size vector, a number, a
            choice, a flag, joint numbers and a list of numbers per row say it themselves).
    """
    metadata: dict[str, Any] = {"description": description}
    if form is not None:
        metadata["form"] = form
    if factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


@dataclass(frozen=True)
class NoParameters:
    """The parameters of a task type that has none of its own."""
