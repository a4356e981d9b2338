"""Compilation of a validated mission into a :class:`Plan` of numeric objects.

This is where pydantic stops: the plan holds the robot model, the environment, task objects in
hierarchy order, the priority levels, the phases and the simulation settings, and nothing of YAML.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from uvms_mission.errors import InputError, Problem, UvmsMissionError, unknown_message
from uvms_mission.formats.mission import schema
from uvms_mission.formats.mission.loader import LoadedMission
from uvms_mission.formats.mission.task_specs import TaskSpec
from uvms_mission.formats.robot_file import load_robot
from uvms_mission.formats.site_file import environment_from_spec, load_site
from uvms_mission.formats.yamlfile import FieldPath, is_regular_file
from uvms_mission.math.geometry import rotation_from_rpy, transform
from uvms_mission.math.icat import DEFAULT_LAMBDA, DEFAULT_THRESHOLD, DEFAULT_WEIGHT
from uvms_mission.models.disturbances import Disturbance
from uvms_mission.models.environment import Environment, resolve_point
from uvms_mission.models.plants import PLANTS
from uvms_mission.models.robot import Robot
from uvms_mission.simulation.phases import AllOf, AltitudeBelow, AnyOf, Condition, ErrorBelow, Phase, TimeInPhase
from uvms_mission.simulation.plan import MAX_TASK_TYPES, LevelPlan, Plan
from uvms_mission.tasks.parameters import GoalFrame, GoalRef, PointRef
from uvms_mission.tasks.task import Task
from uvms_mission.tasks.vehicle_velocity import VehicleVelocity

if TYPE_CHECKING:
    from uvms_mission.dynamics.profile import DynamicPlant, VehicleProfile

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
            where = f" in site {self.environment.name}"
            self.problem(path, unknown_message("frame", goal, self.environment.frames, where, none="(none)"))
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
        self._context.problem((*self._path, field) if field else self._path, message)


def _build_task(spec: TaskSpec, ctx: _Context, task_id: str) -> Task | None:
    """The task object of one validated definition; None after a problem (recorded in ``ctx``)."""
    return spec.declaration.build(spec.parameters(), spec.common(), _TaskContext(ctx, task_id))


def _level(entry: schema.LevelEntry, tasks: list[Task | None], indices: list[int]) -> LevelPlan:
    """A level's iCAT parameters: as given, else the defaults of its task type, else the defaults."""
    given = entry if isinstance(entry, schema.LevelSpec) else schema.LevelSpec(tasks=[])
    kinds = {type(task) for task in (tasks[index] for index in indices) if task is not None}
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


def _named(loaded: LoadedMission, name: str) -> str | Path:
    """A file a mission names: relative to the mission file when that is a YAML file, else the name as given."""
    relative = loaded.path.parent / name
    return relative if relative.suffix in (".yaml", ".yml") and is_regular_file(relative) else name


def _load_named(
    loaded: LoadedMission, field: str, load: Callable[[str | Path], Loaded], problems: list[Problem]
) -> Loaded | None:
    """Load the robot or site a mission names: relative to the mission file first, then built in."""
    try:
        return load(_named(loaded, getattr(loaded.spec, field)))
    except InputError as error:
        problems.extend(error.problems)
    except UvmsMissionError as error:
        problems.append(loaded.problem((field,), str(error)))
    return None


def _per_item(value: float | list[float] | None, count: int, what: str, where: FieldPath, ctx: _Context) -> list[float]:
    """An override given once for all or once per item, as one value per item ([] when not given or wrong)."""
    if value is None:
        return []
    if not isinstance(value, list):
        return [float(value)] * count
    if len(value) != count:
        ctx.problem(where, f"has {len(value)} entries; give one, or one per {what} ({count})")
        return []
    return [float(item) for item in value]


def _profile_with_overrides(profile: VehicleProfile, spec: schema.PlantSpec, ctx: _Context) -> VehicleProfile:
    """The profile with the mission's controller and thruster overrides applied."""
    from uvms_mission.dynamics.controller import gains_from_bandwidth

    given = spec.controller
    controller = profile.controller
    if given.bandwidth is not None:
        kp, ki = gains_from_bandwidth(profile.mass_matrix, given.bandwidth, given.damping_ratio or 1.0)
        controller = dataclasses.replace(controller, kp=kp, ki=ki)
    if given.kp is not None:
        controller = dataclasses.replace(controller, kp=np.array(given.kp, dtype=np.float64))
    if given.ki is not None:
        controller = dataclasses.replace(controller, ki=np.array(given.ki, dtype=np.float64))
    if given.feed_forward is not None:
        controller = dataclasses.replace(controller, feed_forward=given.feed_forward)
    thrusters = list(profile.thrusters)
    for field in ("force_max", "force_min", "time_constant"):
        where = ("plant", "thrusters", field)
        values = _per_item(getattr(spec.thrusters, field), len(thrusters), "thruster", where, ctx)
        if values:
            changes: list[dict[str, Any]] = [{field: value} for value in values]
            thrusters = [dataclasses.replace(t, **change) for t, change in zip(thrusters, changes, strict=True)]
    for index, thruster in enumerate(thrusters):
        if not thruster.force_min < thruster.force_max:
            ctx.problem(
                ("plant", "thrusters"),
                f"thruster {thruster.name} (#{index}): force_min {thruster.force_min:g} N is not below "
                f"force_max {thruster.force_max:g} N",
            )
    return dataclasses.replace(profile, controller=controller, thrusters=tuple(thrusters))


def _stability_problems(profile: VehicleProfile, spec: schema.PlantSpec, dt: float, ctx: _Context) -> None:
    """One problem per velocity loop the sub-step makes unstable: the axis, its gains, the largest stable step."""
    from uvms_mission.dynamics.profile import unstable_loops

    given = spec.controller
    where: FieldPath = ("plant",)
    for field in ("kp", "ki", "bandwidth"):
        if getattr(given, field) is not None:
            where = ("plant", "controller", field)
            break
    step = dt / spec.sub_steps
    for loop in unstable_loops(profile, step):
        gains = f"kp[{loop.axis}] = {loop.kp:g}, ki[{loop.axis}] = {loop.ki:g}, profile {profile.name}"
        if loop.largest_step <= 0.0:
            ctx.problem(
                where,
                f"the {loop.axis_name} velocity loop ({gains}) is unstable at any step, with the thrusters' lag; "
                "lower ki or raise kp",
            )
            continue
        needed = math.ceil(dt / loop.largest_step)
        ctx.problem(
            where,
            f"the {loop.axis_name} velocity loop ({gains}) is unstable at the sub-step "
            f"{step:g} s (dt / plant.sub_steps); the largest stable step is {loop.largest_step:.3g} s: set "
            f"plant.sub_steps to {needed} or more, or lower the gains",
        )


def _plant(loaded: LoadedMission, robot: Robot, ctx: _Context) -> DynamicPlant | None:
    """The dynamic plant of the mission (None for the kinematic one); problems go to ``ctx``."""
    spec = loaded.spec
    if isinstance(spec.plant, str) and not PLANTS[spec.plant].dynamic:
        return None
    from uvms_mission.dynamics.profile import ArmServo, DynamicPlant
    from uvms_mission.formats.robot_file import robot_dynamics_profile
    from uvms_mission.formats.vehicle_file import BUILTIN_VEHICLES_DIR, load_vehicle_profile

    settings = spec.plant if isinstance(spec.plant, schema.PlantSpec) else schema.PlantSpec()
    where: FieldPath = ("plant", "profile") if settings.profile is not None else ("plant",)
    try:
        name = (
            _named(loaded, settings.profile)
            if settings.profile is not None
            else robot_dynamics_profile(_named(loaded, spec.robot))
        )
        if name is None:
            builtin = ", ".join(sorted(path.stem for path in BUILTIN_VEHICLES_DIR.glob("*.yaml")))
            ctx.problem(
                ("plant",),
                f"robot {robot.name} names no vehicle profile (robot file field dynamics); "
                f"give plant.profile: one of {builtin}, or a profile file",
            )
            return None
        profile = load_vehicle_profile(name)
    except InputError as error:
        ctx.problems.extend(error.problems)
        return None
    except UvmsMissionError as error:
        ctx.problem(where, str(error))
        return None
    for index, disturbance in enumerate(spec.disturbances):
        if any(float(value) != 0.0 for value in disturbance.amplitude[3:]):
            ctx.problem(
                ("disturbances", index, "amplitude"),
                "with plant: dynamic a disturbance is a current (irrotational): its angular part "
                "(the last three entries) must be 0",
            )
    profile = _profile_with_overrides(profile, settings, ctx)
    _stability_problems(profile, settings, spec.simulation.dt, ctx)
    joints = robot.joint_count
    speed = settings.arm_servo.speed_limit
    limits = _per_item(speed, joints, "joint", ("plant", "arm_servo", "speed_limit"), ctx)
    speed_limits = np.array(limits) if limits else robot.velocity_limits.joint
    return DynamicPlant(
        profile=profile,
        sub_steps=settings.sub_steps,
        arm_servo=ArmServo(settings.arm_servo.time_constant, None if speed_limits is None else speed_limits.copy()),
    )


def compile_mission(loaded: LoadedMission) -> Plan:
    """Turn a validated mission into numeric objects.

    Args:
        loaded: the result of :func:`uvms_mission.formats.mission.loader.load_mission`.

    Returns:
        The plan.

    Raises:
        InputError: names that do not resolve (points, frames, robot, site) or sizes that do not
            fit the robot; every problem at once, located in the file.
    """
    spec = loaded.spec
    ctx = _robot_and_site(loaded)
    robot = ctx.robot
    task_ids, tasks, levels = _hierarchy(spec, ctx)
    phases = _phases(spec, task_ids)
    joints = robot.q0 if spec.initial_state.joints is None else np.array(spec.initial_state.joints, dtype=np.float64)
    if joints.size != robot.joint_count:
        ctx.problem(("initial_state", "joints"), f"has {joints.size} entries, the robot has {robot.joint_count} joints")
    plant = _plant(loaded, robot, ctx)
    used_types = {type(task).name for task in tasks if task is not None}
    if len(used_types) > MAX_TASK_TYPES:
        ctx.problem(("tasks",), f"uses {len(used_types)} task types; a mission may use at most {MAX_TASK_TYPES}")
    if ctx.problems:
        raise InputError(ctx.problems)
    return Plan(
        name=spec.name,
        robot=robot,
        environment=ctx.environment,
        task_ids=tuple(task_ids),
        tasks=tuple(task for task in tasks if task is not None),  # all built: no problems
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
        disturbances=_disturbances(spec),
        tpik2_top=VehicleVelocity(velocity="measured") if spec.coordination == "parallel" else None,
        plant=plant,
    )


def _robot_and_site(loaded: LoadedMission) -> _Context:
    """The mission's robot and environment, loaded (from the files named or written inline).

    Raises:
        InputError: a robot or site that cannot be loaded (both reported at once).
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
    return _Context(loaded, robot, environment)


def _hierarchy(spec: schema.MissionSpec, ctx: _Context) -> tuple[list[str], list[Task | None], list[LevelPlan]]:
    """The task ids and task objects (None where one could not be built) in hierarchy order, and the levels."""
    task_ids: list[str] = []
    tasks: list[Task | None] = []
    levels: list[LevelPlan] = []
    for entry in spec.hierarchy:
        indices = []
        for task_id in schema.level_task_ids(entry):
            indices.append(len(tasks))
            task_ids.append(task_id)
            tasks.append(_build_task(spec.tasks[task_id], ctx, task_id))
        levels.append(_level(entry, tasks, indices))
    return task_ids, tasks, levels


def _phases(spec: schema.MissionSpec, task_ids: list[str]) -> tuple[Phase, ...]:
    """The mission's phases, each with its active tasks and exit condition (one ``main`` phase without any)."""
    if not spec.phases:
        return (Phase("main", "all", np.ones(len(task_ids), dtype=bool), None),)
    index_of = {task_id: index for index, task_id in enumerate(task_ids)}
    return tuple(
        Phase(
            phase.name,
            phase.action,
            np.array([task_id in spec.actions[phase.action] for task_id in task_ids]),
            _condition(phase.until, index_of),
        )
        for phase in spec.phases
    )


def _disturbances(spec: schema.MissionSpec) -> tuple[Disturbance, ...]:
    """The mission's disturbances as the step loop applies them."""
    return tuple(
        Disturbance(np.array(d.amplitude, dtype=np.float64), d.frequency, d.phase, d.type, d.frame == "world")
        for d in spec.disturbances
    )
