"""Compilation of a validated mission into a :class:`Plan` of numeric objects.

This is where pydantic stops: the plan holds the robot model, the environment, task objects in
hierarchy order, the priority levels, the phases and the simulation settings, and nothing of YAML.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from uvms_mission.disturbances import Disturbance
from uvms_mission.environment import Environment, resolve_point
from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.geometry import rotation_from_rpy, transform
from uvms_mission.icat import DEFAULT_LAMBDA, DEFAULT_THRESHOLD, DEFAULT_WEIGHT
from uvms_mission.mission import schema
from uvms_mission.mission.loader import LoadedMission
from uvms_mission.mission.task_specs import TaskSpec
from uvms_mission.phases import AllOf, AltitudeBelow, AnyOf, Condition, ErrorBelow, Phase, TimeInPhase
from uvms_mission.plan import LevelPlan, Plan
from uvms_mission.robot import Robot
from uvms_mission.robot_file import load_robot
from uvms_mission.site_file import environment_from_spec, load_site
from uvms_mission.tasks.parameters import GoalFrame, GoalRef, PointRef
from uvms_mission.tasks.task import Task, TaskArgumentError
from uvms_mission.tasks.vehicle_velocity import VehicleVelocity
from uvms_mission.yamlfile import FieldPath, is_regular_file

Loaded = TypeVar("Loaded")


class _Context:
    """Resolves names against the site and collects located problems."""

    def __init__(self, loaded: LoadedMission, robot: Robot, environment: Environment) -> None:
        self.loaded = loaded
        self.robot = robot
        self.environment = environment
        self.problems: list[Problem] = []

    def problem(self, path: FieldPath, message: str) -> None:
        self.problems.append(self.loaded.problem(path, message))

    def point(self, ref: Sequence[float] | str, path: FieldPath) -> np.ndarray:
        environment = self.environment
        try:
            return resolve_point(ref, environment.points, environment.frames, environment.name)
        except ValueError as error:
            self.problem(path, str(error))
            return np.zeros(3)

    def frame(self, goal: str | GoalFrame, path: FieldPath) -> np.ndarray:
        if isinstance(goal, str):
            if goal in self.environment.frames:
                return self.environment.frames[goal]
            frames = ", ".join(sorted(self.environment.frames)) or "(none)"
            self.problem(path, f"unknown frame {goal!r} in site {self.environment.name}; valid choices: {frames}")
            return np.eye(4)
        roll, pitch, yaw = (float(angle) for angle in goal.rpy)
        return transform(rotation_from_rpy(roll, pitch, yaw), self.point(goal.position, (*path, "position")))


class _TaskContext:
    """The :class:`~uvms_mission.tasks.task.BuildContext` of one task: fields relative to it."""

    def __init__(self, context: _Context, task_id: str) -> None:
        self._context = context
        self._path: FieldPath = ("tasks", task_id)

    @property
    def robot(self) -> Robot:
        return self._context.robot

    def point(self, ref: PointRef, field: str) -> np.ndarray:
        return self._context.point(ref, (*self._path, field))

    def frame(self, goal: GoalRef, field: str) -> np.ndarray:
        return self._context.frame(goal, (*self._path, field))

    def problem(self, field: str, message: str) -> None:
        self._context.problem((*self._path, field), message)


def _build_task(spec: TaskSpec, ctx: _Context, task_id: str) -> Task:
    """The task object of one validated definition (problems are recorded in ``ctx``)."""
    declaration = spec.declaration
    try:
        return declaration.build(spec.parameters(), spec.common(), _TaskContext(ctx, task_id))
    except TaskArgumentError as error:
        ctx.problem(("tasks", task_id), str(error))
        return declaration.example(ctx.robot)


def _level(entry: schema.LevelEntry, tasks: list[Task], indices: list[int]) -> LevelPlan:
    """A level's iCAT parameters: as given, else the defaults of its task type, else the defaults."""
    given = entry if isinstance(entry, schema.LevelSpec) else schema.LevelSpec(tasks=[])
    kinds = {type(tasks[index]) for index in indices}
    type_defaults = next(iter(kinds)).level_parameters if len(kinds) == 1 else {}
    return LevelPlan(
        tuple(indices),
        given.lambda_ if given.lambda_ is not None else type_defaults.get("lambda_", DEFAULT_LAMBDA),
        given.threshold if given.threshold is not None else type_defaults.get("threshold", DEFAULT_THRESHOLD),
        given.weight if given.weight is not None else type_defaults.get("weight", DEFAULT_WEIGHT),
    )


def _condition(spec: Any, task_index: dict[str, int]) -> Condition | None:
    if spec is None:
        return None
    if isinstance(spec, schema.ErrorBelow):
        return ErrorBelow(task_index[spec.error_below.task], spec.error_below.value)
    if isinstance(spec, schema.AltitudeBelow):
        return AltitudeBelow(spec.altitude_below)
    if isinstance(spec, schema.TimeInPhase):
        return TimeInPhase(spec.time_in_phase)
    if isinstance(spec, schema.AllOf):
        return AllOf(tuple(c for c in (_condition(item, task_index) for item in spec.all) if c is not None))
    return AnyOf(tuple(c for c in (_condition(item, task_index) for item in spec.any) if c is not None))


def _load_named(
    loaded: LoadedMission, field: str, load: Callable[[str | Path], Loaded], problems: list[Problem]
) -> Loaded | None:
    """Load the robot or site a mission names: relative to the mission file first, then built in."""
    name = getattr(loaded.spec, field)
    relative = loaded.path.parent / name
    try:
        return load(relative if relative.suffix in (".yaml", ".yml") and is_regular_file(relative) else name)
    except InputError as error:
        problems.extend(error.problems)
    except UvmsMissionError as error:
        problems.append(loaded.problem((field,), str(error)))
    return None


def compile_mission(loaded: LoadedMission) -> Plan:
    """Turn a validated mission into numeric objects.

    Args:
        loaded: the result of :func:`uvms_mission.mission.loader.load_mission`.

    Returns:
        The plan.

    Raises:
        InputError: names that do not resolve (points, frames, robot, site) or sizes that do not
            fit the robot; every problem at once, located in the file.
    """
    spec = loaded.spec
    problems: list[Problem] = []
    robot = _load_named(loaded, "robot", load_robot, problems)
    if isinstance(spec.environment, schema.SiteFile):
        environment: Environment | None = environment_from_spec(
            spec.environment, loaded.path.parent, str(loaded.path), loaded.positions, ("environment",)
        )
    else:
        environment = _load_named(loaded, "environment", load_site, problems)
    if robot is None or environment is None:
        raise InputError(problems)
    ctx = _Context(loaded, robot, environment)

    task_ids: list[str] = []
    tasks: list[Task] = []
    levels: list[LevelPlan] = []
    for entry in spec.hierarchy:
        indices = []
        for task_id in schema.level_task_ids(entry):
            indices.append(len(tasks))
            task_ids.append(task_id)
            tasks.append(_build_task(spec.tasks[task_id], ctx, task_id))
        levels.append(_level(entry, tasks, indices))

    index_of = {task_id: index for index, task_id in enumerate(task_ids)}
    if spec.phases:
        phases = tuple(
            Phase(
                phase.name,
                phase.action,
                np.array([task_id in spec.actions[phase.action] for task_id in task_ids]),
                _condition(phase.until, index_of),
            )
            for phase in spec.phases
        )
    else:
        phases = (Phase("main", "all", np.ones(len(task_ids), dtype=bool), None),)

    joints = robot.q0 if spec.initial_state.joints is None else np.array(spec.initial_state.joints, dtype=np.float64)
    if joints.size != robot.joint_count:
        ctx.problem(("initial_state", "joints"), f"has {joints.size} entries, the robot has {robot.joint_count} joints")
    if ctx.problems:
        raise InputError(ctx.problems)

    disturbances = tuple(
        Disturbance(
            np.array(d.amplitude, dtype=np.float64), d.frequency, d.phase, d.type == "sinusoidal", d.frame == "world"
        )
        for d in spec.disturbances
    )
    return Plan(
        name=spec.name,
        robot=robot,
        environment=environment,
        task_ids=tuple(task_ids),
        tasks=tuple(tasks),
        levels=tuple(levels),
        phases=phases,
        transition_time=spec.transition_time,
        dt=spec.simulation.dt,
        duration=spec.simulation.duration,
        log_every=spec.simulation.log_every,
        integrator=spec.simulation.integrator,
        initial_pose=np.array(spec.initial_state.pose, dtype=np.float64),
        initial_joints=joints,
        coordination=spec.coordination,
        disturbances=disturbances,
        tpik2_top=VehicleVelocity(measured=True) if spec.coordination == "parallel" else None,
    )
