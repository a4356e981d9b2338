"""The plants: what turns the kinematic layer's command into the vehicle's and the arm's motion.

Each plant is declared once in :data:`PLANTS` (its name in mission files, ``plant``, its summary
and what it changes in a run); the schema's choices, the default and the checks every plant must
pass are read from there. The dynamic plant's compiled step is :mod:`uvms_mission.dynamics.plant`.
"""

from __future__ import annotations

from dataclasses import dataclass

from uvms_mission.models.kinds import Kinds


@dataclass(frozen=True)
class PlantKind:
    """The declaration of a plant.

    Attributes:
        name: its name in mission files (``plant``).
        summary: one line for the schema and the docs.
        dynamic: whether the vehicle's dynamics move it (a vehicle profile, thrusters and a
            velocity controller; the plan carries a ``DynamicPlant``, the disturbances are a
            current, irrotational); else the command plus the disturbance is the motion and the
            mission's pose integrator (``simulation.integrator``) integrates it.
    """

    name: str
    summary: str
    dynamic: bool


# Every plant, the default first.
PLANTS: Kinds[PlantKind] = Kinds(
    "plant",
    PlantKind("kinematic", "the command (plus the disturbance) is the motion", dynamic=False),
    PlantKind(
        "dynamic",
        "the vehicle's dynamics, thrusters and velocity controller turn the command into motion",
        dynamic=True,
    ),
)
