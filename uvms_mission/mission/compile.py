"""Compilation of a validated mission into a :class:`Plan` of numeric objects.

This is where pydantic stops: the plan holds the robot model, the environment, task objects in
hierarchy order, the priority levels, the phases and the simulation settings, and nothing of YAML.
"""

from __future__ import annotations

from collections.abc import Callable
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
from uvms_mission.phases import AllOf, AltitudeBelow, AnyOf, Condition, ErrorBelow, Phase, TimeInPhase
from uvms_mission.plan import LevelPlan, Plan
from uvms_mission.robot import Robot
from uvms_mission.robot_file import load_robot
from uvms_mission.site_file import environment_from_spec, load_site
from uvms_mission.tasks.registry import task_class
from uvms_mission.tasks.task import Activation, Task
from uvms_mission.yamlfile import FieldPath, is_regular_file

Loaded = TypeVar("Loaded")

# The manipulability gradient is small: its level defaults to finer regularization.
MANIPULABILITY_LAMBDA = 1e-6
MANIPULABILITY_THRESHOLD = 1e-4


class _Context:
    """Resolves names against the site and collects located problems."""

    def __init__(self, loaded: LoadedMission, robot: Robot, environment: Environment) -> None:
        self.loaded = loaded
        self.robot = robot
        self.environment = environment
        self.problems: list[Problem] = []

    def problem(self, path: FieldPath, message: str) -> None:
        self.problems.append(self.loaded.problem(path, message))

    def point(self, ref: list[float] | str, path: FieldPath) -> np.ndarray:
        environment = self.environment
        try:
            return resolve_point(ref, environment.points, environment.frames, environment.name)
        except ValueError as error:
            self.problem(path, str(error))
            return np.zeros(3)

    def frame(self, goal: str | schema.GoalFrame, path: FieldPath) -> np.ndarray:
        if isinstance(goal, str):
            if goal in self.environment.frames:
                return self.environment.frames[goal]
            frames = ", ".join(sorted(self.environment.frames)) or "(none)"
            self.problem(path, f"unknown frame {goal!r} in site {self.environment.name}; valid choices: {frames}")
            return np.eye(4)
        return transform(rotation_from_rpy(*goal.rpy), self.point(goal.position, (*path, "position")))


def _activation(spec: Any) -> Activation:
    return Activation(spec.kind, spec.minimum, spec.maximum, spec.buffer)


def _task_arguments(spec: Any, ctx: _Context, path: FieldPath) -> dict[str, Any]:
    """Constructor arguments of the task object for one validated task definition."""
    common = {"gain": spec.gain, "max_speed": spec.max_speed}
    robot = ctx.robot
    if isinstance(spec, schema.VehiclePositionSpec | schema.AlignmentSpec):
        extra: dict[str, Any] = {"target": ctx.point(spec.target, (*path, "target"))}
        if isinstance(spec, schema.AlignmentSpec):
            extra["dofs"] = spec.dofs
        return {**common, **extra, "activation": _activation(spec)}
    if isinstance(spec, schema.VehicleOrientationSpec):
        return {**common, "wRg": rotation_from_rpy(*spec.target), "activation": _activation(spec)}
    if isinstance(spec, schema.ToolPositionSpec | schema.ToolOrientationSpec):
        return {**common, "wTg": ctx.frame(spec.goal, (*path, "goal")), "activation": _activation(spec)}
    if isinstance(spec, schema.AltitudeSpec | schema.ManipulabilitySpec):
        return {**common, "target": spec.target, "activation": _activation(spec)}
    if isinstance(spec, schema.VehicleVelocitySpec):
        measured = spec.velocity == "measured"
        return {**common, "velocity": None if measured else spec.velocity, "measured": measured}
    if isinstance(spec, schema.JointLimitsSpec):
        joints = robot.joint_count
        arguments = {**common}
        for name, default in (("joint_min", robot.joint_min), ("joint_max", robot.joint_max)):
            given = getattr(spec, name)
            if given is not None and len(given) != joints:
                ctx.problem((*path, name), f"has {len(given)} entries, the robot has {joints} joints")
            arguments[name] = default if given is None or len(given) != joints else np.array(given)
        buffer = spec.buffer
        if isinstance(buffer, list) and len(buffer) != joints:
            ctx.problem((*path, "buffer"), f"has {len(buffer)} entries, the robot has {joints} joints")
            buffer = buffer[0] if buffer else 0.0
        arguments["buffer"] = buffer
        return arguments
    if isinstance(spec, schema.PreferredShapeSpec):
        too_big = [joint for joint in spec.joints if joint > robot.joint_count]
        if too_big:
            ctx.problem(
                (*path, "joints"), f"joint {too_big[0]} does not exist; the robot has joints 1..{robot.joint_count}"
            )
        return {
            **common,
            "joints": [min(j, robot.joint_count) - 1 for j in spec.joints],
            "shape": spec.shape,
            "activation": _activation(spec),
        }
    return {**common, "activation": _activation(spec)}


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
        ids = schema.level_task_ids(entry)
        indices = []
        for task_id in ids:
            task_spec = spec.tasks[task_id]
            arguments = _task_arguments(task_spec, ctx, ("tasks", task_id))
            indices.append(len(tasks))
            task_ids.append(task_id)
            tasks.append(task_class(task_spec.type)(**arguments))
        only_manipulability = all(spec.tasks[i].type == "manipulability" for i in ids)
        given = entry if isinstance(entry, schema.LevelSpec) else schema.LevelSpec(tasks=ids)
        levels.append(
            LevelPlan(
                tuple(indices),
                given.lambda_
                if given.lambda_ is not None
                else (MANIPULABILITY_LAMBDA if only_manipulability else DEFAULT_LAMBDA),
                given.threshold
                if given.threshold is not None
                else (MANIPULABILITY_THRESHOLD if only_manipulability else DEFAULT_THRESHOLD),
                given.weight if given.weight is not None else DEFAULT_WEIGHT,
            )
        )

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
        task_types=tuple(spec.tasks[task_id].type for task_id in task_ids),
    )
