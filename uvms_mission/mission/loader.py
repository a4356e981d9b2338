"""Reading a mission file: YAML with positions, overrides, validation, cross-reference checks.

Every problem is reported as ``FILE:LINE:COLUMN: field.path: message``, all at once.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pydantic
import yaml

from uvms_mission.errors import InputError, Problem
from uvms_mission.mission.schema import (
    AllOf,
    AnyOf,
    Condition,
    ErrorBelow,
    MissionSpec,
    level_task_ids,
)
from uvms_mission.yamlfile import FieldPath, Positions, dotted, locate, problems_from_validation, read_yaml


@dataclass(frozen=True)
class LoadedMission:
    """A validated mission and where it came from."""

    spec: MissionSpec
    path: Path
    positions: Positions
    overrides: tuple[str, ...] = ()


def parse_override(text: str) -> tuple[FieldPath, Any]:
    """Split ``dotted.path=value``; the value is read as YAML (``0.5``, ``[1, 2, 3]``, ``pi/2``).

    Raises:
        InputError: not of the form ``path=value``, or a value that is not YAML.
    """
    if "=" not in text:
        raise InputError([Problem("--set", 0, 0, text, "an override is dotted.path=value")])
    path_text, value_text = text.split("=", 1)
    parts: list[str | int] = [int(part) if part.isdigit() else part for part in path_text.strip().split(".")]
    if not path_text.strip() or any(part == "" for part in parts):
        raise InputError([Problem("--set", 0, 0, text, "an override is dotted.path=value")])
    try:
        value = yaml.safe_load(value_text) if value_text.strip() else ""
    except yaml.YAMLError:
        raise InputError([Problem("--set", 0, 0, path_text, f"value {value_text!r} is not valid YAML")]) from None
    return tuple(parts), value


def apply_overrides(data: Any, overrides: Iterable[str]) -> Any:
    """Set each ``dotted.path=value`` in the raw mission data (before validation).

    Raises:
        InputError: a path that crosses a non-mapping, or a list index out of range.
    """
    problems = []
    for text in overrides:
        path, value = parse_override(text)
        node = data
        for index, part in enumerate(path):
            last = index == len(path) - 1
            if isinstance(node, dict):
                key = str(part)
                if last:
                    node[key] = value
                else:
                    node = node.setdefault(key, {})
            elif isinstance(node, list) and isinstance(part, int):
                if part >= len(node):
                    problems.append(
                        Problem("--set", 0, 0, dotted(path), f"index {part} is out of range (length {len(node)})")
                    )
                    break
                if last:
                    node[part] = value
                else:
                    node = node[part]
            else:
                problems.append(
                    Problem("--set", 0, 0, dotted(path), f"{dotted(path[:index]) or 'the mission'} is not a mapping")
                )
                break
    if problems:
        raise InputError(problems)
    return data


def _condition_task_refs(condition: Condition | None, path: FieldPath) -> Iterable[tuple[FieldPath, str]]:
    if isinstance(condition, ErrorBelow):
        yield (*path, "error_below", "task"), condition.error_below.task
    elif isinstance(condition, AllOf):
        for index, item in enumerate(condition.all):
            yield from _condition_task_refs(item, (*path, "all", index))
    elif isinstance(condition, AnyOf):
        for index, item in enumerate(condition.any):
            yield from _condition_task_refs(item, (*path, "any", index))


def _choices(names: Iterable[str]) -> str:
    listed = sorted(names)
    return ", ".join(listed) if listed else "(none defined)"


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
                problems.append((where, f"unknown task {task_id!r}; valid choices: {_choices(defined)}"))
            elif task_id in in_hierarchy:
                problems.append((where, f"task {task_id!r} is already at {dotted(in_hierarchy[task_id])}"))
            else:
                in_hierarchy[task_id] = where
    for action_id, task_ids in spec.actions.items():
        for index, task_id in enumerate(task_ids):
            where = ("actions", action_id, index)
            if task_id not in defined:
                problems.append((where, f"unknown task {task_id!r}; valid choices: {_choices(defined)}"))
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
                    f"unknown action {phase.action!r}; valid choices: {_choices(spec.actions)}",
                )
            )
        for where, task_id in _condition_task_refs(phase.until, ("phases", index, "until")):
            if task_id not in in_hierarchy:
                problems.append((where, f"unknown task {task_id!r}; valid choices: {_choices(in_hierarchy)}"))
    if spec.actions and not spec.phases:
        problems.append((("phases",), "actions are defined but no phase runs them"))
    return problems


def validate_data(data: Any, file: str, positions: Positions) -> MissionSpec:
    """Validate raw mission data; see :func:`load_mission`.

    Raises:
        InputError: every schema and reference problem, located.
    """
    try:
        spec = MissionSpec.model_validate(data)
    except pydantic.ValidationError as error:
        raise InputError(problems_from_validation(error, file, positions, data)) from None
    problems = reference_problems(spec)
    if problems:
        raise InputError([Problem(file, *locate(positions, path), dotted(path), message) for path, message in problems])
    return spec


def load_mission(path: str | Path, overrides: Sequence[str] = ()) -> LoadedMission:
    """Read and validate a mission file, with ``dotted.path=value`` overrides applied first.

    Args:
        path: the mission YAML file.
        overrides: overrides, validated like the file itself.

    Returns:
        The validated mission.

    Raises:
        InputError: the file cannot be read, parsed or validated; lists every problem.
    """
    path = Path(path)
    data, positions = read_yaml(path)
    if not isinstance(data, dict):
        raise InputError([Problem(str(path), 1, 1, "", "a mission file is a mapping of fields")])
    data = apply_overrides(data, overrides)
    try:
        spec = validate_data(data, str(path), positions)
    except InputError as error:
        raise InputError(_blame_overrides(error.problems, overrides)) from None
    return LoadedMission(spec, path, positions, tuple(overrides))


def _blame_overrides(problems: Sequence[Problem], overrides: Sequence[str]) -> list[Problem]:
    """Report a problem inside an overridden value against ``--set``, not the file line it replaced."""
    paths = [dotted(parse_override(text)[0]) for text in overrides]

    def overridden(field: str) -> bool:
        return any(field == path or field.startswith(path + ".") for path in paths)

    return [Problem("--set", 0, 0, p.field, p.message) if overridden(p.field) else p for p in problems]
