"""The plan a simulation runs: plain numeric objects, built by the mission compiler (or by hand).

Nothing here knows a file format or pydantic: a plan can be built by hand, by the compiler from
a mission file, or received by a sweep worker, and the step loop reads only this.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from uvms_mission.models.disturbances import Disturbance
from uvms_mission.models.environment import Environment
from uvms_mission.models.robot import Robot
from uvms_mission.simulation.phases import Phase
from uvms_mission.tasks.task import Task

if TYPE_CHECKING:
    from uvms_mission.dynamics.profile import DynamicPlant


# Task types one mission may use: the step loop's record of measurements has this many slots.
MAX_TASK_TYPES = 16


@dataclass(frozen=True)
class LevelPlan:
    """One priority level: indices into the plan's task list and its iCAT parameters."""

    task_indices: tuple[int, ...]
    lambda_: float
    threshold: float
    weight: float


@dataclass(frozen=True)
class Plan:
    """A compiled mission, ready to simulate."""

    name: str
    robot: Robot
    environment: Environment
    task_ids: tuple[str, ...]  # hierarchy order
    tasks: tuple[Task, ...]
    levels: tuple[LevelPlan, ...]
    phases: tuple[Phase, ...]
    transition_time: float
    dt: float
    duration: float
    log_every: int
    integrator: str
    initial_pose: np.ndarray
    initial_joints: np.ndarray
    coordination: str
    disturbances: tuple[Disturbance, ...]
    # Parallel coordination: the top task of TPIK 2 (vehicle_velocity pinned to the measured velocity).
    tpik2_top: Task | None = None
    # plant: dynamic: the vehicle profile, servo and sub-steps; None: the kinematic plant (the command is the motion).
    plant: DynamicPlant | None = None

    @property
    def task_types(self) -> tuple[str, ...]:
        """The ``type`` of every task, in hierarchy order."""
        return tuple(task.name for task in self.tasks)
