"""YAML reading that keeps the position of every node, and pydantic errors mapped back to it.

PyYAML's composed node tree carries the line and column of each key and value; we construct plain
Python data from it ourselves, so that duplicate keys (which PyYAML silently overwrites) are
rejected and every dotted field path can be traced back to ``FILE:LINE:COLUMN``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

import pydantic
import yaml

from uvms_mission.errors import InputError, Problem, UnknownNameError

Model = TypeVar("Model", bound=pydantic.BaseModel)
FieldPath = tuple[str | int, ...]
Positions = dict[FieldPath, tuple[int, int]]


class _Constructor(yaml.constructor.SafeConstructor):
    """Safe constructor; mappings are built by :func:`_build` instead, to catch duplicates."""


def _build(node: yaml.Node, path: FieldPath, positions: Positions, problems: list[Problem], file: str) -> Any:
    positions[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        result: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            key = _Constructor().construct_object(key_node, deep=True)
            if not isinstance(key, str | int | float | bool):
                problems.append(
                    Problem(
                        file,
                        key_node.start_mark.line + 1,
                        key_node.start_mark.column + 1,
                        _dotted(path),
                        "mapping keys must be scalars",
                    )
                )
                continue
            key_str = str(key)
            if key_str in result:
                first_line = positions[(*path, key_str)][0]
                problems.append(
                    Problem(
                        file,
                        key_node.start_mark.line + 1,
                        key_node.start_mark.column + 1,
                        _dotted((*path, key_str)),
                        f"duplicate key (first given on line {first_line})",
                    )
                )
                continue
            result[key_str] = _build(value_node, (*path, key_str), positions, problems, file)
            # Point a field at its key, where a reader looks first.
            positions[(*path, key_str)] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
        return result
    if isinstance(node, yaml.SequenceNode):
        return [_build(item, (*path, index), positions, problems, file) for index, item in enumerate(node.value)]
    return _Constructor().construct_object(node, deep=True)


def _dotted(path: FieldPath) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def dotted(path: FieldPath) -> str:
    """Dotted field path for messages: ``tasks.goto.gain``, ``hierarchy[2]``."""
    return _dotted(path)


def load_yaml(text: str, file: str) -> tuple[Any, Positions]:
    """Parse YAML text into plain data plus the position of every node.

    Args:
        text: the YAML document.
        file: the name to report in errors.

    Returns:
        ``(data, positions)``; ``positions`` maps a field path to ``(line, column)``, 1-based.

    Raises:
        InputError: on a syntax error, a duplicate key, or more than one document.
    """
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line, column = (mark.line + 1, mark.column + 1) if mark else (0, 0)
        message = f"YAML syntax error: {error.problem or error.context}"
        raise InputError([Problem(file, line, column, "", message)]) from None
    except yaml.YAMLError as error:
        raise InputError([Problem(file, 0, 0, "", f"YAML error: {error}")]) from None
    if node is None:
        raise InputError([Problem(file, 1, 1, "", "the file is empty")])
    positions: Positions = {}
    problems: list[Problem] = []
    try:
        data = _build(node, (), positions, problems, file)
    except yaml.constructor.ConstructorError as error:
        mark = error.problem_mark
        raise InputError(
            [Problem(file, mark.line + 1 if mark else 0, mark.column + 1 if mark else 0, "", str(error.problem))]
        ) from None
    if problems:
        raise InputError(problems)
    return data, positions


def read_yaml(path: Path) -> tuple[Any, Positions]:
    """Read a YAML file; see :func:`load_yaml`.

    Raises:
        InputError: when the file cannot be read or parsed.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise InputError([Problem(str(path), 0, 0, "", f"cannot read file: {error.strerror or error}")]) from None
    return load_yaml(text, str(path))


def locate(positions: Positions, path: FieldPath) -> tuple[int, int]:
    """Position of the deepest existing node along ``path`` (a missing field points at its parent)."""
    for length in range(len(path), -1, -1):
        prefix = path[:length]
        if prefix in positions:
            return positions[prefix]
    return (0, 0)


def _clean_location(loc: tuple[str | int, ...], data: Any, names_field: bool) -> FieldPath:
    """Drop the union tags pydantic puts in error locations, keeping only real data keys."""
    path: list[str | int] = []
    node = data
    for index, part in enumerate(loc):
        last = index == len(loc) - 1
        if isinstance(node, dict) and isinstance(part, str):
            if part in node:
                node = node[part]
                path.append(part)
            elif last and names_field:
                path.append(part)  # a missing or unknown field: name it
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
            path.append(part)
        elif isinstance(part, int):
            path.append(part)
            node = None
        # Any other string on a scalar node is a union member's tag ('str', 'LevelSpec').
    return tuple(path)


def problems_from_validation(
    error: pydantic.ValidationError, file: str, positions: Positions, data: Any, prefix: FieldPath = ()
) -> list[Problem]:
    """One :class:`Problem` per pydantic error, located through the YAML positions.

    Args:
        error: the validation error.
        file: file name for the messages.
        positions: node positions from :func:`load_yaml`.
        data: the validated data (to tell data keys from union tags in locations).
        prefix: path of the validated data inside the document.

    Returns:
        The problems, in pydantic's order, without repeats.
    """
    collected: list[tuple[FieldPath, str, str]] = []
    for item in error.errors(include_url=False):
        names_field = item["type"] in ("missing", "extra_forbidden")
        path = (*prefix, *_clean_location(tuple(item["loc"]), data, names_field))
        message = item["msg"]
        if message.startswith("Value error, "):
            message = message[len("Value error, ") :]
        if item["type"] == "extra_forbidden":
            message = "unknown field"
        collected.append((path, item["type"], message))
    # A union reports every member; when one member got further into the data, the others'
    # "wrong type" complaints at the shallower path are noise.
    paths = {path for path, _, _ in collected}
    deeper = {path for path in paths if any(len(other) > len(path) and other[: len(path)] == path for other in paths)}
    kept = [(p, t, m) for p, t, m in collected if not (p in deeper and t.endswith("_type"))]
    problems: list[Problem] = []
    for path in dict.fromkeys(p for p, _, _ in kept):
        messages = list(dict.fromkeys(m for p, _, m in kept if p == path))
        type_messages = [m for p, t, m in kept if p == path and t.endswith("_type")]
        if len(type_messages) > 1:
            alternatives = [m.removeprefix("Input should be ") for m in dict.fromkeys(type_messages)]
            messages = [m for m in messages if m not in type_messages] + [
                "Input should be " + " or ".join(alternatives)
            ]
        line, column = locate(positions, path)
        problems.extend(Problem(file, line, column, dotted(path), message) for message in messages)
    return problems


def resolve_named_file(name_or_path: str | Path, builtin_dir: Path, kind: str) -> Path:
    """Path of a built-in file (``builtin_dir/NAME.yaml``) or of a user file.

    Raises:
        UnknownNameError: neither a built-in name nor an existing file; lists the built-in names.
    """
    builtin = builtin_dir / f"{name_or_path}.yaml"
    if isinstance(name_or_path, str) and builtin.is_file():
        return builtin
    path = Path(name_or_path)
    if path.is_file():
        return path
    names = sorted(candidate.stem for candidate in builtin_dir.glob("*.yaml"))
    raise UnknownNameError(kind, str(name_or_path), [*names, f"<path to a {kind} .yaml file>"])


def read_validated(path: Path, model: type[Model]) -> tuple[Model, Positions]:
    """Read a YAML file and validate it against a pydantic model.

    Raises:
        InputError: unreadable, unparsable or invalid; every problem located.
    """
    data, positions = read_yaml(path)
    try:
        return model.model_validate(data), positions
    except pydantic.ValidationError as error:
        raise InputError(problems_from_validation(error, str(path), positions, data)) from None
