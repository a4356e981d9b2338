r"""YAML reading that keeps the position of every node, and pydantic errors mapped back to it.

PyYAML's composed node tree carries the line and column of each key and value; we construct plain
Python data from it ourselves, so that duplicate keys (which PyYAML silently overwrites) are
rejected and every dotted field path can be traced back to ``FILE:LINE:COLUMN``.

Input is hostile until read: files must be regular files of bounded size and UTF-8; documents are
bounded in nesting depth and in the number of values aliases may expand to (the "billion laughs");
tags other than the plain YAML types are refused, and so is text that could not be written back
(lone surrogates from ``"\ud800"`` escapes). The data built is plain JSON-like Python: ``str``,
``int``, ``float``, ``bool``, ``None``, ``list`` and ``dict`` with string keys.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import pydantic
import yaml

from uvms_mission.errors import InputError, Problem, UnknownNameError, UvmsMissionError, shorten

Model = TypeVar("Model", bound=pydantic.BaseModel)
FieldPath = tuple[str | int, ...]
Positions = dict[FieldPath, tuple[int, int]]

MAX_FILE_BYTES = 1 << 20  # 1 MiB per YAML file; the shipped ones are below 5 KB
MAX_DEPTH = 64  # nested mappings and lists
MAX_VALUES = 100_000  # values in a document once aliases are expanded

_YAML = "tag:yaml.org,2002:"
# Tags whose scalars become plain values; timestamps and '=' stay the text they are.
_SCALAR_TAGS = {f"{_YAML}{name}" for name in ("str", "int", "float", "bool", "null")}
_TEXT_TAGS = {f"{_YAML}timestamp", f"{_YAML}value"}
_ALLOWED_TAGS = "!!str, !!int, !!float, !!bool, !!null, !!seq, !!map"


class UnreadableFileError(ValueError):
    """A file that cannot be read as text; ``line`` and ``column`` (1-based, 0: unknown) say where."""

    def __init__(self, message: str, line: int = 0, column: int = 0) -> None:
        super().__init__(message)
        self.line = line
        self.column = column


def _file_kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _size(count: int) -> str:
    return f"{count / (1 << 20):.0f} MiB" if count >= 1 << 20 else f"{count / 1024:.0f} KiB"


def read_text(path: Path, max_bytes: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes`` (a leading BOM is dropped).

    Raises:
        UnreadableFileError: missing, not a regular file (directory, pipe, device), too large, or not
            UTF-8; a decoding error gives the byte offset, line and column.
    """
    try:
        status = os.stat(path)
        if not stat.S_ISREG(status.st_mode):
            raise UnreadableFileError(f"cannot read file: it is {_file_kind(status.st_mode)}, not a regular file")
        if status.st_size > max_bytes:
            limit = f"the limit is {max_bytes} ({_size(max_bytes)})"
            raise UnreadableFileError(f"the file has {status.st_size} bytes; {limit}")
        with open(path, "rb") as handle:
            content = handle.read(max_bytes + 1)
    except (OSError, ValueError) as error:
        if isinstance(error, UnreadableFileError):
            raise
        reason = error.strerror if isinstance(error, OSError) and error.strerror else str(error)
        raise UnreadableFileError(f"cannot read file: {reason}") from None
    if len(content) > max_bytes:  # it grew while we looked
        raise UnreadableFileError(f"the file has more than {max_bytes} bytes ({_size(max_bytes)})")
    try:
        return content.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = content.count(b"\n", 0, error.start) + 1
        column = error.start - (content.rfind(b"\n", 0, error.start) + 1) + 1
        raise UnreadableFileError(
            f"not UTF-8 text: byte 0x{content[error.start]:02x} at offset {error.start}; save the file as UTF-8",
            line,
            column,
        ) from None


class NotAFileError(UvmsMissionError):
    """A robot, site or mission named by a path that is not a regular file (a directory, a device)."""


class _LimitError(Exception):
    """A document beyond a limit, at a node."""

    def __init__(self, mark: yaml.Mark | None, message: str) -> None:
        super().__init__(message)
        self.mark = mark
        self.message = message


class _Loader(yaml.SafeLoader):
    """Pure-Python safe loader whose composer refuses documents nested deeper than :data:`MAX_DEPTH`.

    Documents are composed by libyaml (ten times faster, and it refuses nesting beyond 1000
    levels); this loader only re-reads a document libyaml refused, for PyYAML's wording of the
    error. PyYAML composes recursively: refusing at the limit keeps Python's stack out of reach.
    """

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        if self.check_event(yaml.MappingStartEvent, yaml.SequenceStartEvent):
            self._depth += 1
            if self._depth > MAX_DEPTH:
                raise _LimitError(self.peek_event().start_mark, f"nested more than {MAX_DEPTH} levels deep")
            try:
                return super().compose_node(parent, index)
            finally:
                self._depth -= 1
        return super().compose_node(parent, index)


_FastLoader: type = getattr(yaml, "CSafeLoader", _Loader)


class _Builder:
    """Plain data from a composed node graph, with positions, duplicate keys and limits checked."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.constructor = yaml.constructor.SafeConstructor()
        self.positions: Positions = {}
        self.problems: list[Problem] = []

    def problem(self, node: yaml.Node, path: FieldPath, message: str) -> None:
        self.problems.append(Problem(self.file, *_position(node.start_mark), _dotted(path), message))

    def build(self, node: yaml.Node, path: FieldPath) -> Any:
        """The data of ``node``, a graph :func:`_measure` has bounded (depth, size, no cycle)."""
        self.positions[path] = _position(node.start_mark)
        if isinstance(node, yaml.ScalarNode):
            return self.scalar(node, path)
        if node.tag not in (f"{_YAML}map", f"{_YAML}seq"):
            self.problem(node, path, f"unsupported YAML tag {_tag(node.tag)}; allowed: {_ALLOWED_TAGS}")
            return None
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, (*path, index)) for index, item in enumerate(node.value)]
        return self.mapping(node, path)  # type: ignore[arg-type]

    def mapping(self, node: yaml.MappingNode, path: FieldPath) -> dict[str, Any]:
        result: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if key_node.tag == f"{_YAML}merge":
                self.problem(key_node, path, "merge keys (<<) are not supported; write the fields out")
                continue
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag not in _SCALAR_TAGS | _TEXT_TAGS:
                self.problem(key_node, path, "mapping keys must be plain scalars")
                continue
            # The key as written: `no:` is the id "no", not False; `1.50:` stays "1.50".
            key = key_node.value
            if not _writable(key):
                self.problem(key_node, path, f"key {_escaped(key)} is not valid Unicode text")
                continue
            if key in result:
                first_line = self.positions[(*path, key)][0]
                self.problem(key_node, (*path, key), f"duplicate key (first given on line {first_line})")
                continue
            result[key] = self.build(value_node, (*path, key))
            # Point a field at its key, where a reader looks first.
            self.positions[(*path, key)] = _position(key_node.start_mark)
        return result

    def scalar(self, node: yaml.ScalarNode, path: FieldPath) -> Any:
        if node.tag in _TEXT_TAGS:
            value: Any = node.value
        elif node.tag in _SCALAR_TAGS:
            try:
                value = self.constructor.yaml_constructors[node.tag](self.constructor, node)
            except (ValueError, OverflowError):
                # int() refuses more than 4300 digits; a number that long is no parameter.
                self.problem(node, path, "number too long")
                return None
        else:
            self.problem(node, path, f"unsupported YAML tag {_tag(node.tag)}; allowed: {_ALLOWED_TAGS}")
            return None
        if isinstance(value, str) and not _writable(value):
            self.problem(node, path, f"{_escaped(value)} is not valid Unicode text (a lone surrogate)")
            return None
        return value


def _measure(root: yaml.Node) -> None:
    """Refuse, before anything is built, a node graph nested too deep, with a cycle, or too large.

    Aliases make the composed document a graph whose nodes are shared: sizes and heights are
    computed once per node, so a billion laughs (a few dozen nodes, 9**9 values once expanded) is
    measured in microseconds. Recursion stops at :data:`MAX_DEPTH`.

    Raises:
        _LimitError: at the first node beyond a limit.
    """
    measured: dict[int, tuple[int, int]] = {}  # id -> (values, height)
    active: set[int] = set()
    aliased = False

    def measure(node: yaml.Node, level: int) -> tuple[int, int]:
        nonlocal aliased
        key = id(node)
        if key in active:
            raise _LimitError(node.start_mark, "an alias (*name) refers to a node that contains it")
        if key in measured:
            aliased = True
            values, height = measured[key]
        elif level > MAX_DEPTH:
            raise _LimitError(node.start_mark, f"nested more than {MAX_DEPTH} levels deep")
        else:
            values, height = 1, 0
            if not isinstance(node, yaml.ScalarNode):
                active.add(key)
                children = node.value if isinstance(node, yaml.SequenceNode) else [v for _, v in node.value]
                for child in children:
                    child_values, child_height = measure(child, level + 1)
                    values += child_values
                    height = max(height, child_height + 1)
                    if values > MAX_VALUES:
                        cause = "; aliases (*name) repeat parts of it" if aliased else ""
                        raise _LimitError(child.start_mark, f"the document holds more than {MAX_VALUES} values{cause}")
                active.discard(key)
            measured[key] = (values, height)
        if level + height > MAX_DEPTH:
            raise _LimitError(node.start_mark, f"nested more than {MAX_DEPTH} levels deep")
        return values, height

    measure(root, 0)


def _writable(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _escaped(text: str) -> str:
    return repr(shorten(text))  # escapes surrogates and control characters


def _tag(tag: str) -> str:
    return "!!" + tag[len(_YAML) :] if tag.startswith(_YAML) else tag


def _position(mark: yaml.Mark | None) -> tuple[int, int]:
    return (mark.line + 1, mark.column + 1) if mark is not None else (0, 0)


def _dotted(path: FieldPath) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def dotted(path: FieldPath) -> str:
    """Dotted field path for messages: ``tasks.goto.gain``, ``hierarchy[2]``."""
    return _dotted(path)


def _line_column(text: str, offset: int) -> tuple[int, int]:
    line_start = text.rfind("\n", 0, offset) + 1
    return text.count("\n", 0, offset) + 1, offset - line_start + 1


def _compose(loader_class: type, text: str) -> yaml.Node | None:
    loader = loader_class(text)  # the pure-Python reader checks every character here
    try:
        return loader.get_single_node()  # type: ignore[no-any-return]
    finally:
        loader.dispose()


def load_yaml(text: str, file: str, allow_empty: bool = False) -> tuple[Any, Positions]:
    """Parse YAML text into plain data plus the position of every node.

    Args:
        text: the YAML document.
        file: the name to report in errors.
        allow_empty: a document without a node (only comments) is ``None`` instead of an error.

    Returns:
        ``(data, positions)``; ``positions`` maps a field path to ``(line, column)``, 1-based.

    Raises:
        InputError: on a syntax error, a duplicate key, more than one document, an unsupported tag,
            a character YAML does not allow, nesting deeper than :data:`MAX_DEPTH`, or more than
            :data:`MAX_VALUES` values once aliases are expanded.
    """
    try:
        node = _compose(_FastLoader, text)
    except (yaml.YAMLError, UnicodeEncodeError):  # libyaml cannot even take a lone surrogate
        # Refused: read it again with PyYAML's parser for its wording and position of the error.
        try:
            node = _compose(_Loader, text)
        except _LimitError as error:
            raise InputError([Problem(file, *_position(error.mark), "", error.message)]) from None
        except yaml.MarkedYAMLError as error:
            mark = error.problem_mark or error.context_mark
            context = error.context if error.context and error.context.startswith("expected") else None
            message = f"YAML syntax error: {', '.join(filter(None, (context, error.problem))) or error.context}"
            raise InputError([Problem(file, *_position(mark), "", message)]) from None
        except yaml.reader.ReaderError as error:
            line, column = _line_column(text, error.position)
            message = f"character {_escaped(chr(error.character))} is not allowed in YAML"
            raise InputError([Problem(file, line, column, "", message)]) from None
        except yaml.YAMLError as error:
            raise InputError([Problem(file, 0, 0, "", f"YAML error: {str(error).splitlines()[0]}")]) from None
    if node is None:
        if allow_empty:
            return None, {}
        raise InputError([Problem(file, 1, 1, "", "the file is empty")])
    try:
        _measure(node)
    except _LimitError as error:
        raise InputError([Problem(file, *_position(error.mark), "", error.message)]) from None
    builder = _Builder(file)
    data = builder.build(node, ())
    if builder.problems:
        raise InputError(builder.problems)
    return data, builder.positions


def read_yaml(path: Path) -> tuple[Any, Positions]:
    """Read a YAML file; see :func:`load_yaml` and :func:`read_text`.

    Raises:
        InputError: when the file cannot be read or parsed.
    """
    try:
        text = read_text(path)
    except UnreadableFileError as error:
        raise InputError([Problem(str(path), error.line, error.column, "", str(error))]) from None
    return load_yaml(text, str(path))


def locate(positions: Positions, path: FieldPath) -> tuple[int, int]:
    """Position of the deepest existing node along ``path`` (a missing field points at its parent)."""
    for length in range(len(path), -1, -1):
        prefix = path[:length]
        if prefix in positions:
            return positions[prefix]
    return (0, 0)


def located_problem(file: str, positions: Positions, path: FieldPath, message: str) -> Problem:
    """A problem at ``path`` of a file: its line and column (see :func:`locate`) and dotted field."""
    return Problem(file, *locate(positions, path), dotted(path), message)


def _clean_location(loc: tuple[str | int, ...], data: Any, names_field: bool) -> FieldPath:
    """Drop the union tags pydantic puts in error locations, keeping only real data keys."""
    path: list[str | int] = []
    node = data
    for index, part in enumerate(loc):
        last = index == len(loc) - 1
        if isinstance(node, dict) and isinstance(part, str):
            following = None if last else loc[index + 1]
            # A union tag can be a data key too (`linspace`, `time_in_phase`): it is a tag when the
            # next part is a sibling key rather than a key inside it.
            tag_like = (
                isinstance(following, str)
                and following in node
                and not (isinstance(node.get(part), dict) and following in node[part])
            )
            if part in node and not tag_like:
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
    return [
        located_problem(file, positions, path, message) for path, message in validation_messages(error, data, prefix)
    ]


UNKNOWN_FIELD = "unknown field"  # the message of a field the schema does not have


def validation_messages(
    error: pydantic.ValidationError, data: Any, prefix: FieldPath = ()
) -> list[tuple[FieldPath, str]]:
    """The field path and message of every pydantic error, union noise folded; see :func:`problems_from_validation`."""
    collected: list[tuple[FieldPath, str, str]] = []
    for item in error.errors(include_url=False):
        names_field = item["type"] in ("missing", "extra_forbidden")
        path = (*prefix, *_clean_location(tuple(item["loc"]), data, names_field))
        message = item["msg"]
        if message.startswith("Value error, "):
            message = message[len("Value error, ") :]
        if item["type"] == "extra_forbidden":
            message = UNKNOWN_FIELD
        collected.append((path, item["type"], message))
    # A union reports every member; when one member got further into the data, the others'
    # "wrong type" complaints at the shallower path are noise.
    paths = {path for path, _, _ in collected}
    deeper = {path for path in paths if any(len(other) > len(path) and other[: len(path)] == path for other in paths)}
    kept = [(p, t, m) for p, t, m in collected if not (p in deeper and t.endswith("_type"))]
    messages_out: list[tuple[FieldPath, str]] = []
    for path in dict.fromkeys(p for p, _, _ in kept):
        messages = list(dict.fromkeys(m for p, _, m in kept if p == path))
        type_messages = [m for p, t, m in kept if p == path and t.endswith("_type")]
        if len(type_messages) > 1:
            alternatives = [m.removeprefix("Input should be ") for m in dict.fromkeys(type_messages)]
            messages = [m for m in messages if m not in type_messages] + [
                "Input should be " + " or ".join(alternatives)
            ]
        messages_out.extend((path, message) for message in messages)
    return messages_out


def key_tag(keys: Sequence[str], otherwise: Callable[[Any], str | None] | None = None) -> Callable[[Any], str | None]:
    """A pydantic discriminator for mappings told apart by which one of ``keys`` they hold.

    A mapping with exactly one of the keys is tagged with it (a validated model by its field), so
    that a mistake is reported for that form only; anything else goes to ``otherwise``.
    """

    def tag(value: Any) -> str | None:
        if isinstance(value, dict):
            found = [key for key in keys if key in value]
            return found[0] if len(found) == 1 else None
        if isinstance(value, pydantic.BaseModel):
            return next((key for key in keys if key in type(value).model_fields), None)
        return otherwise(value) if otherwise is not None else None

    return tag


def exists(path: Path) -> bool:
    """Whether anything is at ``path``; a name the system refuses (too long, NUL) is nothing."""
    try:
        return path.exists()
    except (OSError, ValueError):
        return False


def is_regular_file(path: Path) -> bool:
    """Whether ``path`` is a regular file; never raises (a name too long is no file)."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False


def resolve_named_file(name_or_path: str | Path, builtin_dir: Path, kind: str) -> Path:
    """Path of a built-in file (``builtin_dir/NAME.yaml``) or of a user file.

    Raises:
        UnknownNameError: neither a built-in name nor an existing path; lists the built-in names.
        NotAFileError: the path is a directory, a pipe, a device.
    """
    if isinstance(name_or_path, str) and name_or_path and "/" not in name_or_path:
        builtin = builtin_dir / f"{name_or_path}.yaml"
        if is_regular_file(builtin):
            return builtin
    path = Path(name_or_path)
    if str(name_or_path) and exists(path):
        if not is_regular_file(path):
            try:
                what = _file_kind(os.stat(path).st_mode)
            except (OSError, ValueError):
                what = "not readable"
            raise NotAFileError(f"{kind} {path}: it is {what}, not a {kind} file")
        return path
    names = sorted(candidate.stem for candidate in builtin_dir.glob("*.yaml"))
    raise UnknownNameError(kind, shorten(str(name_or_path), 60), [*names, f"<path to a {kind} .yaml file>"])


def file_version(path: Path) -> tuple[str, int, int, int] | None:
    """What identifies a file's current content without reading it (for caches); None if it cannot be seen."""
    try:
        status = os.stat(path)
        return (os.path.realpath(path), status.st_ino, status.st_size, status.st_mtime_ns)
    except (OSError, ValueError):
        return None


_VALIDATED: dict[tuple[type, tuple[str, int, int, int]], tuple[Any, Positions]] = {}
_VALIDATED_CACHE_SIZE = 16


def read_checked(path: Path, model: type[Model], sense: Callable[[Model], list[tuple[FieldPath, str]]]) -> Model:
    """Read and validate a file (:func:`read_validated`), then check it for sense.

    Args:
        path: the file.
        model: its pydantic model.
        sense: the problems the schema cannot see, each a field path and a message.

    Raises:
        InputError: every problem, located.
    """
    spec, positions = read_validated(path, model)
    problems = sense(spec)
    if problems:
        raise InputError([located_problem(str(path), positions, where, message) for where, message in problems])
    return spec


def read_validated(path: Path, model: type[Model]) -> tuple[Model, Positions]:
    """Read a YAML file and validate it against a pydantic model.

    The validated (frozen) model of an unchanged file is kept, so the robot and site of every
    point of a sweep are read once.

    Raises:
        InputError: unreadable, unparsable or invalid; every problem located.
    """
    version = file_version(path)
    key = None if version is None else (model, version)
    if key is not None and key in _VALIDATED:
        return _VALIDATED[key]  # type: ignore[return-value]
    data, positions = read_yaml(path)
    try:
        result = model.model_validate(data), positions
    except pydantic.ValidationError as error:
        raise InputError(problems_from_validation(error, str(path), positions, data)) from None
    if key is not None:
        if len(_VALIDATED) >= _VALIDATED_CACHE_SIZE:
            _VALIDATED.pop(next(iter(_VALIDATED)))
        _VALIDATED[key] = result
    return result
