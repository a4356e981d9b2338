"""Reading a mission file: YAML with positions, overrides, validation, cross-reference checks.

Every problem is reported as ``FILE:LINE:COLUMN: field.path: message``, all at once. A problem in
a value an override set (or created) is reported against ``--set``, and so is one that only the
overrides bring about (``--set hierarchy.2=landing`` repeating a task), naming the override.
An unknown field, task id or action id is named with the closest valid name ("did you mean") and
the valid choices; an override into a task the mission does not define (``--set
tasks.alignmnt.gain=0.1``) names the task id as unknown rather than the ``type`` such a new task lacks.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union, get_args, get_origin

import pydantic

from uvms_mission.errors import InputError, Problem, did_you_mean, shorten, unknown_message
from uvms_mission.formats.mission.limits import DEFAULT_MAX_STEPS, MAX_LOGGED_ROWS
from uvms_mission.formats.mission.schema import (
    AllOf,
    AnyOf,
    Condition,
    ErrorBelow,
    MissionSpec,
    level_task_ids,
)
from uvms_mission.formats.mission.task_specs import TaskDefinition, task_spec_model
from uvms_mission.formats.yamlfile import (
    MAX_DEPTH,
    UNKNOWN_FIELD,
    FieldPath,
    Positions,
    dotted,
    load_yaml,
    located_problem,
    read_yaml,
    validation_messages,
)
from uvms_mission.simulation.mission_record import MissionRecord
from uvms_mission.tasks.registry import task_types

OVERRIDES = "--set"  # where override problems are reported
# How alike a valid name must be to be suggested (difflib's ratio): a swapped or missing letter
# (gian, alignmnt, lnd: 0.75 and up), not a word sharing a few letters (orientation, position: 0.63).


@dataclass(frozen=True)
class LoadedMission:
    """A validated mission and where it came from.

    Attributes:
        spec: the validated mission.
        path: the mission file.
        positions: line and column of every node of the file.
        overrides: the ``dotted.path=value`` overrides applied, as given.
        overridden: the field paths the overrides set or created.
    """

    spec: MissionSpec
    path: Path
    positions: Positions
    overrides: tuple[str, ...] = ()
    overridden: frozenset[FieldPath] = field(default_factory=frozenset)

    def record(self) -> MissionRecord:
        """The mission as plain data, for the run files (which know no schema)."""
        return MissionRecord(str(self.path), tuple(self.overrides), self.spec.model_dump(mode="json", by_alias=True))

    def problem(self, where: FieldPath, message: str) -> Problem:
        """A problem at field path ``where``: against ``--set`` inside an overridden value, else at its file line."""
        if _under(where, self.overridden):
            return Problem(OVERRIDES, 0, 0, dotted(where), message)
        return located_problem(str(self.path), self.positions, where, message)


@dataclass(frozen=True)
class Override:
    """One parsed ``dotted.path=value`` override."""

    text: str
    path: FieldPath
    keys: tuple[str, ...]  # the path's parts as written (mapping keys)
    value: Any


def _under(where: FieldPath, paths: Iterable[FieldPath]) -> bool:
    return any(where[: len(path)] == path for path in paths)


def _index(part: str) -> str | int:
    # ASCII digits only ('²'.isdigit() is true too), and short enough for int().
    return int(part) if part.isascii() and part.isdigit() and len(part) <= 18 else part


def parse_path(text: str) -> FieldPath:
    """The field path of ``dotted.path`` text: ``hierarchy.2`` is ``("hierarchy", 2)``."""
    return tuple(_index(key) for key in text.strip().split("."))


def parse_override(text: str) -> Override:
    """Split ``dotted.path=value``; the value is read as YAML (``0.5``, ``[1, 2, 3]``, ``pi/2``).

    Raises:
        InputError: not of the form ``path=value``, a path deeper than the YAML nesting limit, or
            a value that is not YAML (syntax, duplicate keys, tags, aliases, depth: as in files).
    """
    given = shorten(text, 60) if text.strip() else repr(text)
    not_an_override = InputError([Problem(OVERRIDES, 0, 0, given, "an override is dotted.path=value")])
    if "=" not in text:
        raise not_an_override
    path_text, value_text = text.split("=", 1)
    keys = tuple(path_text.strip().split("."))
    if not path_text.strip() or any(key == "" for key in keys):
        raise not_an_override
    if len(keys) > MAX_DEPTH:
        raise InputError([Problem(OVERRIDES, 0, 0, keys[0], f"a path has at most {MAX_DEPTH} parts")])
    path = tuple(_index(key) for key in keys)
    try:
        value = load_yaml(value_text, OVERRIDES, allow_empty=True)[0] if value_text.strip() else ""
    except InputError as error:
        raise InputError(
            [
                Problem(
                    OVERRIDES,
                    0,
                    0,
                    dotted(path) + ("" if not p.field or p.field.startswith("[") else ".") + p.field,
                    f"value {shorten(value_text)!r}: {p.message}",
                )
                for p in error.problems
            ]
        ) from None
    return Override(text, path, keys, value)


def _set(node: Any, override: Override, depth: int, created: list[FieldPath]) -> Any:
    """A copy of ``node`` with the override's value set at ``override.path[depth:]``.

    Only the containers along the path are copied: the file's data is never changed.

    Raises:
        ValueError: a path that crosses a scalar, or a list index out of range.
    """
    path = override.path
    part, key = path[depth], override.keys[depth]
    last = depth == len(path) - 1
    if isinstance(node, dict):
        copy = dict(node)
        if last:
            copy[key] = override.value
        else:
            if key not in copy:
                created.append(path[: depth + 1])
            copy[key] = _set(copy.get(key, {}), override, depth + 1, created)
        return copy
    if isinstance(node, list) and isinstance(part, int):
        if part >= len(node):
            raise ValueError(f"index {part} is out of range (length {len(node)})")
        items = list(node)
        items[part] = override.value if last else _set(items[part], override, depth + 1, created)
        return items
    raise ValueError(f"{dotted(path[:depth]) or 'the mission'} is not a mapping")


def apply_overrides(data: Any, overrides: Iterable[Override]) -> tuple[Any, frozenset[FieldPath]]:
    """Set each override in the raw mission data (before validation), on copies.

    Returns:
        The changed data and the paths the overrides set or created.

    Raises:
        InputError: a path that crosses a non-mapping, or a list index out of range.
    """
    problems = []
    paths: list[FieldPath] = []
    for override in overrides:
        created: list[FieldPath] = []
        try:
            data = _set(data, override, 0, created)
        except ValueError as error:
            problems.append(Problem(OVERRIDES, 0, 0, dotted(override.path), str(error)))
            continue
        paths += [override.path, *created]
    if problems:
        raise InputError(problems)
    return data, frozenset(paths)


def _condition_task_refs(condition: Condition | None, path: FieldPath) -> Iterable[tuple[FieldPath, str]]:
    if isinstance(condition, ErrorBelow):
        yield (*path, "error_below", "task"), condition.error_below.task
    elif isinstance(condition, AllOf):
        for index, item in enumerate(condition.all):
            yield from _condition_task_refs(item, (*path, "all", index))
    elif isinstance(condition, AnyOf):
        for index, item in enumerate(condition.any):
            yield from _condition_task_refs(item, (*path, "any", index))


def reference_problems(spec: MissionSpec) -> list[tuple[FieldPath, str]]:
    """Cross-reference checks pydantic cannot do field by field.

    Every id in the hierarchy, actions and conditions is defined; no task twice in the hierarchy;
    every task of an action is in the hierarchy; every phase names a defined action; phase
    names are unique; the joints listed fit the robot are checked at compile time.
    """
    problems: list[tuple[FieldPath, str]] = []
    defined = set(spec.tasks)
    in_hierarchy: dict[str, FieldPath] = {}
    for level_index, entry in enumerate(spec.hierarchy):
        for task_id in level_task_ids(entry):
            where: FieldPath = (*("hierarchy", level_index),)
            if task_id not in defined:
                problems.append((where, unknown_message("task", task_id, defined)))
            elif task_id in in_hierarchy:
                problems.append((where, f"task {task_id!r} is already at {dotted(in_hierarchy[task_id])}"))
            else:
                in_hierarchy[task_id] = where
    for action_id, task_ids in spec.actions.items():
        for index, task_id in enumerate(task_ids):
            where = ("actions", action_id, index)
            if task_id not in defined:
                problems.append((where, unknown_message("task", task_id, defined)))
            elif task_id not in in_hierarchy:
                problems.append((where, f"task {task_id!r} is not in the hierarchy"))
    seen_phases: set[str] = set()
    for index, phase in enumerate(spec.phases):
        if phase.name in seen_phases:
            problems.append((("phases", index, "name"), f"phase {phase.name!r} is defined twice"))
        seen_phases.add(phase.name)
        if phase.action not in spec.actions:
            problems.append(
                (
                    ("phases", index, "action"),
                    unknown_message("action", phase.action, spec.actions),
                )
            )
        for where, task_id in _condition_task_refs(phase.until, ("phases", index, "until")):
            if task_id not in in_hierarchy:
                problems.append((where, unknown_message("task", task_id, in_hierarchy)))
    if spec.actions and not spec.phases:
        problems.append((("phases",), "actions are defined but no phase runs them"))
    return problems


def work_problems(spec: MissionSpec, max_steps: int = DEFAULT_MAX_STEPS) -> list[tuple[FieldPath, str]]:
    """Bounds on the work and memory a mission asks for, before anything runs.

    At least one step (``dt`` not longer than ``duration``); at most ``max_steps`` steps
    (``duration / dt``); at most :data:`MAX_LOGGED_ROWS` rows logged (steps / ``log_every``).
    """
    simulation = spec.simulation
    dt, duration = simulation.dt, simulation.duration
    if dt > duration:
        return [(("simulation", "dt"), f"the time step {dt:g} s is longer than the duration {duration:g} s")]
    steps = duration / dt
    if not steps <= max_steps:
        message = f"{duration:g} s at dt = {dt:g} s is {steps:.3g} steps; the limit is {max_steps} (--max-steps)"
        return [(("simulation", "duration"), message)]
    rows = steps / simulation.log_every + len(spec.phases) + 1
    if rows > MAX_LOGGED_ROWS:
        message = (
            f"logging one step in {simulation.log_every} of {steps:.0f} makes {rows:.0f} rows of results; "
            f"the limit is {MAX_LOGGED_ROWS}: log less often"
        )
        return [(("simulation", "log_every"), message)]
    return []


def _task_model(node: Any) -> type[pydantic.BaseModel] | None:
    """The model of a task definition, by its ``type`` (built-in types first: no plug-in scan for them)."""
    type_name = node.get("type") if isinstance(node, dict) else None
    if not isinstance(type_name, str):
        return None
    declaration = task_types(include_plugins=False).get(type_name) or task_types().get(type_name)
    return task_spec_model(declaration) if declaration is not None else None


def _model_of(annotation: Any, node: Any) -> type[pydantic.BaseModel] | None:
    """The model that validates ``node`` under ``annotation``: unwrapped, a union's member that fits it best."""
    if annotation == TaskDefinition:  # validated by the model of its type, looked up when validated
        return _task_model(node)
    if get_origin(annotation) is typing.Annotated:
        return _model_of(get_args(annotation)[0], node)
    if isinstance(annotation, type) and issubclass(annotation, pydantic.BaseModel):
        return annotation
    if get_origin(annotation) in (Union, types.UnionType):
        models = [model for model in (_model_of(member, node) for member in get_args(annotation)) if model]
        keys = set(node) if isinstance(node, dict) else set()
        return max(models, key=lambda model: len(keys & set(_field_names(model))), default=None)
    return None


def _field_names(model: type[pydantic.BaseModel]) -> list[str]:
    return [info.alias or name for name, info in model.model_fields.items()]


def valid_fields(data: Any, where: FieldPath) -> list[str] | None:
    """The fields a mission may have in the mapping at ``where`` (None when that is not known).

    Follows the schema along the path, with the data: a task's fields are its ``type``'s, a
    union's are those of the member the data fits best (a condition's, a level's).
    """
    annotation: Any = MissionSpec
    node = data
    for part in where:
        model = _model_of(annotation, node)
        if model is not None:
            info = next((info for name, info in model.model_fields.items() if part in (name, info.alias)), None)
            if info is None:
                return None
            annotation = info.annotation
        elif get_origin(annotation) in (dict, list):
            annotation = get_args(annotation)[-1]
        else:
            return None
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            node = None
    model = _model_of(annotation, node)
    return _field_names(model) if model is not None else None


def _named_unknown_fields(found: list[tuple[FieldPath, str]], data: Any) -> list[tuple[FieldPath, str]]:
    """Each ``unknown field`` with the closest valid field and the valid fields there."""
    named = []
    for where, message in found:
        choices = valid_fields(data, where[:-1]) if message == UNKNOWN_FIELD and where else None
        if choices is not None:
            message = f"{UNKNOWN_FIELD}; {did_you_mean(where[-1], choices)}valid fields: {', '.join(choices)}"
        named.append((where, message))
    return named


def _validate(data: Any, max_steps: int) -> tuple[MissionSpec | None, list[tuple[FieldPath, str]]]:
    """The validated mission (None when invalid) and every schema, reference and work problem."""
    try:
        spec = MissionSpec.model_validate(data)
    except pydantic.ValidationError as error:
        return None, _named_unknown_fields(validation_messages(error, data), data)
    problems = reference_problems(spec) + work_problems(spec, max_steps)
    return (None if problems else spec), problems


def mission_from_data(
    data: Any,
    positions: Positions,
    path: Path,
    overrides: Sequence[str] = (),
    max_steps: int = DEFAULT_MAX_STEPS,
) -> LoadedMission:
    """Validate the data of a mission file (as :func:`~uvms_mission.formats.yamlfile.read_yaml` gave it) with overrides.

    ``data`` itself is not changed, so one reading of a file serves many sets of overrides.

    Raises:
        InputError: every problem, located in the file or against ``--set``.
    """
    if not isinstance(data, dict):
        raise InputError([Problem(str(path), 1, 1, "", "a mission file is a mapping of fields")])
    parsed: list[Override] = []
    problems: list[Problem] = []
    for text in overrides:
        try:
            parsed.append(parse_override(text))
        except InputError as error:
            problems += error.problems
    try:
        changed, overridden = apply_overrides(data, parsed)
    except InputError as error:
        raise InputError(problems + error.problems) from None
    spec, found = _validate(changed, max_steps)
    unknown = _unknown_task_ids(data, changed, parsed)
    if unknown:
        # Into a task the mission lacks: a mistyped id, reported as such, not as the new task's missing type.
        problems += unknown.values()
        found = [(where, message) for where, message in found if where[:2] not in {("tasks", id) for id in unknown}]
    if spec is None:
        problems += _blame(found, data, parsed, overridden, str(path), positions, max_steps)
    if problems:
        # Overrides that are not even YAML are reported with what the others bring about.
        raise InputError(problems)
    assert spec is not None
    return LoadedMission(spec, path, positions, tuple(overrides), overridden)


def _unknown_task_ids(data: dict[str, Any], changed: Any, overrides: list[Override]) -> dict[str, Problem]:
    """The task ids overrides set fields of that no task has: a mistyped id (``tasks.alignmnt.gain``).

    An override may define a new task: it then gives its ``type`` (``--set tasks.extra.type=altitude``);
    a new id without one is taken for a mistake, named with the closest defined id.
    """
    before: dict[str, Any] = data["tasks"] if isinstance(data.get("tasks"), dict) else {}
    after = changed.get("tasks") if isinstance(changed, dict) else None
    if not isinstance(after, dict):
        return {}
    unknown: dict[str, None] = {}  # in the order the overrides name them
    for override in overrides:
        task_id = override.keys[1] if len(override.keys) >= 2 and override.keys[0] == "tasks" else None
        task = after.get(task_id) if task_id is not None else None
        if task_id is not None and task_id not in before and isinstance(task, dict) and "type" not in task:
            unknown[task_id] = None
    defined = [task_id for task_id in after if task_id not in unknown]
    return {
        task_id: Problem(
            OVERRIDES,
            0,
            0,
            f"tasks.{task_id}",
            f"{unknown_message('task id', task_id, defined)} (a new task needs tasks.{task_id}.type)",
        )
        for task_id in unknown
    }


def _blame(
    found: list[tuple[FieldPath, str]],
    data: Any,
    overrides: list[Override],
    overridden: frozenset[FieldPath],
    file: str,
    positions: Positions,
    max_steps: int,
) -> list[Problem]:
    """Each problem at its file line, or against ``--set`` when an override set its value or caused it."""
    in_file = set(_validate(data, max_steps)[1]) if overrides else set()
    problems = []
    for where, message in found:
        if _under(where, overridden):
            problems.append(Problem(OVERRIDES, 0, 0, dotted(where), message))
        elif (where, message) in in_file or not overrides:
            problems.append(located_problem(file, positions, where, message))
        else:
            # The file alone does not have it: name the first override that brings it in.
            culprit = overrides[-1]
            current = data
            for override in overrides:
                current = apply_overrides(current, [override])[0]
                if (where, message) in _validate(current, max_steps)[1]:
                    culprit = override
                    break
            problems.append(Problem(OVERRIDES, 0, 0, dotted(where), f"{message} (with {culprit.text})"))
    return problems


def load_mission(path: str | Path, overrides: Sequence[str] = (), max_steps: int = DEFAULT_MAX_STEPS) -> LoadedMission:
    """Read and validate a mission file, with ``dotted.path=value`` overrides applied first.

    Args:
        path: the mission YAML file.
        overrides: overrides, validated like the file itself.
        max_steps: the most steps (``duration / dt``) the mission may need.

    Returns:
        The validated mission.

    Raises:
        InputError: the file cannot be read, parsed or validated; lists every problem.
    """
    path = Path(path)
    data, positions = read_yaml(path)
    return mission_from_data(data, positions, path, overrides, max_steps)
